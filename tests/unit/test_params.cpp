#include <catch2/catch.hpp>

#include "dockline/base/error.hpp"
#include "dockline/base/params.hpp"
#include "test_support.hpp"

using namespace dockline;
using dockline::testing::TempDir;

namespace {
ParamSchema sonar_schema() {
  return ParamSchema()
      .add_double("range", 30.0, "m", "maximum range")
      .range(0.5, 60)
      .add_int("beams", 512, "", "beam count")
      .range(1, 768)
      .add_string("backend", "sim", "data source")
      .choices({"sim", "oculus"})
      .add_bool("stripes", true, "simulate stripes")
      .add_doubles("gain_curve", std::vector<double>{0, 1}, "dB", "gain per range")
      .add_double("max_depth", std::nullopt, "m", "safety limit: no default")
      .range(0, 200)
      .add_int("ping_rate", 10, "Hz", "read-only at run time")
      .read_only();
}
std::vector<ParamAssignment> yaml(const std::string& text) { return flatten_params(YAML::Load(text), "test.yaml"); }
}  // namespace

TEST_CASE("defaults apply and set values override them", "[params]") {
  Params p(sonar_schema(), yaml("{max_depth: 10, range: 45}"), "/v/sonar");
  CHECK(p.get<double>("range") == 45.0);
  CHECK(p.get<int>("beams") == 512);
  CHECK(p.get<std::string>("backend") == "sim");
  CHECK(p.get<bool>("stripes"));
  CHECK(p.get<std::vector<double>>("gain_curve") == std::vector<double>{0, 1});
  CHECK(p.get<double>("max_depth") == 10.0);
}

TEST_CASE("an integer is accepted for a double, not the other way round", "[params]") {
  CHECK_NOTHROW(Params(sonar_schema(), yaml("{max_depth: 10}"), "/n"));
  auto errs = validate_params(sonar_schema(), yaml("{max_depth: 1, beams: 2.5}"), "/n");
  REQUIRE(errs.size() == 1);
  CHECK(errs[0] == "test.yaml:1: /n: beams: expected int, got '2.5'");
}

TEST_CASE("every problem is reported with file, line, node and key", "[params]") {
  auto errs = validate_params(sonar_schema(),
                              yaml("range: 99\nbackend: laser\nstripes: maybe\nbogus: 1\ngain_curve: [1, x]\n"), "/v/s");
  REQUIRE(errs.size() == 6);
  CHECK(errs[0] == "test.yaml:1: /v/s: range: value 99.0 is above the maximum 60.0");
  CHECK(errs[1] == "test.yaml:2: /v/s: backend: 'laser' is not one of: sim, oculus");
  CHECK(errs[2] == "test.yaml:3: /v/s: stripes: expected bool, got 'maybe'");
  CHECK(errs[3].find("test.yaml:4: /v/s: unknown parameter 'bogus'") == 0);
  CHECK(errs[4] == "test.yaml:5: /v/s: gain_curve: expected double[], got 'x' (element 1)");
  CHECK(errs[5].find("required parameter 'max_depth'") != std::string::npos);
}

TEST_CASE("a quoted number is a string, not a number", "[params]") {
  auto errs = validate_params(sonar_schema(), yaml("{max_depth: '10'}"), "/n");
  REQUIRE(errs.size() == 1);
  CHECK(errs[0].find("expected double") != std::string::npos);
}

TEST_CASE("a bad schema default is a programming error caught at declaration", "[params]") {
  CHECK_THROWS_WITH(ParamSchema().add_double("x", 5.0, "m", "").range(0, 1),
                    Catch::Contains("default of parameter 'x'"));
  CHECK_THROWS_WITH(ParamSchema().add_bool("x", true, "").add_bool("x", false, ""), Catch::Contains("declared twice"));
}

TEST_CASE("parameter files: wildcard first, then the node's own section", "[params]") {
  TempDir d;
  auto f = d.write("p.yaml", R"(/**:
  ros__parameters:
    range: 20.0
    max_depth: 5
/vehicle/sonar:
  ros__parameters:
    range: 40.0
other:
  ros__parameters:
    range: 1.0
)");
  auto a = load_param_file(f, "/vehicle/sonar");
  Params p(sonar_schema(), a, "/vehicle/sonar");
  CHECK(p.get<double>("range") == 40.0);
  CHECK(p.get<double>("max_depth") == 5.0);
  auto b = load_param_file(f, "/dock/other");
  Params q(sonar_schema(), b, "/dock/other");
  CHECK(q.get<double>("range") == 1.0);
}

TEST_CASE("nested maps flatten to dotted names", "[params]") {
  auto a = yaml("{limits: {depth: 3, payout: 9}}");
  REQUIRE(a.size() == 2);
  CHECK(a[0].name == "limits.depth");
  CHECK(a[1].name == "limits.payout");
}

TEST_CASE("malformed parameter files name the file and line", "[params]") {
  TempDir d;
  CHECK_THROWS_WITH(load_param_file(d.write("a.yaml", "a: [1, 2\n"), "/n"), Catch::Contains("a.yaml:") &&
                                                                                 Catch::Contains("YAML syntax error"));
  CHECK_THROWS_WITH(load_param_file(d.write("b.yaml", "n:\n  params: {}\n"), "/n"),
                    Catch::Contains("b.yaml:1: section 'n' has no 'ros__parameters' map"));
  CHECK_THROWS_WITH(load_param_file(d.path() + "/missing.yaml", "/n"), Catch::Contains("cannot read"));
  // A directory (tools/fuzz.sh's launch target found it: the stream's own
  // std::ios_base::failure escaped every loader) is named as such.
  CHECK_THROWS_WITH(load_param_file(d.path(), "/n"), Catch::Contains(d.path() + ": cannot read parameter file: it is a directory"));
}

TEST_CASE("runtime set checks type, range, read-only and the component's validator", "[params]") {
  Params p(sonar_schema(), yaml("{max_depth: 10}"), "/v/sonar");
  ParamValue old;
  CHECK_FALSE(p.set("range", "50", &old));
  CHECK(std::get<double>(old) == 30.0);
  CHECK(p.get<double>("range") == 50.0);
  CHECK(p.set("range", "70", nullptr)->find("above the maximum") != std::string::npos);
  CHECK(p.set("range", "far", nullptr)->find("expected double") != std::string::npos);
  CHECK(p.set("ping_rate", "5", nullptr)->find("read-only") != std::string::npos);
  CHECK(p.set("nope", "5", nullptr)->find("unknown parameter") != std::string::npos);
  p.set_validator([](const std::string& n, const ParamValue& v) -> std::optional<std::string> {
    if (n == "range" && std::get<double>(v) < 1.0) return "too short for docking";
    return std::nullopt;
  });
  CHECK(p.set("range", "0.7", nullptr)->find("refused by /v/sonar: too short for docking") != std::string::npos);
  CHECK(p.get<double>("range") == 50.0);
}

TEST_CASE("values print as YAML that parses back", "[params]") {
  CHECK(to_yaml_text(ParamValue{true}) == "true");
  CHECK(to_yaml_text(ParamValue{int64_t{3}}) == "3");
  CHECK(to_yaml_text(ParamValue{2.0}) == "2.0");
  CHECK(to_yaml_text(ParamValue{std::string("a\"b")}) == "\"a\\\"b\"");
  CHECK(to_yaml_text(ParamValue{std::vector<double>{1.5, 2}}) == "[1.5, 2.0]");
  ParamSpec s{"x", ParamType::DoubleArray};
  std::string err;
  auto v = parse_param(s, to_yaml_text(ParamValue{std::vector<double>{0.1, 1e-9}}), &err);
  REQUIRE(v);
  CHECK(std::get<std::vector<double>>(*v) == std::vector<double>{0.1, 1e-9});
}
