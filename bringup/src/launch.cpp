#include "dockline/bringup/launch.hpp"

#include "dockline/base/yaml_file.hpp"
#include "dockline/core/security.hpp"

#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace fs = std::filesystem;

namespace dockline::bringup {

namespace {

std::string join(const std::vector<std::string>& v, const char* sep = "\n") {
  std::string o;
  for (auto& s : v) o += (o.empty() ? "" : sep) + s;
  return o;
}

struct Scope {
  std::string file;
  std::map<std::string, std::string> vars;
};

class Parser {
 public:
  Parser(LaunchPlan& plan, const LoadOptions& opts) : plan_(plan), opts_(opts) {}
  std::vector<std::string> errors;

  void parse_file(const std::string& path, const std::map<std::string, std::string>& given, const std::string& from,
                  bool top);
  void finish();

 private:
  std::string at(const Scope& s, const YAML::Node& n) const {
    return s.file + ":" + std::to_string(n.Mark().line + 1);
  }
  void err(const Scope& s, const YAML::Node& n, const std::string& what) { errors.push_back(at(s, n) + ": " + what); }
  bool check_keys(const Scope& s, const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed);
  std::optional<std::string> subst(const Scope& s, const YAML::Node& n);
  std::optional<std::string> scalar(const Scope& s, const YAML::Node& map, const char* key, bool required,
                                    const std::string& what);
  std::optional<double> number(const Scope& s, const YAML::Node& map, const char* key, const std::string& what,
                               double lo, double hi);
  std::optional<bool> boolean(const Scope& s, const YAML::Node& map, const char* key, const std::string& what);
  YAML::Node subst_tree(const Scope& s, const YAML::Node& n);
  void parse_actions(Scope& s, const YAML::Node& list);
  void parse_process(Scope& s, const YAML::Node& n, ProcessSpec::Kind kind);
  void parse_component(Scope& s, const YAML::Node& n, ProcessSpec& p, const std::string& default_ns);
  std::optional<Readiness> parse_ready(Scope& s, const YAML::Node& n, const std::string& what);

  LaunchPlan& plan_;
  const LoadOptions& opts_;
  std::vector<std::string> stack_;
};

bool Parser::check_keys(const Scope& s, const YAML::Node& map, const std::string& what,
                        const std::set<std::string>& allowed) {
  if (!map.IsMap()) {
    err(s, map, what + " must be a map");
    return false;
  }
  // Unknown keys are reported, and the rest is still checked so one run shows every mistake.
  for (auto it = map.begin(); it != map.end(); ++it) {
    auto k = it->first.Scalar();
    if (!allowed.count(k)) {
      std::string list;
      for (auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      err(s, it->first, "unknown key '" + k + "' in " + what + " (allowed: " + list + ")");
    }
  }
  return true;
}

std::optional<std::string> Parser::subst(const Scope& s, const YAML::Node& n) {
  if (!n.IsScalar()) {
    err(s, n, "expected a value, got " + std::string(n.IsMap() ? "a map" : n.IsSequence() ? "a list" : "nothing"));
    return std::nullopt;
  }
  const std::string& in = n.Scalar();
  std::string out;
  for (std::size_t i = 0; i < in.size();) {
    if (in.compare(i, 2, "$(") != 0) {
      out += in[i++];
      continue;
    }
    auto close = in.find(')', i);
    if (close == std::string::npos) {
      err(s, n, "unterminated substitution in '" + in + "'");
      return std::nullopt;
    }
    std::istringstream words(in.substr(i + 2, close - i - 2));
    std::string fn, a, b;
    words >> fn >> a;
    std::getline(words, b);
    if (!b.empty() && b.front() == ' ') b.erase(0, b.find_first_not_of(' '));
    if (fn == "var") {
      auto it = s.vars.find(a);
      if (it == s.vars.end()) {
        err(s, n, "unknown argument '" + a + "' in $(var " + a + ") (declare it with `- arg: {name: " + a + "}`)");
        return std::nullopt;
      }
      out += it->second;
    } else if (fn == "env") {
      const char* v = std::getenv(a.c_str());
      auto pe = plan_.env.find(a);
      if (pe != plan_.env.end()) out += pe->second;
      else if (v) out += v;
      else if (!b.empty()) out += b;
      else {
        err(s, n, "environment variable '" + a + "' is not set (give a default: $(env " + a + " value))");
        return std::nullopt;
      }
    } else if (fn == "dirname") {
      out += fs::path(s.file).parent_path().string();
    } else if (fn == "find") {
      if (a != "dockline") {
        err(s, n, "$(find " + a + "): only $(find dockline) is known");
        return std::nullopt;
      }
      out += share_dir();
    } else {
      err(s, n, "unknown substitution '$(" + fn + "...)' (known: var, env, dirname, find)");
      return std::nullopt;
    }
    i = close + 1;
  }
  return out;
}

YAML::Node Parser::subst_tree(const Scope& s, const YAML::Node& n) {
  if (n.IsScalar()) {
    if (n.Scalar().find("$(") == std::string::npos) return n;
    const std::string v = subst(s, n).value_or("");
    // An unquoted substitution that yields a flow list ("[0, 0, 2.5]", e.g. from an
    // argument) is a list, as it would be written inline.
    if (n.Tag() != "!" && !v.empty() && v.front() == '[' && v.back() == ']') {
      try {
        YAML::Node l = YAML::Load(v);
        if (l.IsSequence()) return l;
      } catch (const YAML::Exception&) {
      }
    }
    YAML::Node out(v);
    if (n.Tag() == "!") out.SetTag("!");  // a quoted value stays a string
    return out;
  }
  if (n.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (auto e : n) out.push_back(subst_tree(s, e));
    return out;
  }
  if (n.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (auto it = n.begin(); it != n.end(); ++it) out[it->first.Scalar()] = subst_tree(s, it->second);
    return out;
  }
  return n;
}

std::optional<std::string> Parser::scalar(const Scope& s, const YAML::Node& map, const char* key, bool required,
                                          const std::string& what) {
  auto n = map[key];
  if (!n) {
    if (required) err(s, map, what + ": missing '" + key + "'");
    return std::nullopt;
  }
  return subst(s, n);
}

std::optional<double> Parser::number(const Scope& s, const YAML::Node& map, const char* key, const std::string& what,
                                     double lo, double hi) {
  auto v = scalar(s, map, key, false, what);
  if (!v) return std::nullopt;
  char* end = nullptr;
  double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0') {
    err(s, map[key], what + ": '" + key + "' must be a number, got '" + *v + "'");
    return std::nullopt;
  }
  if (d < lo || d > hi) {
    std::ostringstream o;
    o << what << ": '" << key << "' = " << d << " is out of range [" << lo << ", " << hi << "]";
    err(s, map[key], o.str());
    return std::nullopt;
  }
  return d;
}

std::optional<bool> Parser::boolean(const Scope& s, const YAML::Node& map, const char* key, const std::string& what) {
  auto v = scalar(s, map, key, false, what);
  if (!v) return std::nullopt;
  if (*v == "true" || *v == "True") return true;
  if (*v == "false" || *v == "False") return false;
  err(s, map[key], what + ": '" + key + "' must be true or false, got '" + *v + "'");
  return std::nullopt;
}

std::optional<Readiness> Parser::parse_ready(Scope& s, const YAML::Node& n, const std::string& what) {
  Readiness r;
  if (n.IsScalar()) {
    auto v = subst(s, n).value_or("");
    if (v == "started") r.kind = Readiness::Kind::Started;
    else if (v == "active") r.kind = Readiness::Kind::Active;
    else {
      err(s, n, what + ": ready must be 'started', 'active' or {topic: NAME}, got '" + v + "'");
      return std::nullopt;
    }
    return r;
  }
  if (!check_keys(s, n, what + " ready", {"topic"})) return std::nullopt;
  auto t = scalar(s, n, "topic", true, what + " ready");
  if (!t) return std::nullopt;
  if (t->empty() || t->front() != '/') {
    err(s, n["topic"], what + ": ready topic must be an absolute name (starting with '/'), got '" + *t + "'");
    return std::nullopt;
  }
  r.kind = Readiness::Kind::Topic;
  r.topic = *t;
  return r;
}

void Parser::parse_component(Scope& s, const YAML::Node& n, ProcessSpec& p, const std::string& default_ns) {
  const std::string what = "component";
  if (!check_keys(s, n, what, {"type", "name", "namespace", "params_file", "params", "remap"})) return;
  ComponentConfig c;
  auto type = scalar(s, n, "type", true, what);
  auto name = scalar(s, n, "name", true, what);
  if (!type || !name) return;
  c.type = *type;
  c.name = *name;
  std::string cw = what + " '" + c.name + "'";
  if (auto e = check_name(c.name); !e.empty() || c.name.find('/') != std::string::npos)
    err(s, n["name"], cw + ": bad name: " + (e.empty() ? "must not contain '/'" : e));
  c.ns = default_ns;
  if (auto ns = scalar(s, n, "namespace", false, cw)) c.ns = *ns;
  while (!c.ns.empty() && c.ns.front() == '/') c.ns.erase(0, 1);
  if (!c.ns.empty())
    if (auto e = check_name(c.ns); !e.empty()) err(s, n["namespace"] ? n["namespace"] : n, cw + ": bad namespace: " + e);
  std::string fqn = node_fqn(c.ns, c.name);
  // Parameter files first (in order), inline parameters last: inline wins.
  if (auto pf = n["params_file"]) {
    std::vector<YAML::Node> files;
    if (pf.IsSequence()) for (auto f : pf) files.push_back(f);
    else files.push_back(pf);
    for (auto& f : files) {
      auto path = subst(s, f);
      if (!path) continue;
      fs::path fp(*path);
      if (fp.is_relative()) fp = fs::path(s.file).parent_path() / fp;
      if (!fs::exists(fp)) {
        err(s, f, cw + ": parameter file '" + *path + "' not found (resolved to " + fp.string() + ")");
        continue;
      }
      try {
        auto a = load_param_file(fp.lexically_normal().string(), fqn);
        c.params.insert(c.params.end(), a.begin(), a.end());
      } catch (const Error& e) {
        errors.push_back(e.what());
      }
    }
  }
  if (auto inl = n["params"]) {
    if (!inl.IsMap()) err(s, inl, cw + ": params must be a map of name: value");
    else {
      try {
        // Substitute inside values, but keep each key's line for errors.
        std::vector<ParamAssignment> flat = flatten_params(inl, s.file);
        for (auto& a : flat) a.value = subst_tree(s, a.value);
        c.params.insert(c.params.end(), flat.begin(), flat.end());
      } catch (const Error& e) {
        errors.push_back(e.what());
      }
    }
  }
  if (auto rm = n["remap"]) {
    if (!rm.IsMap()) err(s, rm, cw + ": remap must be a map of from: to");
    else
      for (auto it = rm.begin(); it != rm.end(); ++it) {
        auto to = subst(s, it->second);
        if (!to) continue;
        if (auto e = check_name(*to); !e.empty()) err(s, it->second, cw + ": remap target: " + e);
        c.remaps[it->first.Scalar()] = *to;
      }
  }
  if (opts_.check_components) {
    const ComponentInfo* info = Registry::get().find(c.type);
    if (!info) {
      std::string known;
      for (auto* i : Registry::get().all()) known += (known.empty() ? "" : ", ") + i->type;
      err(s, n["type"], cw + ": unknown component type '" + c.type + "' (known: " + (known.empty() ? "none" : known) +
                            ")");
    } else {
      auto perr = validate_params(info->schema(), c.params, fqn);
      // Errors of assignments carry their own file:line; a missing required one gets the component's.
      for (auto& e : perr) errors.push_back(e.front() == '/' ? at(s, n) + ": " + e : e);
    }
  }
  p.components.push_back(std::move(c));
  p.component_where.push_back(at(s, n));
}

void Parser::parse_process(Scope& s, const YAML::Node& n, ProcessSpec::Kind kind) {
  const bool container = kind == ProcessSpec::Kind::Container;
  std::set<std::string> keys = {"name",          "env",           "domain_id",   "sim_time",    "respawn",
                                "respawn_delay", "respawn_max_delay", "respawn_max", "required", "shutdown_timeout",
                                "depends_on",    "ready",         "enclave"};
  if (container) keys.insert({"components", "namespace"});
  else keys.insert("cmd");
  std::string what = container ? "container" : "executable";
  if (!check_keys(s, n, what, keys)) return;
  ProcessSpec p;
  p.kind = kind;
  p.where = at(s, n);
  auto name = scalar(s, n, "name", true, what);
  if (!name) return;
  p.name = *name;
  what += " '" + p.name + "'";
  for (auto& q : plan_.processes)
    if (q.name == p.name) err(s, n["name"], what + ": name already used at " + q.where);
  if (auto e = n["env"]) {
    if (!e.IsMap()) err(s, e, what + ": env must be a map of NAME: value");
    else
      for (auto it = e.begin(); it != e.end(); ++it)
        if (auto v = subst(s, it->second)) p.env[it->first.Scalar()] = *v;
  }
  // The DDS Security enclave whose credentials the process uses when ROS_SECURITY_ENABLE
  // is set (core/security.hpp): given to it as ROS_SECURITY_ENCLAVE_OVERRIDE.
  if (auto e = scalar(s, n, "enclave", false, what)) {
    if (auto why = security::enclave_error(*e); !why.empty())
      err(s, n["enclave"], what + ": enclave '" + *e + "': " + why);
    else if (p.env.count("ROS_SECURITY_ENCLAVE_OVERRIDE"))
      err(s, n["enclave"], what + ": give the enclave once, as `enclave:` or in env, not both");
    else p.env["ROS_SECURITY_ENCLAVE_OVERRIDE"] = *e;
  }
  if (auto d = number(s, n, "domain_id", what, 0, 232)) p.domain_id = static_cast<int>(*d);
  if (auto b = boolean(s, n, "sim_time", what)) p.sim_time = *b;
  if (auto b = boolean(s, n, "respawn", what)) p.respawn = *b;
  if (auto b = boolean(s, n, "required", what)) p.required = *b;
  if (auto d = number(s, n, "respawn_delay", what, 0, 3600)) p.respawn_delay_s = *d;
  if (auto d = number(s, n, "respawn_max_delay", what, 0, 3600)) p.respawn_max_delay_s = *d;
  if (auto d = number(s, n, "respawn_max", what, -1, 1e6)) p.respawn_max = static_cast<int>(*d);
  if (auto d = number(s, n, "shutdown_timeout", what, 0.1, 600)) p.shutdown_timeout_s = *d;
  p.ready.kind = container ? Readiness::Kind::Active : Readiness::Kind::Started;
  if (auto r = n["ready"])
    if (auto rr = parse_ready(s, r, what)) {
      if (!container && rr->kind == Readiness::Kind::Active)
        err(s, r, what + ": 'active' readiness needs dockline components (use a container, or {topic: ...})");
      else p.ready = *rr;
    }
  if (auto deps = n["depends_on"]) {
    if (!deps.IsSequence()) err(s, deps, what + ": depends_on must be a list");
    else
      for (auto d : deps) {
        Dependency dep;
        dep.where = at(s, d);
        if (d.IsScalar()) {
          dep.process = subst(s, d).value_or("");
        } else {
          if (!check_keys(s, d, what + " depends_on entry", {"process", "ready", "timeout"})) continue;
          dep.process = scalar(s, d, "process", true, what + " depends_on entry").value_or("");
          if (auto r = d["ready"]) dep.ready = parse_ready(s, r, what + " depends_on '" + dep.process + "'");
          if (auto t = number(s, d, "timeout", what + " depends_on", 0.1, 3600)) dep.timeout_s = *t;
        }
        p.depends_on.push_back(dep);
      }
  }
  if (container) {
    std::string default_ns = scalar(s, n, "namespace", false, what).value_or("");
    auto comps = n["components"];
    if (!comps || !comps.IsSequence() || comps.size() == 0) err(s, comps ? comps : n, what + ": needs a non-empty list 'components'");
    else {
      for (auto c : comps) parse_component(s, c, p, default_ns);
      std::set<std::string> seen;
      for (auto& c : p.components)
        if (!seen.insert(node_fqn(c.ns, c.name)).second)
          err(s, n, what + ": two components are named " + node_fqn(c.ns, c.name));
    }
  } else {
    auto cmd = n["cmd"];
    if (!cmd) err(s, n, what + ": missing 'cmd' (a list: [program, arg, ...])");
    else if (cmd.IsScalar()) {
      std::istringstream w(subst(s, cmd).value_or(""));
      for (std::string a; w >> a;) p.cmd.push_back(a);
    } else if (cmd.IsSequence()) {
      for (auto a : cmd)
        if (auto v = subst(s, a)) p.cmd.push_back(*v);
    } else err(s, cmd, what + ": cmd must be a list");
    if (p.cmd.empty() && cmd) err(s, cmd, what + ": cmd is empty");
  }
  plan_.processes.push_back(std::move(p));
}

void Parser::parse_actions(Scope& s, const YAML::Node& list) {
  for (auto a : list) {
    if (!a.IsMap() || a.size() != 1) {
      err(s, a, "each launch action is a map with one key (arg, let, env, include, container, executable)");
      continue;
    }
    auto key = a.begin()->first.Scalar();
    auto body = a.begin()->second;
    if (key == "arg") {
      if (!check_keys(s, body, "arg", {"name", "default", "description", "choices"})) continue;
      auto name = scalar(s, body, "name", true, "arg");
      if (!name) continue;
      if (!s.vars.count(*name)) {
        if (body["default"]) {
          if (auto v = subst(s, body["default"])) s.vars[*name] = *v;
        } else
          err(s, body, "argument '" + *name + "' has no default and was not given (pass " + *name + ":=VALUE)");
      }
      if (auto ch = body["choices"]; ch && ch.IsSequence() && s.vars.count(*name)) {
        bool found = false;
        std::string all;
        for (auto c : ch) {
          found |= c.Scalar() == s.vars[*name];
          all += (all.empty() ? "" : ", ") + c.Scalar();
        }
        if (!found) err(s, body, "argument '" + *name + "' = '" + s.vars[*name] + "' is not one of: " + all);
      }
      if (stack_.size() == 1) plan_.args[*name] = s.vars[*name];
    } else if (key == "let") {
      if (!check_keys(s, body, "let", {"name", "value"})) continue;
      auto name = scalar(s, body, "name", true, "let");
      auto v = scalar(s, body, "value", true, "let");
      if (name && v) s.vars[*name] = *v;
    } else if (key == "env") {
      if (!check_keys(s, body, "env", {"name", "value"})) continue;
      auto name = scalar(s, body, "name", true, "env");
      auto v = scalar(s, body, "value", true, "env");
      if (name && v) plan_.env[*name] = *v;
    } else if (key == "include") {
      if (!check_keys(s, body, "include", {"file", "args"})) continue;
      auto file = scalar(s, body, "file", true, "include");
      if (!file) continue;
      fs::path fp(*file);
      if (fp.is_relative()) fp = fs::path(s.file).parent_path() / fp;
      std::map<std::string, std::string> given;
      if (auto args = body["args"]) {
        if (!args.IsMap()) err(s, args, "include: args must be a map");
        else
          for (auto it = args.begin(); it != args.end(); ++it)
            if (auto v = subst(s, it->second)) given[it->first.Scalar()] = *v;
      }
      parse_file(fp.lexically_normal().string(), given, at(s, body), false);
    } else if (key == "container") {
      parse_process(s, body, ProcessSpec::Kind::Container);
    } else if (key == "executable") {
      parse_process(s, body, ProcessSpec::Kind::Executable);
    } else {
      err(s, a, "unknown launch action '" + key + "' (known: arg, let, env, include, container, executable)");
    }
  }
}

void Parser::parse_file(const std::string& path, const std::map<std::string, std::string>& given,
                        const std::string& from, bool top) {
  std::string prefix = from.empty() ? "" : from + ": ";
  if (std::find(stack_.begin(), stack_.end(), path) != stack_.end()) {
    errors.push_back(prefix + "include cycle: " + path + " includes itself");
    return;
  }
  if (!fs::exists(path)) {
    errors.push_back(prefix + (top ? "launch file '" : "included file '") + path + "' not found");
    return;
  }
  YAML::Node root;
  try {
    root = load_yaml_file(path, top ? "launch file" : "included launch file");
  } catch (const Error& e) {
    errors.push_back(prefix + e.what());
    return;
  }
  Scope s{path, given};
  if (!root.IsMap() || !root["launch"]) {
    errors.push_back(path + ":1: a launch file is a map with the key 'launch' (a list of actions)");
    return;
  }
  for (auto it = root.begin(); it != root.end(); ++it)
    if (it->first.Scalar() != "launch") err(s, it->first, "unknown top-level key '" + it->first.Scalar() + "' (only 'launch')");
  if (!root["launch"].IsSequence()) {
    err(s, root["launch"], "'launch' must be a list of actions");
    return;
  }
  // Arguments given that the file does not declare are mistakes (typos).
  std::set<std::string> declared;
  for (auto a : root["launch"])
    if (a.IsMap() && a["arg"] && a["arg"].IsMap() && a["arg"]["name"]) declared.insert(a["arg"]["name"].Scalar());
  for (auto& [k, v] : given)
    if (!declared.count(k))
      errors.push_back(prefix + path + ": argument '" + k + "' is not declared by this file" +
                       (declared.empty() ? "" : " (declared: " + join({declared.begin(), declared.end()}, ", ") + ")"));
  stack_.push_back(path);
  parse_actions(s, root["launch"]);
  stack_.pop_back();
}

void Parser::finish() {
  std::set<std::string> names;
  for (auto& p : plan_.processes) names.insert(p.name);
  for (auto& p : plan_.processes)
    for (auto& d : p.depends_on) {
      if (!names.count(d.process)) errors.push_back(d.where + ": '" + p.name + "' depends on unknown process '" + d.process + "'");
      if (d.process == p.name) errors.push_back(d.where + ": '" + p.name + "' depends on itself");
      if (d.ready && d.ready->kind == Readiness::Kind::Active)
        for (auto& q : plan_.processes)
          if (q.name == d.process && q.kind != ProcessSpec::Kind::Container)
            errors.push_back(d.where + ": 'active' readiness of executable '" + q.name + "' cannot be known");
    }
  // Dependency cycles would wait forever.
  std::map<std::string, int> state;
  std::function<bool(const std::string&)> visit = [&](const std::string& n) -> bool {
    if (state[n] == 1) return false;
    if (state[n] == 2) return true;
    state[n] = 1;
    for (auto& p : plan_.processes)
      if (p.name == n)
        for (auto& d : p.depends_on)
          if (names.count(d.process) && !visit(d.process)) return false;
    state[n] = 2;
    return true;
  };
  for (auto& p : plan_.processes)
    if (!visit(p.name)) {
      errors.push_back(p.where + ": depends_on cycle through '" + p.name + "'");
      break;
    }
  if (plan_.processes.empty() && errors.empty()) errors.push_back(plan_.file + ": nothing to launch (no container or executable)");
}

}  // namespace

LaunchError::LaunchError(std::vector<std::string> errs) : Error(join(errs)), errors_(std::move(errs)) {}

std::string share_dir() {
  if (const char* s = std::getenv("DOCKLINE_SHARE")) return s;
  return DOCKLINE_SOURCE_DIR;
}

LaunchPlan load_launch(const std::string& path, const LoadOptions& opts) {
  LaunchPlan plan;
  plan.file = fs::absolute(path).lexically_normal().string();
  Parser p(plan, opts);
  p.parse_file(plan.file, opts.args, "", true);
  p.finish();
  if (!p.errors.empty()) throw LaunchError(p.errors);
  return plan;
}

std::string container_spec_yaml(const ProcessSpec& p) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name;
  if (p.domain_id) e << YAML::Key << "domain_id" << YAML::Value << *p.domain_id;
  e << YAML::Key << "sim_time" << YAML::Value << p.sim_time;
  e << YAML::Key << "components" << YAML::Value << YAML::BeginSeq;
  for (auto& c : p.components) {
    e << YAML::BeginMap << YAML::Key << "type" << YAML::Value << c.type << YAML::Key << "name" << YAML::Value << c.name
      << YAML::Key << "namespace" << YAML::Value << c.ns;
    e << YAML::Key << "remap" << YAML::Value << YAML::BeginMap;
    for (auto& [k, v] : c.remaps) e << YAML::Key << k << YAML::Value << v;
    e << YAML::EndMap;
    e << YAML::Key << "params" << YAML::Value << YAML::BeginSeq;
    for (auto& a : c.params)
      e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << a.name << YAML::Key << "value" << YAML::Value
        << a.value << YAML::Key << "where" << YAML::Value << a.where << YAML::EndMap;
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return e.c_str();
}

ContainerSpec load_container_spec(const std::string& path) {
  ContainerSpec cs;
  YAML::Node r;
  try {
    r = YAML::LoadFile(path);
    cs.name = r["name"].as<std::string>();
    if (r["domain_id"]) cs.domain_id = r["domain_id"].as<int>();
    cs.sim_time = r["sim_time"] && r["sim_time"].as<bool>();
    for (auto c : r["components"]) {
      ComponentConfig cc;
      cc.type = c["type"].as<std::string>();
      cc.name = c["name"].as<std::string>();
      cc.ns = c["namespace"] ? c["namespace"].as<std::string>() : "";
      for (auto it = c["remap"].begin(); it != c["remap"].end(); ++it)
        cc.remaps[it->first.as<std::string>()] = it->second.as<std::string>();
      for (auto a : c["params"]) cc.params.push_back({a["name"].as<std::string>(), a["value"], a["where"].as<std::string>()});
      cs.components.push_back(std::move(cc));
    }
  } catch (const YAML::Exception& e) {
    throw Error(path + ": bad container spec: " + e.what());
  }
  return cs;
}

}  // namespace dockline::bringup
