// The perception chain in SIL: simulated camera over GigE Vision -> camera driver ->
// camera detector, compared with the simulator's ground truth. The vehicle is briefed
// with a dock position and depth off the truth (as sim::operator_briefing would), so a
// check against the truth cannot pass on what the vehicle was told.
#include <catch2/catch.hpp>

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
namespace m = topics::m;

namespace {
// Holds the vehicle at a point, as guidance would (re-sent on every poll).
void hold_at(Publisher<m::WorldWaypointReq>& pub, double n, double e, double d) {
  auto w = make_msg<m::WorldWaypointReq>();
  set_string(w->header.frame_id, "ned");
  set_string(w->goal.requester, "test");
  w->goal.priority = 10;
  w->position[0] = n, w->position[1] = e, w->position[2] = d, w->yaw = 0;
  pub.publish(std::move(w));
}

// The test scenarios' dock is at [0, 0] at 2.5 m; the vehicle believes it 3 m off and a
// depth sigma (0.3 m, operator.depth_sigma's default) too deep.
constexpr double kTrueDepth = 2.5, kBelievedDepth = 2.8;
std::vector<std::string> with_briefing(std::vector<std::string> argv) {
  argv.insert(argv.end(), {"dock_depth:=2.8", "last_known_dock:=[2.0, -2.2, 2.8]"});
  return argv;
}
}  // namespace

TEST_CASE("ArUco range to the dock from simulated frames matches the ground truth within 5 cm at 2 m",
          "[perception][sil]") {
  CameraLock lock;
  std::string vns = unique("veh");
  Child l(with_briefing({dockline_bin(), "launch", source_dir() + "/tests/data/perception.launch.yaml", "vehicle_ns:=" + vns}),
          product_plugin_env());
  Executor e("obs", Runtime::get().clock());
  std::mutex mx;
  std::shared_ptr<const m::GroundTruth> truth;
  std::vector<std::pair<double, double>> ranges;  // (measured, true)
  Subscription<m::GroundTruth> t(topics::kGroundTruth.name, topics::kGroundTruth.qos, e,
                                 [&](const MsgPtr<m::GroundTruth>& g) {
                                   std::lock_guard lk(mx);
                                   truth = g;
                                 });
  Subscription<m::MarkerDetections> s("/" + vns + "/camera/markers", topics::kMarkerDetections.qos, e,
                                      [&](const MsgPtr<m::MarkerDetections>& md) {
                                        std::lock_guard lk(mx);
                                        if (!md->pose_valid || !truth) return;
                                        // Camera: 0.95 m ahead and 0.10 m below the vehicle's centre (level vehicle).
                                        const double yaw = truth->vehicle_rpy[2];
                                        double cx = truth->vehicle_position[0] + 0.95 * std::cos(yaw);
                                        double cy = truth->vehicle_position[1] + 0.95 * std::sin(yaw);
                                        double cz = truth->vehicle_position[2] + 0.10;
                                        double rt = std::sqrt(std::pow(truth->dock_position[0] - cx, 2) +
                                                              std::pow(truth->dock_position[1] - cy, 2) +
                                                              std::pow(truth->dock_position[2] - cz, 2));
                                        double rm = std::sqrt(md->position[0] * md->position[0] +
                                                              md->position[1] * md->position[1] +
                                                              md->position[2] * md->position[2]);
                                        ranges.emplace_back(rm, rt);
                                      });
  // Hold the vehicle where it starts, as guidance would.
  Publisher<m::WorldWaypointReq> hold("/" + vns + "/guidance/world_waypoint_req", topics::kWorldWaypointReq.qos);
  e.start_thread();
  bool enough = wait_until([&] {
    hold_at(hold, -2.95, 0.0, 2.5);
    std::lock_guard lk(mx);
    return ranges.size() >= 5;
  }, 60, 0.1);
  e.stop();
  l.signal(SIGINT);
  // Clean shutdown is tested in int_launch; here it only has to end (Aravis may take ~10 s).
  CHECK(l.wait_exit(40).has_value());
  INFO(l.output().substr(l.output().size() > 3000 ? l.output().size() - 3000 : 0));
  REQUIRE(enough);
  std::lock_guard lk(mx);
  for (auto& [rm, rt] : ranges) {
    CHECK(rt == Approx(2.0).margin(0.3));
    CHECK(std::abs(rm - rt) < 0.05);
  }
}

TEST_CASE("the sonar tracks the dock at 9 m (the near field) and the camera's fixes measure its depth, not the believed one",
          "[perception][sil]") {
  CameraLock lock;
  std::string vns = unique("veh");
  Child l(with_briefing({dockline_bin(), "launch", source_dir() + "/tests/data/perception.launch.yaml", "vehicle_ns:=" + vns,
                         "scenario:=" + source_dir() + "/tests/data/approach.yaml"}),
          product_plugin_env());
  Executor e("obs", Runtime::get().clock());
  std::mutex mx;
  std::vector<double> sonar_ranges;
  int measured_fixes = 0;  // fixes that measure the depth (FLS-FLC, ArUco), not assume it
  double measured_depth_sum = 0;
  double true_depth = NAN;
  std::shared_ptr<const m::DockEstimate> est;
  std::vector<double> est_depths;  // of every valid estimate once depth measurements came in
  Subscription<m::GroundTruth> t(topics::kGroundTruth.name, topics::kGroundTruth.qos, e,
                                 [&](const MsgPtr<m::GroundTruth>& g) {
                                   std::lock_guard lk(mx);
                                   true_depth = g->dock_position[2];
                                 });
  Subscription<m::SonarDetections> s("/" + vns + "/sonar/detections", topics::kSonarDetections.qos, e,
                                     [&](const MsgPtr<m::SonarDetections>& d) {
                                       std::lock_guard lk(mx);
                                       for (auto& c : seq_view(d->detections))
                                         if (c.is_tracked) sonar_ranges.push_back(c.range);
                                     });
  Subscription<m::DockFix> f("/" + vns + "/dock/fix", topics::kDockFix.qos, e, [&](const MsgPtr<m::DockFix>& x) {
    std::lock_guard lk(mx);
    if (x->source == dockline_msgs_msg_dds__DockFix__SOURCE_FLS_FLC || x->source == dockline_msgs_msg_dds__DockFix__SOURCE_ARUCO)
      ++measured_fixes, measured_depth_sum += x->position_ned[2];
  });
  Subscription<m::DockEstimate> de("/" + vns + "/dock/estimate", topics::kDockEstimate.qos, e,
                                   [&](const MsgPtr<m::DockEstimate>& x) {
                                     std::lock_guard lk(mx);
                                     if (!x->valid) return;
                                     est = x;
                                     if (measured_fixes >= 10) est_depths.push_back(x->position[2]);
                                   });
  Publisher<m::WorldWaypointReq> hold("/" + vns + "/guidance/world_waypoint_req", topics::kWorldWaypointReq.qos);
  e.start_thread();
  bool enough = wait_until([&] {
    hold_at(hold, -9.0, 1.0, 2.5);
    std::lock_guard lk(mx);
    return sonar_ranges.size() >= 20 && est && est->fixes_used >= 20 && measured_fixes >= 20;
  }, 220, 0.1);  // lockstep: a loaded machine only slows the world down; ctest allows 300 s
  e.stop();
  l.signal(SIGINT);
  // Clean shutdown is tested in int_launch; here it only has to end (Aravis may take ~10 s).
  CHECK(l.wait_exit(40).has_value());
  std::lock_guard lk(mx);
  INFO("sonar ranges " << sonar_ranges.size() << ", estimate " << (est ? est->fixes_used : 0) << " fixes, "
                       << measured_fixes << " measuring depth, " << est_depths.size() << " estimates since");
  REQUIRE(enough);
  // The sonar sits 0.9 m ahead of the vehicle's centre: about 8 m to the component (loose bounds:
  // the tracked cluster is the component with its buoy and marker plates).
  std::sort(sonar_ranges.begin(), sonar_ranges.end());
  CHECK(sonar_ranges[sonar_ranges.size() / 2] == Approx(8.2).margin(1.5));
  CHECK(std::hypot(est->position[0], est->position[1]) < 2.0);
  // The depth is measured: the camera's fixes (FLS-FLC) put the component nearer the truth
  // than what the vehicle was told, by at least half the briefing's error.
  REQUIRE(std::isfinite(true_depth));
  CHECK(true_depth == Approx(kTrueDepth).margin(0.05));
  const double measured_depth = measured_depth_sum / measured_fixes;
  INFO("measured depth (mean of " << measured_fixes << " fixes) " << measured_depth << " m, believed " << kBelievedDepth
                                   << " m, truth " << true_depth << " m");
  CHECK(std::abs(measured_depth - true_depth) < 0.5 * std::abs(kBelievedDepth - true_depth));
  // Fusion's estimate follows them. The launch runs in lockstep, so the camera's fixes
  // keep pace with the pings however loaded the machine is (open loop under load they came
  // ~0.1/s, too late to fuse, and the FLS-only fixes held the median at the believed depth).
  REQUIRE(est_depths.size() >= 10);
  std::nth_element(est_depths.begin(), est_depths.begin() + est_depths.size() / 2, est_depths.end());
  const double median_depth = est_depths[est_depths.size() / 2];
  INFO("fused estimate depth (median from the 10th measuring fix on) " << median_depth << " m");
  CHECK(std::abs(median_depth - true_depth) < 0.5 * std::abs(kBelievedDepth - true_depth));
}
