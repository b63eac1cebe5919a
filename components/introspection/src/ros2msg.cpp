// ROS 2 .msg text to DynType (see ros2msg.hpp).
#include "dockline/introspection/ros2msg.hpp"

#include <cctype>
#include <charconv>
#include <set>
#include <sstream>

namespace dockline::introspection {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// "pkg/msg/Type" and "pkg/Type" -> "pkg/Type".
std::string normalise(const std::string& name) {
  auto first = name.find('/');
  auto last = name.rfind('/');
  if (first == std::string::npos || first == last) return name;
  return name.substr(0, first) + name.substr(last);
}

std::string package_of(const std::string& type) {
  auto slash = type.find('/');
  return slash == std::string::npos ? std::string() : type.substr(0, slash);
}

// The text of a line before its comment ('#' outside a quoted string).
std::string strip_comment(const std::string& line) {
  char quote = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quote) {
      if (c == '\\') ++i;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      return line.substr(0, i);
    }
  }
  return line;
}

bool is_separator(const std::string& line) {
  std::string t = trim(line);
  if (t.size() < 3) return false;
  for (char c : t)
    if (c != '=') return false;
  return true;
}

bool parse_u32(const std::string& s, std::uint32_t* out) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

struct Line {
  int number;  // 1-based, in the whole schema text
  std::string text;
};

struct Section {
  std::string name;  // "pkg/Type"
  std::vector<Line> lines;
};

class Builder {
 public:
  Builder(TypeSet& ts, std::string schema) : ts_(ts), schema_(std::move(schema)) {}

  void add_section(Section s) {
    std::string n = s.name;
    if (!sections_.emplace(n, std::move(s)).second) fail(0, "type " + n + " is defined twice");
  }

  const DynType* build(const std::string& name) {
    if (auto it = built_.find(name); it != built_.end()) return it->second;
    auto sec = sections_.find(name);
    if (sec == sections_.end()) {
      if (name == "builtin_interfaces/Time" || name == "builtin_interfaces/Duration") return builtin_time(name);
      return nullptr;
    }
    if (!building_.insert(name).second) fail(0, "type " + name + " contains itself");
    const std::string pkg = package_of(name);
    DynType* t = ts_.add(TypeKind::Struct, dds_name(name));
    for (const Line& l : sec->second.lines) member(*t, name, pkg, l);
    if (t->members.empty()) {
      DynMember m;
      m.name = "structure_needs_at_least_one_member";
      m.type = ts_.primitive(TypeKind::UInt8);
      t->members.push_back(m);
    }
    for (std::size_t i = 0; i < t->members.size(); ++i) t->members[i].id = static_cast<std::uint32_t>(i);
    building_.erase(name);
    built_[name] = t;
    return t;
  }

  std::vector<Ros2Constant> constants;

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw TypeError("ros2msg schema '" + schema_ + "'" + (line > 0 ? ": line " + std::to_string(line) : std::string()) +
                    ": " + what);
  }

  static std::string dds_name(const std::string& name) {  // "pkg/Type" -> "pkg::msg::Type"
    auto slash = name.find('/');
    if (slash == std::string::npos) return name;
    return name.substr(0, slash) + "::msg::" + name.substr(slash + 1);
  }

  const DynType* builtin_time(const std::string& name) {
    DynType* t = ts_.add(TypeKind::Struct, dds_name(name));
    DynMember sec, nsec;
    sec.name = "sec";
    sec.type = ts_.primitive(TypeKind::Int32);
    nsec.name = "nanosec";
    nsec.type = ts_.primitive(TypeKind::UInt32);
    nsec.id = 1;
    t->members = {sec, nsec};
    built_[name] = t;
    return t;
  }

  const DynType* primitive(const std::string& base, int line) {
    static const std::map<std::string, TypeKind> kinds = {
        {"bool", TypeKind::Boolean},   {"byte", TypeKind::Byte},      {"char", TypeKind::UInt8},
        {"float32", TypeKind::Float32}, {"float64", TypeKind::Float64}, {"int8", TypeKind::Int8},
        {"uint8", TypeKind::UInt8},    {"int16", TypeKind::Int16},    {"uint16", TypeKind::UInt16},
        {"int32", TypeKind::Int32},    {"uint32", TypeKind::UInt32},  {"int64", TypeKind::Int64},
        {"uint64", TypeKind::UInt64}};
    if (auto it = kinds.find(base); it != kinds.end()) return ts_.primitive(it->second);
    for (const char* s : {"string", "wstring"}) {
      const std::string str = s;
      if (base == str || base.rfind(str + "<=", 0) == 0) {
        std::uint32_t bound = 0;
        if (base != str && !parse_u32(base.substr(str.size() + 2), &bound))
          fail(line, "bad string bound in '" + base + "'");
        if (str == "string") return ts_.string(bound);
        DynType* w = ts_.add(TypeKind::String16);
        w->bound = bound;
        return w;
      }
    }
    return nullptr;
  }

  // One line of a definition: a field, a constant, or nothing.
  void member(DynType& t, const std::string& owner, const std::string& pkg, const Line& l) {
    std::string text = trim(strip_comment(l.text));
    if (text.empty()) return;
    std::istringstream in(text);
    std::string type, name;
    in >> type;
    std::string rest;
    std::getline(in, rest);
    rest = trim(rest);
    // The name ends at whitespace or '=' (a constant: NAME=VALUE, with or without spaces).
    std::size_t end = 0;
    while (end < rest.size() && !std::isspace(static_cast<unsigned char>(rest[end])) && rest[end] != '=') ++end;
    name = rest.substr(0, end);
    std::string after = trim(rest.substr(end));
    if (name.empty()) fail(l.number, "'" + text + "': a field needs a type and a name");
    if (!(std::isalpha(static_cast<unsigned char>(name[0])))) fail(l.number, "'" + name + "' is not a field name");
    for (char c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') fail(l.number, "'" + name + "' is not a field name");
    if (!after.empty() && after[0] == '=') {
      std::string value = trim(after.substr(1));
      if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') && value.back() == value.front())
        value = value.substr(1, value.size() - 2);
      if (type.find('[') != std::string::npos) fail(l.number, "constant " + name + ": constants cannot be arrays");
      constants.push_back({owner, type, name, value});
      return;
    }
    // A field; anything after the name is its default value, which is not on the wire.
    DynMember m;
    m.name = name;
    m.type = field_type(type, pkg, l.number);
    t.members.push_back(m);
  }

  const DynType* field_type(const std::string& spec, const std::string& pkg, int line) {
    std::string base = spec;
    enum { Scalar, Array, Seq } shape = Scalar;
    std::uint32_t n = 0;
    if (auto open = spec.find('['); open != std::string::npos) {
      if (spec.back() != ']') fail(line, "bad array type '" + spec + "'");
      base = spec.substr(0, open);
      std::string inside = spec.substr(open + 1, spec.size() - open - 2);
      if (inside.empty()) {
        shape = Seq;
      } else if (inside.rfind("<=", 0) == 0) {
        shape = Seq;
        if (!parse_u32(inside.substr(2), &n) || n == 0) fail(line, "bad sequence bound in '" + spec + "'");
      } else {
        shape = Array;
        if (!parse_u32(inside, &n) || n == 0) fail(line, "bad array length in '" + spec + "'");
      }
    }
    const DynType* elem = primitive(base, line);
    if (!elem) {
      std::string full = normalise(base);
      if (full.find('/') == std::string::npos) {
        // A type of the same package, or (as in ROS 1 files) Header.
        std::string same = pkg + "/" + full;
        if (sections_.count(same) || full != "Header") full = same;
        else full = "std_msgs/Header";
      }
      elem = build(full);
      if (!elem) fail(line, "unknown type '" + base + "' (no MSG: " + full + " section in the schema)");
    }
    if (shape == Seq) return ts_.sequence(elem, n);
    if (shape == Array) return ts_.array(elem, {n});
    return elem;
  }

  TypeSet& ts_;
  std::string schema_;
  std::map<std::string, Section> sections_;
  std::map<std::string, const DynType*> built_;
  std::set<std::string> building_;
};

}  // namespace

Ros2Msg parse_ros2msg(TypeSet& ts, const std::string& schema_name, const std::string& text) {
  const std::string root = normalise(schema_name);
  if (root.find('/') == std::string::npos)
    throw TypeError("ros2msg schema '" + schema_name + "': the name should be pkg/msg/Type");
  Builder b(ts, schema_name);
  Section cur{root, {}};
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool expect_msg = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (is_separator(line)) {
      b.add_section(std::move(cur));
      cur = Section{};
      expect_msg = true;
      continue;
    }
    if (expect_msg) {
      std::string t = trim(line);
      if (t.empty()) continue;
      if (t.rfind("MSG:", 0) != 0)
        throw TypeError("ros2msg schema '" + schema_name + "': line " + std::to_string(number) +
                        ": expected 'MSG: pkg/Type' after a separator, found '" + t + "'");
      cur.name = normalise(trim(t.substr(4)));
      if (cur.name.find('/') == std::string::npos)
        throw TypeError("ros2msg schema '" + schema_name + "': line " + std::to_string(number) + ": '" + cur.name +
                        "' should be pkg/Type");
      expect_msg = false;
      continue;
    }
    cur.lines.push_back({number, line});
  }
  if (expect_msg) throw TypeError("ros2msg schema '" + schema_name + "': a separator at the end without a MSG: section");
  b.add_section(std::move(cur));
  Ros2Msg out;
  out.root = b.build(root);
  out.constants = std::move(b.constants);
  ts.root = out.root;
  return out;
}

}  // namespace dockline::introspection
