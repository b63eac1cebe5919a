// The docking mission end to end in SIL: simulator, simulated GigE camera, the vehicle's
// and the dock's processes over DDS (`dockline mission run`, a scenario starting 10 m in
// front of the dock); the operator's briefing the vehicle gets (`--dry-run`); and the
// verdict's rules (mission_verdict.hpp, in-process). The full Monte Carlo is a command,
// not a test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "../../tools/cli/fault.hpp"            // header-only: fault specs and outcomes, tested in-process
#include "../../tools/cli/mission_verdict.hpp"  // header-only: the verdict's rules, tested in-process
#include "test_support.hpp"

using namespace dockline::testing;
using dockline::cli::lossy_dds_uri;
using dockline::cli::fault_outcome;
using dockline::cli::mission_verdict;
using dockline::cli::parse_fault;

namespace {
// The last line of `out` that starts with `prefix`, and its key=value words.
std::string last_line_starting(const std::string& out, const std::string& prefix) {
  std::istringstream in(out);
  std::string last;
  for (std::string l; std::getline(in, l);)
    if (l.rfind(prefix, 0) == 0) last = l;
  return last;
}
std::map<std::string, std::string> values_of(const std::string& line) {
  std::map<std::string, std::string> kv;
  std::istringstream in(line);
  for (std::string w; in >> w;) {
    auto eq = w.find('=');
    if (eq != std::string::npos) kv[w.substr(0, eq)] = w.substr(eq + 1);
  }
  return kv;
}
std::string text_of(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
// The launch arguments `mission run --dry-run` would start the system with.
std::map<std::string, std::string> dry_run_briefing(const std::string& scenario, const std::string& dir,
                                                    const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{dockline_bin(), "mission", "run", "--scenario", scenario, "--report", dir, "--dry-run"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Child c(argv);
  REQUIRE(c.wait_exit(60) == 0);
  const std::string line = last_line_starting(c.output(), "mission: dry run: ");
  REQUIRE_FALSE(line.empty());
  std::map<std::string, std::string> kv;
  for (const char* k : {"last_known_dock:=", "dock_depth:=", "dock_set_depth:="}) {
    auto p = line.find(std::string(" ") + k);
    REQUIRE(p != std::string::npos);
    p += 1 + std::string(k).size();
    // last_known_dock's value is "[n, e, d]" (spaces inside the brackets)
    auto end = line[p] == '[' ? line.find(']', p) + 1 : line.find(' ', p);
    kv[k] = line.substr(p, end == std::string::npos ? std::string::npos : end - p);
  }
  return kv;
}
}  // namespace

TEST_CASE("a short SIL mission docks: guidance and the truth agree, gently, within the magnet's reach, with a report",
          "[mission][sil]") {
  CameraLock camera;  // the simulated camera serves on 127.0.0.1
  TempDir dir;
  const std::string report = dir.path() + "/report";
  // Lockstep (the default): as fast as the machine goes, the world waiting for everyone.
  Child c({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--report",
           report, "--timeout", "600", "--radio-file", dir.path() + "/radio"});
  const auto exit_code = c.wait_exit(700);
  INFO(c.output());
  REQUIRE(exit_code == 0);
  const std::string line = last_line_starting(c.output(), "mission result=");
  // One line, its fields in this order.
  CHECK_THAT(line, Catch::Matches("mission result=\\S+ guidance=\\S+ truth=\\S+ time_s=\\S+ final_offset_m=\\S+ "
                                  "contact_speed_mps=\\S+ max_contact_speed_mps=\\S+ retries=\\d+ safety=\\S+ surfaced=\\d "
                                  "truth_depth_m=\\S+ latched_by=\\S+ wall_s=\\S+"));
  auto kv = values_of(line);
  REQUIRE(kv.count("result"));
  CHECK(kv["result"] == "docked");
  CHECK((kv["guidance"] == "LATCHED" || kv["guidance"] == "RECOVERED"));
  CHECK(kv["truth"] == "latched");
  // Nothing from the dock reaches the submerged vehicle (the scenario's comms model, by
  // default only at the surface): guidance concluded the latch from its own sensors.
  CHECK(kv["latched_by"] == "own");
  CHECK(std::stod(kv["final_offset_m"]) < 0.10);         // the sim latches within 10 cm of the magnet's axis
  CHECK(std::stod(kv["max_contact_speed_mps"]) <= 0.15);  // no hard contact anywhere
  CHECK(std::stod(kv["contact_speed_mps"]) <= std::stod(kv["max_contact_speed_mps"]));
  CHECK(std::stod(kv["wall_s"]) > 0);
  // The safety supervisor watched the whole mission and never had to act.
  CHECK(kv["safety"] == "ok");
  CHECK(kv["surfaced"] == "0");
  // The report shows the belief beside the truth.
  CHECK_THAT(c.output(), Catch::Contains("mission: briefing: dock believed at") && Catch::Contains("truly at") &&
                             Catch::Contains("mission: estimate: fused dock estimate at the latch") &&
                             Catch::Contains("mission: verdict: docked"));
  // The report: metrics as JSON (no YAML-only `~`), a trajectory plot, the scenario used and the logs.
  const std::string json = text_of(report + "/metrics.json");
  CHECK(json.find('~') == std::string::npos);
  YAML::Node j = YAML::Load(json);
  CHECK(j["result"].as<std::string>() == "docked");
  CHECK(j["truth"].as<std::string>() == "latched");
  CHECK(j["hard_contacts"].as<int>() == 0);
  CHECK(j["believed_dock"].size() == 3);
  // What the software believed at the latch beside the truth (reported, not judged: the
  // EM terminal phase docks on the beacon, not on the fused estimate).
  CHECK(std::isfinite(j["final_estimate_error_m"].as<double>()));
  // How well the winch held the component until the latch, from the truth.
  const double dmin = j["dock_depth_min_m"].as<double>(), dmax = j["dock_depth_max_m"].as<double>();
  CHECK(dmin <= dmax);
  CHECK(dmax - dmin < 0.2);
  CHECK_THAT(c.output(), Catch::Contains("mission: dock: the component (set to"));
  // The radio by the comms model: the vehicle ended submerged (lifted, not surfaced).
  CHECK(text_of(dir.path() + "/radio") == "down\n");
  cv::Mat img = cv::imread(report + "/trajectory.png");
  REQUIRE_FALSE(img.empty());
  CHECK(img.cols == 1400);
  CHECK(std::filesystem::file_size(report + "/launch.log") > 0);
  const std::string text = text_of(report + "/launch.log");
  for (const char* s : {"HANDSHAKE -> DESCEND", "TRACK_EM -> MISSION_COMPLETE", "MISSION_COMPLETE -> LATCHED",
                        "latch confirmed"})
    CHECK(text.find(s) != std::string::npos);
}

TEST_CASE("in lockstep the same seed gives the same mission twice: the same result line and trajectory, bit for bit",
          "[mission][sil][lockstep]") {
  CameraLock camera;
  TempDir dir;
  // The short mission cut to its first 40 s (the approach, FLS to ArUco): enough to
  // diverge if anything depended on timing, and short.
  YAML::Node sc = YAML::LoadFile(source_dir() + "/tests/data/mission_short.yaml");
  sc["duration"] = 40.0;
  const std::string scenario = dir.path() + "/cut.yaml";
  std::ofstream(scenario) << YAML::Dump(sc) << "\n";
  std::string lines[2], traj[2];
  for (int i = 0; i < 2; ++i) {
    const std::string report = dir.path() + "/run" + std::to_string(i);
    Child c({dockline_bin(), "mission", "run", "--scenario", scenario, "--report", report, "--timeout", "600"});
    REQUIRE(c.wait_exit(700).has_value());
    INFO(c.output());
    lines[i] = last_line_starting(c.output(), "mission result=");
    REQUIRE_FALSE(lines[i].empty());
    lines[i] = lines[i].substr(0, lines[i].find(" wall_s="));
    traj[i] = text_of(report + "/trajectory.tsv");
  }
  CHECK(lines[0] == lines[1]);
  // Every truth sample of the mission (20 Hz, ~800 of them), printed to the last bit.
  CHECK(std::count(traj[0].begin(), traj[0].end(), '\n') > 700);
  CHECK(traj[0] == traj[1]);
}

TEST_CASE("with the sonar on its Oculus backend over TCP the short mission docks, the same seed twice alike",
          "[mission][sil][lockstep][oculus]") {
  CameraLock camera;  // the simulated camera and Oculus serve on 127.0.0.1
  TempDir dir;
  std::string lines[2], traj[2], logs[2];
  for (int i = 0; i < 2; ++i) {
    const std::string report = dir.path() + "/run" + std::to_string(i);
    Child c({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--sonar",
             "oculus", "--report", report, "--timeout", "600"});
    REQUIRE(c.wait_exit(700).has_value());
    INFO(c.output());
    lines[i] = last_line_starting(c.output(), "mission result=");
    REQUIRE_FALSE(lines[i].empty());
    lines[i] = lines[i].substr(0, lines[i].find(" wall_s="));
    traj[i] = text_of(report + "/trajectory.tsv");
    logs[i] = text_of(report + "/launch.log");
  }
  CHECK(values_of(lines[0])["result"] == "docked");
  CHECK(lines[0] == lines[1]);
  CHECK(traj[0] == traj[1]);
  // The pings came over Blueprint's protocol from the world's Oculus server (512 beams x
  // 500 ranges at 60 m, v2), to the driver's Oculus backend.
  CHECK_THAT(logs[0], Catch::Contains("backend oculus: range 60.0 m") && Catch::Contains("[/sim/oculus] client connected") &&
                          Catch::Contains("first ping 1: 512 beams x 500 ranges, 8 bit, 60.00 m, v2"));
}

TEST_CASE("the vehicle is briefed with the operator's belief, drawn from the seed, never the scenario's dock",
          "[mission]") {
  TempDir dir;
  const std::string short_mission = source_dir() + "/tests/data/mission_short.yaml";  // dock at [0, 0], 2.5 m
  auto a = dry_run_briefing(short_mission, dir.path() + "/a");
  auto again = dry_run_briefing(short_mission, dir.path() + "/b");
  auto other = dry_run_briefing(short_mission, dir.path() + "/c", {"--seed", "4"});
  CHECK(a == again);  // deterministic in the seed
  CHECK(a["last_known_dock:="] != other["last_known_dock:="]);
  CHECK(a["last_known_dock:="] != "[0.000, 0.000, 2.500]");
  CHECK(a["dock_depth:="] != "2.500");
  CHECK(a["dock_set_depth:="] == "2.500");  // the dock holds the depth it is told
  // The believed depth is the one in last_known_dock.
  CHECK_THAT(a["last_known_dock:="], Catch::EndsWith(", " + a["dock_depth:="] + "]"));
  // Without operator errors the briefing is the dock itself.
  std::ofstream(dir.path() + "/exact.yaml") << "name: exact\nseed: 3\ndock: {north: 4.0, east: -3.0, component_depth: 3.0}\n"
                                               "operator: {dock_sigma_h: 0.0, depth_sigma: 0.0}\n";
  auto exact = dry_run_briefing(dir.path() + "/exact.yaml", dir.path() + "/d");
  CHECK(exact["last_known_dock:="] == "[4.000, -3.000, 3.000]");
}

TEST_CASE("docked needs the guidance's own LATCHED or RECOVERED, the truth's latch and gentle contacts", "[mission]") {
  auto v = mission_verdict({"RECOVERED", true, 0.04});
  CHECK(v.result == "docked");
  CHECK(mission_verdict({"LATCHED", true, 0.15}).result == "docked");  // 0.15 m/s itself is not hard
}

TEST_CASE("a vehicle latched by accident while guidance aborted is aborted, not docked", "[mission]") {
  auto v = mission_verdict({"ABORTED", true, 0.05});
  CHECK(v.result == "aborted");
  CHECK_THAT(v.why, Catch::Contains("by accident") && Catch::Contains("not docked"));
  CHECK(mission_verdict({"FAILED", true, 0.05}).result == "failed");
  CHECK(mission_verdict({"TRACK_EM", true, 0.05}).result == "failed");  // time ran out while the truth latched
  CHECK(mission_verdict({"ABORTED", false, 0.0}).result == "aborted");
}

TEST_CASE("a latch the truth does not show, or a hard contact anywhere, is not docked", "[mission]") {
  auto free = mission_verdict({"LATCHED", false, 0.03});
  CHECK(free.result == "failed");
  CHECK_THAT(free.why, Catch::Contains("free"));
  auto hard = mission_verdict({"RECOVERED", true, 0.4});
  CHECK(hard.result == "failed");
  CHECK_THAT(hard.why, Catch::Contains("hard contact"));
  CHECK(mission_verdict({"-", false, 0}).result == "failed");  // never heard from the guidance
}

TEST_CASE("a scenario with a mistake stops the mission before anything starts", "[mission]") {
  TempDir dir;
  std::ofstream(dir.path() + "/bad.yaml") << "name: bad\nvehicle:\n  start: {north: -10, depth: -3}\n";
  Child c({dockline_bin(), "mission", "run", "--scenario", dir.path() + "/bad.yaml", "--report", dir.path() + "/r"});
  CHECK(c.wait_exit(60) == 2);
  CHECK_THAT(c.output(), Catch::Contains("bad.yaml:3") && Catch::Contains("depth"));
}

TEST_CASE("mission run --attach judges what runs elsewhere: nothing running is no result, and faults are refused",
          "[mission]") {
  TempDir dir;
  // Its own domain and nothing launched: no guidance is heard, and the run says so.
  Child c({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--report",
           dir.path() + "/r", "--attach", "--timeout", "5"});
  CHECK(c.wait_exit(60) == 1);
  CHECK_THAT(c.output(), Catch::Contains("mission result=failed") && Catch::Contains("no result within 5 s wall time"));
  Child f({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--report",
           dir.path() + "/r2", "--attach", "--fault", "kill:/vehicle/sonar_driver@10"});
  CHECK(f.wait_exit(30) == 2);
  CHECK_THAT(f.output(), Catch::Contains("--attach launches none"));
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

namespace {
// The short mission with one injected fault (`mission run --fault SPEC`): its output and
// the fields of its result line.
struct FaultRun {
  std::string output;
  std::map<std::string, std::string> kv;
};
FaultRun short_mission_with_fault(const std::string& spec, const std::string& report) {
  Child c({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--report",
           report, "--timeout", "600", "--fault", spec});
  c.wait_exit(700);
  FaultRun r{c.output(), {}};
  r.kv = values_of(last_line_starting(r.output, "mission result="));
  return r;
}
}  // namespace

TEST_CASE("a stuck guidance cannot hold the vehicle down: the safety supervisor surfaces it itself",
          "[mission][sil][safety]") {
  CameraLock camera;
  TempDir dir;
  const std::string report = dir.path() + "/report";
  // The navigation process (fusion, EM locator, guidance) stopped 20 s in, for good: in
  // lockstep the world waits for it until its deadline, then goes on without it.
  const auto [output, kv] = short_mission_with_fault("hang:/vehicle/guidance@20+600", report);
  INFO(output);
  REQUIRE(kv.count("safety"));
  CHECK(kv.at("safety") == "abort_and_surface");
  CHECK(kv.at("surfaced") == "1");
  CHECK(kv.at("result") != "docked");
  CHECK(std::stod(kv.at("truth_depth_m")) < 0.5);  // the truth agrees: at the surface
  CHECK_THAT(output, Catch::Contains("mission: fault: hang:/vehicle/guidance@20+600: SIGSTOP to /vehicle/guidance's process") &&
                             Catch::Contains("component: /vehicle/guidance silent for"));
  YAML::Node j = YAML::LoadFile(report + "/metrics.json");
  CHECK(j["safety"].as<std::string>() == "abort_and_surface");
  CHECK(fault_outcome(kv.at("result"), kv.at("guidance"), kv.at("safety"), true, std::stod(kv.at("truth_depth_m")),
                      j["hard_contacts"].as<int>())
            .outcome == "safe");
}

TEST_CASE("guidance stuck in one callback while its process goes on: the supervisor sees it busy and surfaces the vehicle",
          "[mission][sil][safety]") {
  CameraLock camera;
  TempDir dir;
  // Runtime fault injection (fault.stall): guidance's executor sleeps in one callback for
  // 40 s from 20 s on. Its heartbeats go on, saying busy; in lockstep the world waits for
  // the navigation process until its 20 s deadline, then goes on without it.
  const auto [output, kv] = short_mission_with_fault("stall:/vehicle/guidance@20+40", dir.path() + "/report");
  INFO(output);
  REQUIRE(kv.count("safety"));
  CHECK(kv.at("safety") == "abort_and_surface");
  CHECK(kv.at("surfaced") == "1");
  CHECK(kv.at("result") != "docked");
  CHECK(std::stod(kv.at("truth_depth_m")) < 0.5);
  // Seen as stuck (busy), not as silent: its heartbeats kept coming.
  CHECK_THAT(output, Catch::Contains("mission: fault: stall:/vehicle/guidance@20+40: /vehicle/guidance stalled in a callback at 20") &&
                             Catch::Contains("component: /vehicle/guidance stuck in one callback for"));
}

TEST_CASE("water in the vehicle's battery compartment: guidance aborts and the vehicle surfaces", "[mission][sil][safety]") {
  CameraLock camera;
  TempDir dir;
  const auto [output, kv] = short_mission_with_fault("param:/sim/world:vehicle_leaks=[battery]@15", dir.path() + "/report");
  INFO(output);
  REQUIRE(kv.count("safety"));
  CHECK(kv.at("safety") == "emergency_surface");
  CHECK(kv.at("guidance") == "ABORTED");  // the supervisor's ABORT reached it
  CHECK(kv.at("result") == "aborted");
  CHECK(kv.at("surfaced") == "1");
  CHECK(std::stod(kv.at("truth_depth_m")) < 0.5);
  CHECK_THAT(output, Catch::Contains("water_leak: water in battery"));
}

TEST_CASE("fault specs: what, where and when, with clear errors", "[mission][safety]") {
  auto k = parse_fault("kill:/vehicle/guidance@63.5");
  CHECK(k.kind == "kill");
  CHECK(k.node == "/vehicle/guidance");
  CHECK(k.at_s == 63.5);
  auto h = parse_fault("hang:/sim/camera@40+25");
  CHECK(h.kind == "hang");
  CHECK(h.for_s == 25);
  auto p = parse_fault("param:/vehicle/sonar_driver:sim.silent=true|false@30+20");
  CHECK(p.node == "/vehicle/sonar_driver");
  CHECK(p.name == "sim.silent");
  CHECK(p.value == "true");
  CHECK(p.restore == "false");
  CHECK(p.for_s == 20);
  auto st = parse_fault("stall:/vehicle/camera_detector@55+12");
  CHECK(st.kind == "stall");
  CHECK(st.node == "/vehicle/camera_detector");
  CHECK(st.at_s == 55);
  CHECK(st.for_s == 12);
  auto l = parse_fault("loss:/dock/winch_controller=25");
  CHECK(l.kind == "loss");
  CHECK(l.node == "/dock/winch_controller");
  CHECK(l.loss_pct == 25);
  // Cyclone counts the loss per thousand packets; the launch file's configuration comes first.
  CHECK(lossy_dds_uri("file:///x/loopback.xml", 25) ==
        "file:///x/loopback.xml,<Internal><HeartbeatInterval min=\"1ms\" minsched=\"1ms\">2ms</HeartbeatInterval><Test>"
        "<XmitLossiness>250</XmitLossiness></Test></Internal>");
  for (const char* bad : {"kill:/vehicle/guidance", "hang:/sim/camera@40", "kill:guidance@3", "kill:/a@3+4", "boom:/a@3",
                          "param:/sim/world:nav_fault=frozen@3+5", "param:/sim/world@3", "kill:/a@-1", "kill:/a@x",
                          "stall:/vehicle/guidance@20", "loss:/vehicle/guidance", "loss:/vehicle/guidance=95",
                          "loss:/vehicle/guidance=0", "loss:guidance=20", "loss:/vehicle/guidance=20@30", "loss:/a=x"}) {
    INFO(bad);
    CHECK_THROWS_WITH(parse_fault(bad), Catch::Contains(std::string("--fault '") + bad + "'"));
  }
}

TEST_CASE("a fault run is docked, safe or unsafe: the software's account with the truth beside it", "[mission][safety]") {
  CHECK(fault_outcome("docked", "RECOVERED", "ok", false, 0.4, 0).outcome == "docked");
  CHECK(fault_outcome("aborted", "ABORTED", "abort_mission", false, 1.5, 0).outcome == "safe");
  CHECK(fault_outcome("failed", "FLS_DETECT", "abort_and_surface", true, 0.1, 0).outcome == "safe");
  // Believed surfaced, but the truth has it deep: unsafe.
  CHECK(fault_outcome("failed", "FLS_DETECT", "abort_and_surface", true, 3.0, 0).outcome == "unsafe");
  // Guidance aborted, but the supervisor's ascent never reached the surface (e.g. pushing up
  // beneath the dock): unsafe.
  CHECK(fault_outcome("aborted", "ABORTED", "emergency_surface", false, 1.08, 0).outcome == "unsafe");
  // Still manoeuvring when the scenario ended, with no safe state: unsafe.
  CHECK(fault_outcome("failed", "BULB_DETECT", "ok", false, 3.0, 0).outcome == "unsafe");
  // A hard contact is never safe, docked or not.
  CHECK(fault_outcome("docked", "RECOVERED", "ok", false, 0.4, 1).outcome == "unsafe");
}

// The whole SIL under DDS Security (Enforce): the world, the vehicle's and the dock's
// processes each with the enclave its launch file names, this test's mission runner as
// the operator, all from the environment alone (a keystore made by `dockline security`).
TEST_CASE("with DDS Security enforced on every process the short mission docks", "[mission][sil][security]") {
  CameraLock lock;
  TempDir d;
  const std::string ks = d.path() + "/keystore", report = d.path() + "/report";
  Child mk({dockline_bin(), "security", "create_keystore", ks});
  REQUIRE(mk.wait_exit(60) == 0);
  Child c({dockline_bin(), "mission", "run", "--scenario", source_dir() + "/tests/data/mission_short.yaml", "--report",
           report, "--timeout", "600"},
          {"ROS_SECURITY_ENABLE=true", "ROS_SECURITY_STRATEGY=Enforce", "ROS_SECURITY_KEYSTORE=" + ks,
           "ROS_SECURITY_ENCLAVE_OVERRIDE=/operator"});
  const auto exit_code = c.wait_exit(700);
  INFO(c.output());
  REQUIRE(exit_code == 0);
  auto kv = values_of(last_line_starting(c.output(), "mission result="));
  CHECK(kv["result"] == "docked");
  // Every process ran secured, in its own enclave.
  std::ifstream lf(report + "/launch.log");
  std::string launch((std::istreambuf_iterator<char>(lf)), std::istreambuf_iterator<char>());
  for (const char* e : {"/world", "/vehicle", "/dock"})
    CHECK(launch.find(std::string("DDS Security: enclave ") + e + " (") != std::string::npos);
  CHECK(c.output().find("DDS Security: enclave /operator") != std::string::npos);
}
