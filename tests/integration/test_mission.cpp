// The docking mission end to end in SIL: simulator, simulated GigE camera, the vehicle's
// and the dock's processes over DDS (`dockline mission run`, a scenario starting 10 m in
// front of the dock). The full Monte Carlo is a command, not a test.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "test_support.hpp"

using namespace dockline::testing;

namespace {
std::map<std::string, std::string> last_line_values(const std::string& out, const std::string& tag) {
  std::map<std::string, std::string> kv;
  auto p = out.rfind(tag + " ");
  if (p == std::string::npos) return kv;
  std::istringstream in(out.substr(p + tag.size(), out.find('\n', p) - p - tag.size()));
  for (std::string w; in >> w;) {
    auto eq = w.find('=');
    if (eq != std::string::npos) kv[w.substr(0, eq)] = w.substr(eq + 1);
  }
  return kv;
}
}  // namespace

TEST_CASE("a short SIL mission docks: latched gently, within the magnet's reach, with a report", "[mission][sil]") {
  CameraLock camera;  // the simulated camera serves on 127.0.0.1
  TempDir dir;
  const std::string report = dir.path() + "/report";
  Child c({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--speed",
           "2", "--report", report, "--timeout", "600"});
  REQUIRE(c.wait_exit(700) == 0);
  INFO(c.output());
  auto kv = last_line_values(c.output(), "mission");
  REQUIRE(kv.count("result"));
  CHECK(kv["result"] == "docked");
  CHECK(std::stod(kv["final_offset_m"]) < 0.10);     // the sim latches within 10 cm of the magnet's axis
  CHECK(std::stod(kv["contact_speed_mps"]) < 0.15);  // no hard contact
  // The report: metrics as JSON, a trajectory plot, the scenario used and the logs.
  YAML::Node j = YAML::LoadFile(report + "/metrics.json");
  CHECK(j["result"].as<std::string>() == "docked");
  CHECK(j["hard_contacts"].as<int>() == 0);
  cv::Mat img = cv::imread(report + "/trajectory.png");
  REQUIRE_FALSE(img.empty());
  CHECK(img.cols == 1400);
  CHECK(std::filesystem::file_size(report + "/launch.log") > 0);
  std::ifstream log(report + "/launch.log");
  std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  for (const char* s : {"HANDSHAKE -> DESCEND", "TRACK_EM -> MISSION_COMPLETE", "MISSION_COMPLETE -> LATCHED",
                        "latch confirmed"})
    CHECK(text.find(s) != std::string::npos);
}

TEST_CASE("a scenario with a mistake stops the mission before anything starts", "[mission]") {
  TempDir dir;
  std::ofstream(dir.path() + "/bad.yaml") << "name: bad\nvehicle:\n  start: {north: -10, depth: -3}\n";
  Child c({dockline_bin(), "mission", "run", "--scenario", dir.path() + "/bad.yaml", "--report", dir.path() + "/r"});
  CHECK(c.wait_exit(60) == 2);
  CHECK_THAT(c.output(), Catch::Contains("bad.yaml:3") && Catch::Contains("depth"));
}

TEST_CASE("guidance graph draws the state machine as PNG and as Graphviz text", "[mission][guidance]") {
  TempDir dir;
  Child png({dockline_bin(), "guidance", "graph", "-o", dir.path() + "/g.png", "--wait", "0"});
  REQUIRE(png.wait_exit(30) == 0);
  cv::Mat img = cv::imread(dir.path() + "/g.png");
  REQUIRE_FALSE(img.empty());
  CHECK(img.cols > 500);
  Child dot({dockline_bin(), "guidance", "graph", "-o", dir.path() + "/g.dot", "--wait", "0"});
  REQUIRE(dot.wait_exit(30) == 0);
  std::ifstream f(dir.path() + "/g.dot");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("TRACK_EM -> MISSION_COMPLETE"));
}
