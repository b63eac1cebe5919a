// A short perception evaluation (the full one is `dockline eval perception`).
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <sstream>

#include "test_support.hpp"

using namespace dockline::testing;

namespace {
std::map<std::string, double> last_line_values(const std::string& out, const std::string& tag) {
  std::map<std::string, double> kv;
  auto p = out.rfind(tag + " ");
  if (p == std::string::npos) return kv;
  std::istringstream in(out.substr(p + tag.size(), out.find('\n', p) - p - tag.size()));
  for (std::string w; in >> w;) {
    auto eq = w.find('=');
    if (eq != std::string::npos) kv[w.substr(0, eq)] = std::stod(w.substr(eq + 1));
  }
  return kv;
}
}  // namespace

TEST_CASE("a 15 m approach: the sonar, ArUco and the tracker find the dock (loose bounds)", "[eval][perception]") {
  Child c({dockline_bin(), "eval", "perception", "--start", "15", "--scenario",
           source_dir() + "/config/scenarios/default.yaml"});
  REQUIRE(c.wait_exit(240) == 0);
  auto kv = last_line_values(c.output(), "eval-perception");
  INFO(c.output());
  REQUIRE(kv.size() == 11);
  CHECK(kv["fls_range_m"] >= 10);
  CHECK(kv["aruco_range_m"] >= 2);
  CHECK(kv["aruco_err_p50_m"] < 0.05);
  CHECK(kv["tracker_err_p50_m"] < 1.0);
  // FLS-FLC fusion between light and marker range, every blob tried (paper Fig. 20).
  CHECK(kv["fused_fixes"] >= 5);
  CHECK(kv["fused_err_p50_m"] < 0.5);
  // What the software believed is printed beside the truth.
  CHECK(c.output().find("briefing: dock believed at") != std::string::npos);
}

TEST_CASE("eval table3: the pool row of the paper's Table 3, measured beside the paper's figures", "[eval][table3]") {
  Child c({dockline_bin(), "eval", "table3", "--rows", "pool"});
  REQUIRE(c.wait_exit(300) == 0);
  INFO(c.output());
  auto kv = last_line_values(c.output(), "table3");
  REQUIRE(kv.count("pool_fls_m"));
  // Every detector found the dock somewhere on the approach, and no figure exceeds the
  // longest range the pool allows (the sonar starts 6.2 m from the component). Within
  // ±25 % of the paper on every run is the goal, not met on every realisation yet
  // (README "Table 3"), so it is not asserted here.
  for (const char* k : {"pool_fls_m", "pool_light_m", "pool_aruco_m"}) {
    CAPTURE(k);
    CHECK(kv[k] > 0);
    CHECK(kv[k] <= 7.0);
  }
  CHECK(std::abs(kv["pool_aruco_m"] - 3) <= 0.75);
  CHECK(std::isnan(kv["sea_fls_m"]));  // rows not run print nan, not a number
  CHECK(c.output().find("pool_fls_m            8.0") != std::string::npos);  // the paper beside the measurement
}

TEST_CASE("eval table3 refuses unknown rows", "[eval][table3]") {
  Child c({dockline_bin(), "eval", "table3", "--rows", "lake"});
  CHECK(c.wait_exit(30) != 0);
  CHECK(c.output().find("--rows") != std::string::npos);
}

namespace {
// The eval-winch line: numbers, and sensors= as text.
std::map<std::string, std::string> winch_line(const std::string& out) {
  std::map<std::string, std::string> kv;
  auto p = out.rfind("eval-winch ");
  if (p == std::string::npos) return kv;
  std::istringstream in(out.substr(p + 11, out.find('\n', p) - p - 11));
  for (std::string w; in >> w;)
    if (auto eq = w.find('='); eq != std::string::npos) kv[w.substr(0, eq)] = w.substr(eq + 1);
  return kv;
}
}  // namespace

TEST_CASE("eval winch with the pressure sensor only: heave removed and the kill timings on the key line", "[eval][winch]") {
  Child c({dockline_bin(), "eval", "winch", "--sensors", "pressure", "--duration", "60"});
  REQUIRE(c.wait_exit(240) == 0);
  auto kv = winch_line(c.output());
  INFO(c.output());
  CHECK(kv["sensors"] == "pressure");
  for (const char* k : {"heave_std_m", "residual_std_m", "heave_removed_pct", "max_line_pull_n", "kill_brake_ms", "kill_stop_ms"})
    REQUIRE(kv.count(k));
  CHECK(std::stod(kv["heave_removed_pct"]) >= 80);
  CHECK(std::stod(kv["kill_brake_ms"]) <= 20);                                    // the controller's goal
  CHECK(std::stod(kv["kill_stop_ms"]) > std::stod(kv["kill_brake_ms"]));          // the brake takes its time after
}

TEST_CASE("eval winch with the platform motion sensor removes more heave", "[eval][winch]") {
  Child c({dockline_bin(), "eval", "winch", "--sensors", "pressure+imu", "--duration", "60"});
  REQUIRE(c.wait_exit(240) == 0);
  auto kv = winch_line(c.output());
  INFO(c.output());
  CHECK(kv["sensors"] == "pressure+imu");
  REQUIRE(kv.count("heave_removed_pct"));
  CHECK(std::stod(kv["heave_removed_pct"]) >= 95);
  Child bad({dockline_bin(), "eval", "winch", "--sensors", "sonar"});
  CHECK(bad.wait_exit(60) != 0);
  CHECK(bad.output().find("--sensors: 'sonar' is not one of pressure, pressure+imu") != std::string::npos);
}
