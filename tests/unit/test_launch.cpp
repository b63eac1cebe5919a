#include <catch2/catch.hpp>

#include "dockline/bringup/launch.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::bringup;
using dockline::testing::TempDir;

namespace {
void load_test_components() {
  static bool once = [] {
    Registry::get().load_library(std::string(DOCKLINE_TEST_PLUGIN_DIR) + "/libdockline_test_components.so");
    return true;
  }();
  (void)once;
}

// The errors of loading `text` as a launch file (empty when it is valid).
std::vector<std::string> errors_of(const TempDir& d, const std::string& text, std::map<std::string, std::string> args = {}) {
  load_test_components();
  auto f = d.write("bad.launch.yaml", text);
  try {
    load_launch(f, {args, true});
    return {};
  } catch (const LaunchError& e) {
    return e.errors();
  }
}

bool has(const std::vector<std::string>& errs, const std::string& text) {
  for (auto& e : errs)
    if (e.find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("a complete launch file parses with args, env, includes and overrides", "[launch]") {
  load_test_components();
  TempDir d;
  d.write("params.yaml", "/**:\n  ros__parameters:\n    rate: 20.0\n/v/talker:\n  ros__parameters:\n    mode: zeros\n");
  d.write("inc.launch.yaml", R"Y(launch:
  - arg: {name: who}
  - executable:
      name: $(var who)_tool
      cmd: [echo, "hello $(var who)"]
      depends_on: [{process: main, ready: active, timeout: 5}]
)Y");
  auto f = d.write("main.launch.yaml", R"Y(launch:
  - arg: {name: ns, default: v}
  - arg: {name: rate, default: "50.0"}
  - let: {name: node, value: talker}
  - env: {name: DOCKLINE_TEST_VAR, value: "$(var ns)-x"}
  - container:
      name: main
      namespace: $(var ns)
      respawn: true
      respawn_delay: 0.5
      components:
        - type: test::Talker
          name: $(var node)
          params_file: params.yaml
          params: {rate: $(var rate)}
          remap: {chatter: /elsewhere}
        - {type: test::Listener, name: listener, namespace: other}
  - include: {file: inc.launch.yaml, args: {who: sonar}}
)Y");
  auto plan = load_launch(f, {{{"rate", "75"}}, true});
  REQUIRE(plan.processes.size() == 2);
  auto& c = plan.processes[0];
  CHECK(c.name == "main");
  CHECK(c.respawn);
  CHECK(c.respawn_delay_s == 0.5);
  REQUIRE(c.components.size() == 2);
  CHECK(c.components[0].ns == "v");
  CHECK(c.components[0].name == "talker");
  CHECK(c.components[0].remaps.at("chatter") == "/elsewhere");
  CHECK(c.components[1].ns == "other");
  Params p(Registry::get().find("test::Talker")->schema(), c.components[0].params, "/v/talker");
  CHECK(p.get<double>("rate") == 75.0);  // inline (from the command line arg) beats the file
  CHECK(p.get<std::string>("mode") == "zeros");
  CHECK(plan.env.at("DOCKLINE_TEST_VAR") == "v-x");
  auto& e = plan.processes[1];
  CHECK(e.name == "sonar_tool");
  CHECK(e.cmd == std::vector<std::string>{"echo", "hello sonar"});
  REQUIRE(e.depends_on.size() == 1);
  CHECK(e.depends_on[0].ready->kind == Readiness::Kind::Active);
}

TEST_CASE("YAML syntax errors give file:line", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, "launch:\n  - container: {name: x\n");
  REQUIRE(errs.size() == 1);
  CHECK(has(errs, "bad.launch.yaml:"));
  CHECK(has(errs, "YAML syntax error"));
}

TEST_CASE("an include or a parameter file that is a directory is an error with its line, not an escaped stream error",
          "[launch]") {
  TempDir d;
  auto errs = errors_of(d, "launch:\n  - include: {file: " + d.path() + "}\n");
  CHECK(has(errs, "bad.launch.yaml:2: "));
  CHECK(has(errs, d.path() + ": cannot read included launch file: it is a directory"));
  auto errs2 = errors_of(d, "launch:\n  - container:\n      name: c\n      components:\n        - {type: t, name: n, params_file: " +
                                d.path() + "}\n");
  CHECK(has(errs2, ": cannot read parameter file: it is a directory"));
}

TEST_CASE("unknown keys and actions are named with their line", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, R"Y(launch:
  - container:
      name: x
      respwn: true
      components: [{type: test::Talker, name: t, parms: {}}]
  - nodes: {}
)Y");
  CHECK(has(errs, "bad.launch.yaml:4: unknown key 'respwn' in container"));
  CHECK(has(errs, "bad.launch.yaml:5: unknown key 'parms' in component"));
  CHECK(has(errs, "bad.launch.yaml:6: unknown launch action 'nodes'"));
}

TEST_CASE("unknown component types list the known ones", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, "launch:\n  - container:\n      name: x\n      components:\n        - {type: test::Nope, name: n}\n");
  REQUIRE(errs.size() == 1);
  CHECK(has(errs, "bad.launch.yaml:5: component 'n': unknown component type 'test::Nope'"));
  CHECK(has(errs, "test::Talker"));
}

TEST_CASE("parameters of the wrong type or out of range refuse the launch", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, R"Y(launch:
  - container:
      name: x
      components:
        - type: test::Talker
          name: t
          params:
            rate: 5000
            payload_size: big
            colour: red
        - {type: test::Broken, name: b}
)Y");
  CHECK(has(errs, "bad.launch.yaml:8: /t: rate: value 5000.0 is above the maximum 1000.0"));
  CHECK(has(errs, "bad.launch.yaml:9: /t: payload_size: expected int, got 'big'"));
  CHECK(has(errs, "bad.launch.yaml:10: /t: unknown parameter 'colour'"));
  CHECK(has(errs, "bad.launch.yaml:11: /b: required parameter 'gain'"));
}

TEST_CASE("errors in a parameter file point into that file", "[launch]") {
  TempDir d;
  d.write("p.yaml", "/**:\n  ros__parameters:\n    rate: fast\n");
  auto errs = errors_of(d, "launch:\n  - container:\n      name: x\n      components:\n        - {type: test::Talker, name: t, params_file: p.yaml}\n");
  REQUIRE(errs.size() == 1);
  CHECK(has(errs, "p.yaml:3: /t: rate: expected double, got 'fast'"));
}

TEST_CASE("missing includes, parameter files and arguments are errors", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, R"Y(launch:
  - arg: {name: must}
  - include: {file: nowhere.launch.yaml}
  - container:
      name: x
      components: [{type: test::Talker, name: t, params_file: none.yaml}]
  - executable: {name: e, cmd: [echo, $(var undeclared)]}
)Y", {{"typo", "1"}});
  CHECK(has(errs, "argument 'must' has no default and was not given"));
  CHECK(has(errs, "bad.launch.yaml:3: included file"));
  CHECK(has(errs, "nowhere.launch.yaml' not found"));
  CHECK(has(errs, "parameter file 'none.yaml' not found"));
  CHECK(has(errs, "unknown argument 'undeclared'"));
  CHECK(has(errs, "argument 'typo' is not declared by this file"));
}

TEST_CASE("dependency mistakes are caught before anything starts", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, R"Y(launch:
  - executable: {name: a, cmd: [true], depends_on: [b]}
  - executable: {name: b, cmd: [true], depends_on: [a, ghost]}
  - executable: {name: a, cmd: [true]}
  - executable: {name: c, cmd: [true], depends_on: [{process: b, ready: active}]}
)Y");
  CHECK(has(errs, "depends on unknown process 'ghost'"));
  CHECK(has(errs, "depends_on cycle"));
  CHECK(has(errs, "bad.launch.yaml:4: executable 'a': name already used"));
  CHECK(has(errs, "'active' readiness of executable 'b' cannot be known"));
}

TEST_CASE("values out of range in process settings are refused", "[launch]") {
  TempDir d;
  auto errs = errors_of(d, "launch:\n  - executable: {name: e, cmd: [true], respawn: yes, shutdown_timeout: -1, domain_id: 500}\n");
  CHECK(has(errs, "'respawn' must be true or false"));
  CHECK(has(errs, "'shutdown_timeout' = -1 is out of range"));
  CHECK(has(errs, "'domain_id' = 500 is out of range"));
}

TEST_CASE("the shipped launch files are valid", "[launch]") {
  load_test_components();
  Registry::get().load_plugins();
  CHECK_NOTHROW(load_launch(dockline::testing::source_dir() + "/tests/data/talker_listener.launch.yaml"));
}
