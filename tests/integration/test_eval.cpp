// A short perception evaluation (the full one is `dockline eval perception`).
#include <catch2/catch.hpp>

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
  REQUIRE(kv.size() == 9);
  CHECK(kv["fls_range_m"] >= 10);
  CHECK(kv["aruco_range_m"] >= 2);
  CHECK(kv["aruco_err_p50_m"] < 0.05);
  CHECK(kv["tracker_err_p50_m"] < 1.0);
}
