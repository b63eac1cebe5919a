// launch, container, run, component: starting components.
#include <signal.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "cli.hpp"
#include "dockline/bringup/launch.hpp"
#include "dockline/bringup/runner.hpp"
#include "dockline/core/component.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/log.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/core/runtime.hpp"

namespace dockline::cli {

namespace {

// Blocks SIGINT/SIGTERM in every thread; the main thread waits for them.
sigset_t block_stop_signals() {
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGINT);
  sigaddset(&s, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &s, nullptr);
  return s;
}

int host_components(const std::string& name, std::optional<int> domain, bool sim_time,
                    const std::vector<ComponentConfig>& comps) {
  sigset_t stop = block_stop_signals();
  lockstep::detail::require_ready_call();  // before the runtime (and its agent) starts
  RuntimeOptions o;
  o.domain_id = domain;
  o.process_name = name;
  o.clock = sim_time ? ClockSource::Sim : ClockSource::Wall;
  Runtime::init(o);
  auto log = get_logger(name);
  Registry::get().load_plugins();
  std::vector<std::unique_ptr<ComponentHost>> hosts;
  // An unknown type or invalid parameters (which `dockline launch` rejects before starting
  // anything) stop the start. A constructor that throws leaves that component in ERROR
  // while the others run; with none left to run the process ends (and its launch's respawn
  // policy decides).
  try {
    for (auto& c : comps) hosts.push_back(std::make_unique<ComponentHost>(c));
  } catch (const std::exception& e) {
    log->critical("{}", e.what());
    hosts.clear();
    disable_dds_logging();
    return 3;
  }
  std::string failed;
  std::size_t running = 0;
  for (auto& h : hosts) {
    if (h->failed()) failed += (failed.empty() ? "" : ", ") + h->context().fqn();
    else ++running;
  }
  if (running == 0 && !failed.empty()) {
    log->critical("nothing to run: {} failed to configure", failed);
    hosts.clear();
    disable_dds_logging();
    return 3;
  }
  for (auto& h : hosts) h->start();
  // Lockstep: this process answers the world's roll call only now, with its components'
  // subscriptions in place.
  lockstep::detail::set_ready();
  if (failed.empty()) log->info("{} component(s) running", hosts.size());
  else log->error("{} of {} component(s) running; failed to configure (ERROR): {}", running, hosts.size(), failed);
  int sig = 0;
  sigwait(&stop, &sig);
  log->info("stopping ({})", strsignal(sig));
  // Reverse order: consumers go before the producers they read.
  for (auto it = hosts.rbegin(); it != hosts.rend(); ++it) (*it)->stop();
  hosts.clear();
  disable_dds_logging();
  return failed.empty() ? 0 : 3;
}

std::map<std::string, std::string> launch_args(std::vector<std::string>& rest) {
  std::map<std::string, std::string> args;
  for (auto it = rest.begin(); it != rest.end();) {
    auto p = it->find(":=");
    if (p == std::string::npos) {
      ++it;
      continue;
    }
    args[it->substr(0, p)] = it->substr(p + 2);
    it = rest.erase(it);
  }
  return args;
}


// --env TARGET:NAME=VALUE: one process's environment on top of the launch file's. TARGET
// is a process name, or a fully qualified component name (the process that hosts it).
void apply_env_overrides(bringup::LaunchPlan& plan, const std::vector<std::string>& overrides) {
  for (auto& o : overrides) {
    const auto colon = o.find(':');
    const auto eq = o.find('=', colon == std::string::npos ? 0 : colon);
    if (colon == std::string::npos || eq == std::string::npos || eq == colon + 1 || colon == 0)
      throw Error("--env '" + o + "': expected PROCESS:NAME=VALUE (PROCESS: a process name or a component such as /vehicle/guidance)");
    const std::string target = o.substr(0, colon), name = o.substr(colon + 1, eq - colon - 1), value = o.substr(eq + 1);
    bringup::ProcessSpec* hit = nullptr;
    std::string names;
    for (auto& p : plan.processes) {
      names += (names.empty() ? "" : ", ") + p.name;
      if (p.name == target) hit = &p;
      for (auto& c : p.components)
        if (node_fqn(c.ns, c.name) == target) hit = &p;
    }
    if (!hit) throw Error("--env '" + o + "': no process or component '" + target + "' in " + plan.file + " (processes: " + names + ")");
    hit->env[name] = value;
  }
}

}  // namespace

int cmd_launch(Args a) {
  bool check_only = a.flag("--check");
  bool print = a.flag("--print");
  std::vector<std::string> env_overrides;
  while (auto e = a.option("--env")) env_overrides.push_back(*e);
  a.no_more_options();
  auto& rest = a.rest();
  auto args = launch_args(rest);
  if (rest.size() != 1)
    throw Error("usage: dockline launch FILE [name:=value ...] [--env PROCESS:NAME=VALUE ...] [--check] [--print]");
  Registry::get().load_plugins();
  bringup::LoadOptions lo;
  lo.args = args;
  bringup::LaunchPlan plan;
  try {
    plan = bringup::load_launch(rest[0], lo);
  } catch (const bringup::LaunchError& e) {
    for (auto& l : e.errors()) std::fprintf(stderr, "%s\n", l.c_str());
    std::fprintf(stderr, "dockline launch: %zu error(s); nothing was started\n", e.errors().size());
    return 2;
  }
  apply_env_overrides(plan, env_overrides);
  if (print || check_only) {
    for (auto& p : plan.processes) {
      std::printf("%s %s (%s)\n", p.kind == bringup::ProcessSpec::Kind::Container ? "container" : "executable",
                  p.name.c_str(), p.where.c_str());
      for (auto& c : p.components) std::printf("  %s  %s  %zu parameter(s)\n", node_fqn(c.ns, c.name).c_str(),
                                               c.type.c_str(), c.params.size());
      for (auto& [k, v] : p.env) std::printf("  env %s=%s\n", k.c_str(), v.c_str());
    }
    if (check_only) {
      std::printf("%s: ok\n", plan.file.c_str());
      return 0;
    }
  }
  // The launcher itself talks DDS (readiness) with the same configuration as its processes.
  for (auto& [k, v] : plan.env) setenv(k.c_str(), v.c_str(), 1);
  init_runtime("launch");
  bringup::RunOptions ro;
  ro.dockline_exe = self_exe();
  int rc = bringup::run_launch(plan, ro);
  disable_dds_logging();
  return rc;
}

int cmd_container(Args a) {
  auto spec = a.option("--spec");
  a.no_more_options();
  if (!spec) throw Error("usage: dockline container --spec FILE");
  auto cs = bringup::load_container_spec(*spec);
  return host_components(cs.name, cs.domain_id, cs.sim_time, cs.components);
}

int cmd_run(Args a) {
  ComponentConfig c;
  c.name = a.option("--name").value_or("");
  c.ns = a.option("--ns").value_or("");
  bool sim = a.flag("--sim-time");
  std::vector<std::string> files;
  while (auto f = a.option("--params-file")) files.push_back(*f);
  std::vector<std::string> inline_params;
  while (auto p = a.option("-p")) inline_params.push_back(*p);
  a.no_more_options();
  if (a.rest().size() != 1)
    throw Error("usage: dockline run TYPE [--name N] [--ns NS] [--params-file F ...] [-p key:=value ...] [--sim-time]");
  c.type = a.rest()[0];
  if (c.name.empty()) {
    auto p = c.type.rfind(':');
    c.name = c.type.substr(p == std::string::npos ? 0 : p + 1);
    for (auto& ch : c.name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  std::string fqn = node_fqn(c.ns, c.name);
  for (auto& f : files) {
    auto v = load_param_file(f, fqn);
    c.params.insert(c.params.end(), v.begin(), v.end());
  }
  for (auto& p : inline_params) {
    auto eq = p.find(":=");
    if (eq == std::string::npos) throw Error("-p " + p + ": expected key:=value");
    c.params.push_back({p.substr(0, eq), YAML::Load(p.substr(eq + 2)), "command line -p " + p});
  }
  return host_components(c.name, std::nullopt, sim, {c});
}

namespace {
// A component's parameters as a Markdown table (its README embeds it, tests/readme checks it).
void print_params_markdown(const ParamSchema& schema) {
  std::printf("| parameter | type | default | unit | range | description |\n|---|---|---|---|---|---|\n");
  for (auto& s : schema.specs()) {
    std::string def = s.default_value ? "`" + to_yaml_text(*s.default_value) + "`" : "required";
    std::string range;
    if (s.min || s.max) range = "[" + (s.min ? bound_text(s, *s.min) : "") + ", " + (s.max ? bound_text(s, *s.max) : "") + "]";
    if (!s.choices.empty()) {
      for (auto& c : s.choices) range += (range.empty() ? "" : ", ") + c;
    }
    std::string desc = s.description + (s.read_only ? " (read-only)" : "");
    for (auto* t : {&desc, &range}) {
      std::string esc;
      for (char ch : *t) esc += ch == '|' ? std::string("\\|") : std::string(1, ch);
      *t = esc;
    }
    std::printf("| `%s` | %s | %s | %s | %s | %s |\n", s.name.c_str(), param_type_name(s.type), def.c_str(),
                s.unit.c_str(), range.c_str(), desc.c_str());
  }
}
}  // namespace

int cmd_component(Args a) {
  bool verbose = a.flag("-v");
  a.no_more_options();
  if (a.rest().size() == 2 && a.rest()[0] == "params") {
    Registry::get().load_plugins();
    const ComponentInfo* info = Registry::get().find(a.rest()[1]);
    if (!info) throw Error("unknown component type '" + a.rest()[1] + "' (dockline component list)");
    print_params_markdown(info->schema());
    return 0;
  }
  if (a.rest().empty() || a.rest()[0] != "list")
    throw Error("usage: dockline component list [-v] | dockline component params TYPE");
  Registry::get().load_plugins();
  for (auto* i : Registry::get().all()) {
    std::printf("%s  %s\n", i->type.c_str(), i->description.c_str());
    if (!verbose) continue;
    std::printf("  from %s\n", i->library.c_str());
    const ParamSchema schema = i->schema();  // a value: iterating a temporary would dangle
    for (auto& s : schema.specs()) {
      std::string def = s.default_value ? to_yaml_text(*s.default_value) : "(required)";
      std::string range;
      if (s.min || s.max)
        range = " [" + (s.min ? bound_text(s, *s.min) : "") + ", " + (s.max ? bound_text(s, *s.max) : "") + "]";
      std::printf("  %-24s %-9s %-10s %s%s%s  %s\n", s.name.c_str(), param_type_name(s.type), s.unit.c_str(),
                  def.c_str(), range.c_str(), s.read_only ? " read-only" : "", s.description.c_str());
    }
  }
  return 0;
}

}  // namespace dockline::cli
