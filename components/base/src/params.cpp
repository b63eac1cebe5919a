#include "dockline/base/params.hpp"
#include "dockline/base/yaml_file.hpp"

#include <filesystem>
#include <charconv>
#include <cmath>
#include <sstream>

#include "dockline/base/error.hpp"

namespace dockline {

const char* param_type_name(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
    case ParamType::DoubleArray: return "double[]";
    case ParamType::IntArray: return "int[]";
    case ParamType::StringArray: return "string[]";
  }
  return "?";
}

ParamType param_type_of(const ParamValue& v) { return static_cast<ParamType>(v.index()); }

namespace {
std::string fmt_double(double d) {
  if (std::isnan(d)) return ".nan";
  if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, d);  // shortest text that reads back exactly
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string where_of(const std::string& file, const YAML::Node& n) {
  return file + ":" + std::to_string(n.Mark().line + 1);
}

// A map key as text; a key that is itself a map or a list (YAML's `? ` complex keys) is
// refused with its place instead of escaping as yaml-cpp's bad conversion.
std::string key_of(const std::string& file, const YAML::Node& k) {
  if (!k.IsScalar()) throw Error(where_of(file, k) + ": a key must be a plain name, not a " + (k.IsMap() ? "map" : k.IsSequence() ? "list" : "null"));
  return k.Scalar();
}

bool as_bool(const YAML::Node& v, bool* out) {
  if (!v.IsScalar()) return false;
  const std::string& s = v.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") { *out = true; return true; }
  if (s == "false" || s == "False" || s == "FALSE") { *out = false; return true; }
  return false;
}
bool as_int(const YAML::Node& v, int64_t* out) {
  if (!v.IsScalar() || v.Tag() == "!") return false;  // quoted strings are strings
  const std::string& s = v.Scalar();
  if (s.empty()) return false;
  std::size_t pos = 0;
  try {
    long long x = std::stoll(s, &pos, 0);
    if (pos != s.size()) return false;
    *out = x;
    return true;
  } catch (...) {
    return false;
  }
}
bool as_double(const YAML::Node& v, double* out) {
  if (!v.IsScalar() || v.Tag() == "!") return false;
  const std::string& s = v.Scalar();
  if (s == ".inf" || s == "+.inf") { *out = INFINITY; return true; }
  if (s == "-.inf") { *out = -INFINITY; return true; }
  if (s == ".nan") return false;
  std::size_t pos = 0;
  try {
    double x = std::stod(s, &pos);
    if (pos != s.size()) return false;
    *out = x;
    return true;
  } catch (...) {
    return false;
  }
}
std::string show(const YAML::Node& v) {
  if (v.IsScalar()) return "'" + v.Scalar() + "'";
  if (v.IsSequence()) return "a list";
  if (v.IsMap()) return "a map";
  return "null";
}
}  // namespace

std::string bound_text(const ParamSpec& s, double b) {
  if (s.type == ParamType::Int || s.type == ParamType::IntArray) return std::to_string(static_cast<int64_t>(b));
  return fmt_double(b);
}

std::string to_yaml_text(const ParamValue& v) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return fmt_double(d); }
    std::string operator()(const std::string& s) const { return quote(s); }
    std::string operator()(const std::vector<double>& a) const {
      std::string o = "[";
      for (std::size_t i = 0; i < a.size(); ++i) o += (i ? ", " : "") + fmt_double(a[i]);
      return o + "]";
    }
    std::string operator()(const std::vector<int64_t>& a) const {
      std::string o = "[";
      for (std::size_t i = 0; i < a.size(); ++i) o += (i ? ", " : "") + std::to_string(a[i]);
      return o + "]";
    }
    std::string operator()(const std::vector<std::string>& a) const {
      std::string o = "[";
      for (std::size_t i = 0; i < a.size(); ++i) o += (i ? ", " : "") + quote(a[i]);
      return o + "]";
    }
  };
  return std::visit(V{}, v);
}

// ---- schema -----------------------------------------------------------------

ParamSchema& ParamSchema::add(ParamSpec s) {
  for (auto& e : specs_)
    if (e.name == s.name) throw Error("parameter '" + s.name + "' declared twice");
  specs_.push_back(std::move(s));
  return *this;
}
namespace {
template <class V>
ParamSpec spec_of(const std::string& n, ParamType t, const std::optional<V>& def, const std::string& unit,
                  const std::string& doc) {
  ParamSpec s{n, t};
  if (def) s.default_value = ParamValue(*def);
  s.unit = unit;
  s.description = doc;
  return s;
}
}  // namespace

ParamSchema& ParamSchema::add_bool(const std::string& n, std::optional<bool> def, const std::string& doc) {
  return add(spec_of(n, ParamType::Bool, def, "", doc));
}
ParamSchema& ParamSchema::add_int(const std::string& n, std::optional<int64_t> def, const std::string& unit,
                                  const std::string& doc) {
  return add(spec_of(n, ParamType::Int, def, unit, doc));
}
ParamSchema& ParamSchema::add_double(const std::string& n, std::optional<double> def, const std::string& unit,
                                     const std::string& doc) {
  return add(spec_of(n, ParamType::Double, def, unit, doc));
}
ParamSchema& ParamSchema::add_string(const std::string& n, std::optional<std::string> def, const std::string& doc) {
  return add(spec_of(n, ParamType::String, def, "", doc));
}
ParamSchema& ParamSchema::add_doubles(const std::string& n, std::optional<std::vector<double>> def,
                                      const std::string& unit, const std::string& doc) {
  return add(spec_of(n, ParamType::DoubleArray, def, unit, doc));
}
ParamSchema& ParamSchema::add_strings(const std::string& n, std::optional<std::vector<std::string>> def,
                                      const std::string& doc) {
  return add(spec_of(n, ParamType::StringArray, def, "", doc));
}
ParamSchema& ParamSchema::range(std::optional<double> lo, std::optional<double> hi) {
  specs_.back().min = lo;
  specs_.back().max = hi;
  if (specs_.back().default_value) {
    if (auto e = check_param(specs_.back(), *specs_.back().default_value))
      throw Error("default of parameter '" + specs_.back().name + "': " + *e);
  }
  return *this;
}
ParamSchema& ParamSchema::choices(std::vector<std::string> c) {
  specs_.back().choices = std::move(c);
  return *this;
}
ParamSchema& ParamSchema::read_only() {
  specs_.back().read_only = true;
  return *this;
}
const ParamSpec* ParamSchema::find(const std::string& name) const {
  for (auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

// ---- conversion and checks -----------------------------------------------------

std::optional<std::string> check_param(const ParamSpec& spec, const ParamValue& v) {
  auto in_range = [&](double x) -> std::optional<std::string> {
    if (std::isnan(x)) return "NaN is not allowed";
    if (spec.min && x < *spec.min) return "value " + fmt_double(x) + " is below the minimum " + fmt_double(*spec.min);
    if (spec.max && x > *spec.max) return "value " + fmt_double(x) + " is above the maximum " + fmt_double(*spec.max);
    return std::nullopt;
  };
  if (auto* d = std::get_if<double>(&v)) return in_range(*d);
  if (auto* i = std::get_if<int64_t>(&v)) return in_range(static_cast<double>(*i));
  if (auto* a = std::get_if<std::vector<double>>(&v))
    for (double x : *a)
      if (auto e = in_range(x)) return e;
  if (auto* a = std::get_if<std::vector<int64_t>>(&v))
    for (auto x : *a)
      if (auto e = in_range(static_cast<double>(x))) return e;
  if (auto* s = std::get_if<std::string>(&v); s && !spec.choices.empty()) {
    for (auto& c : spec.choices)
      if (c == *s) return std::nullopt;
    std::string all;
    for (auto& c : spec.choices) all += (all.empty() ? "" : ", ") + c;
    return "'" + *s + "' is not one of: " + all;
  }
  return std::nullopt;
}

std::optional<ParamValue> convert_param(const ParamSpec& spec, const YAML::Node& v, std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<ParamValue> {
    *error = what;
    return std::nullopt;
  };
  auto want = std::string("expected ") + param_type_name(spec.type) + ", got " + show(v);
  ParamValue out;
  switch (spec.type) {
    case ParamType::Bool: {
      bool b;
      if (!as_bool(v, &b)) return fail(want);
      out = b;
      break;
    }
    case ParamType::Int: {
      int64_t i;
      if (!as_int(v, &i)) return fail(want);
      out = i;
      break;
    }
    case ParamType::Double: {
      double d;
      if (!as_double(v, &d)) return fail(want);
      out = d;
      break;
    }
    case ParamType::String: {
      if (!v.IsScalar()) return fail(want);
      out = v.Scalar();
      break;
    }
    case ParamType::DoubleArray:
    case ParamType::IntArray:
    case ParamType::StringArray: {
      if (!v.IsSequence()) return fail(want);
      std::vector<double> ds;
      std::vector<int64_t> is;
      std::vector<std::string> ss;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const auto& e = v[k];
        std::string at = std::string("expected ") + param_type_name(spec.type) + ", got " + show(e) + " (element " +
                         std::to_string(k) + ")";
        if (spec.type == ParamType::DoubleArray) {
          double d;
          if (!as_double(e, &d)) return fail(at);
          ds.push_back(d);
        } else if (spec.type == ParamType::IntArray) {
          int64_t i;
          if (!as_int(e, &i)) return fail(at);
          is.push_back(i);
        } else {
          if (!e.IsScalar()) return fail(at);
          ss.push_back(e.Scalar());
        }
      }
      if (spec.type == ParamType::DoubleArray) out = ds;
      else if (spec.type == ParamType::IntArray) out = is;
      else out = ss;
      break;
    }
  }
  if (auto e = check_param(spec, out)) return fail(*e);
  return out;
}

std::optional<ParamValue> parse_param(const ParamSpec& spec, const std::string& text, std::string* error) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    *error = "not valid YAML: " + e.msg;
    return std::nullopt;
  }
  return convert_param(spec, n, error);
}

// ---- files ---------------------------------------------------------------------

namespace {
void flatten_into(const YAML::Node& map, const std::string& prefix, const std::string& file,
                  std::vector<ParamAssignment>& out) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    std::string key = prefix + key_of(file, it->first);
    if (it->second.IsMap()) flatten_into(it->second, key + ".", file, out);
    else out.push_back({key, it->second, where_of(file, it->first)});
  }
}

bool section_matches(const std::string& key, const std::string& fqn) {
  if (key == "/**" || key == "**") return true;
  std::string k = key.starts_with("/") ? key : "/" + key;
  if (k == fqn) return true;
  // "name" alone matches /any/ns/name
  if (key.find('/') == std::string::npos) {
    auto p = fqn.rfind('/');
    return fqn.substr(p + 1) == key;
  }
  // "/**/name" matches any namespace
  if (k.starts_with("/**/")) {
    auto tail = k.substr(3);
    return fqn.size() >= tail.size() && fqn.compare(fqn.size() - tail.size(), tail.size(), tail) == 0;
  }
  return false;
}
}  // namespace

std::vector<ParamAssignment> flatten_params(const YAML::Node& map, const std::string& file) {
  std::vector<ParamAssignment> out;
  if (!map || map.IsNull()) return out;
  if (!map.IsMap()) throw Error(where_of(file, map) + ": params must be a map of name: value");
  flatten_into(map, "", file, out);
  return out;
}

YAML::Node load_yaml_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    // Reading a directory throws std::ios_base::failure from inside the stream; a FIFO
    // or a device would block or never end.
    throw Error(path + ": cannot read " + what + ": " +
                (std::filesystem::is_directory(st) ? "it is a directory" : "it is not a regular file"));
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(path + ": cannot read " + what);
  } catch (const YAML::ParserException& e) {
    throw Error(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw Error(path + ": cannot read " + what + ": " + e.what());
  } catch (const std::ios_base::failure& e) {
    throw Error(path + ": cannot read " + what + ": " + e.what());
  }
}

std::vector<ParamAssignment> load_param_file(const std::string& path, const std::string& fqn) {
  const YAML::Node root = load_yaml_file(path, "parameter file");
  std::vector<ParamAssignment> wildcard, specific;
  if (root.IsNull()) return {};
  if (!root.IsMap()) throw Error(where_of(path, root) + ": a parameter file is a map of <node>: {ros__parameters: {...}}");
  for (auto it = root.begin(); it != root.end(); ++it) {
    std::string key = key_of(path, it->first);
    // By value: yaml-cpp's iterator hands out a proxy, so a reference to it->second outlived
    // it (AddressSanitizer: stack-use-after-scope, found by tools/fuzz.sh).
    const YAML::Node sec = it->second;
    if (!sec.IsMap() || !sec["ros__parameters"])
      throw Error(where_of(path, it->first) + ": section '" + key + "' has no 'ros__parameters' map");
    for (auto k = sec.begin(); k != sec.end(); ++k)
      if (const std::string name = key_of(path, k->first); name != "ros__parameters")
        throw Error(where_of(path, k->first) + ": unknown key '" + name + "' in section '" +
                    key + "' (only ros__parameters)");
    if (!section_matches(key, fqn)) continue;
    auto& dst = (key == "/**" || key == "**") ? wildcard : specific;
    auto flat = flatten_params(sec["ros__parameters"], path);
    dst.insert(dst.end(), flat.begin(), flat.end());
  }
  // Wildcard values first, so that a node's own section wins.
  wildcard.insert(wildcard.end(), specific.begin(), specific.end());
  return wildcard;
}

std::vector<std::string> validate_params(const ParamSchema& schema, const std::vector<ParamAssignment>& a,
                                         const std::string& node) {
  std::vector<std::string> errors;
  std::map<std::string, bool> set;
  for (auto& p : a) {
    const ParamSpec* s = schema.find(p.name);
    if (!s) {
      std::string known;
      for (auto& e : schema.specs()) known += (known.empty() ? "" : ", ") + e.name;
      errors.push_back(p.where + ": " + node + ": unknown parameter '" + p.name + "' (known: " +
                       (known.empty() ? "none" : known) + ")");
      continue;
    }
    std::string err;
    if (!convert_param(*s, p.value, &err)) errors.push_back(p.where + ": " + node + ": " + p.name + ": " + err);
    set[p.name] = true;
  }
  for (auto& s : schema.specs())
    if (!s.default_value && !set.count(s.name))
      errors.push_back(node + ": required parameter '" + s.name + "' (" + param_type_name(s.type) +
                       (s.unit.empty() ? "" : ", " + s.unit) + ") is not set");
  return errors;
}

// ---- values --------------------------------------------------------------------

Params::Params(const ParamSchema& schema, const std::vector<ParamAssignment>& a, const std::string& node)
    : schema_(schema), node_(node) {
  auto errors = validate_params(schema, a, node);
  if (!errors.empty()) {
    std::string msg;
    for (auto& e : errors) msg += (msg.empty() ? "" : "\n") + e;
    throw Error(msg);
  }
  for (auto& s : schema.specs())
    if (s.default_value) values_[s.name] = *s.default_value;
  for (auto& p : a) {
    std::string err;
    values_[p.name] = *convert_param(*schema.find(p.name), p.value, &err);
  }
}

ParamValue Params::value(const std::string& name) const {
  std::lock_guard lk(m_);
  auto it = values_.find(name);
  if (it == values_.end()) throw_missing(name);
  return it->second;
}

void Params::throw_missing(const std::string& name) const {
  throw Error(node_ + ": parameter '" + name + "' is not declared");
}

void Params::set_validator(Validator v) {
  std::lock_guard lk(m_);
  validator_ = std::move(v);
}

std::optional<std::string> Params::set(const std::string& name, const std::string& yaml_text, ParamValue* old) {
  const ParamSpec* s = schema_.find(name);
  if (!s) return "unknown parameter '" + name + "'";
  if (s->read_only) return "parameter '" + name + "' is read-only (set it in the launch or parameter file)";
  std::string err;
  auto v = parse_param(*s, yaml_text, &err);
  if (!v) return name + ": " + err;
  Validator val;
  {
    std::lock_guard lk(m_);
    val = validator_;
  }
  if (val) {
    std::optional<std::string> e;
    try {
      e = val(name, *v);
    } catch (const std::exception& x) {
      e = x.what();
    } catch (...) {
      e = "the validator threw an exception that is not a std::exception";
    }
    if (e) return name + ": refused by " + node_ + ": " + *e;
  }
  std::lock_guard lk(m_);
  if (old) *old = values_[name];
  values_[name] = *v;
  return std::nullopt;
}

void Params::restore(const std::string& name, const ParamValue& old_value) {
  std::lock_guard lk(m_);
  auto it = values_.find(name);
  if (it == values_.end()) throw_missing(name);
  it->second = old_value;
}

}  // namespace dockline
