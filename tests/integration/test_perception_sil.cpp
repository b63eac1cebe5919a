// The perception chain in SIL: simulated camera over GigE Vision -> camera driver ->
// camera detector, compared with the simulator's ground truth.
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
}  // namespace

TEST_CASE("ArUco range to the dock from simulated frames matches the ground truth within 5 cm at 2 m",
          "[perception][sil]") {
  CameraLock lock;
  std::string vns = unique("veh");
  Child l({dockline_bin(), "launch", source_dir() + "/tests/data/perception.launch.yaml", "vehicle_ns:=" + vns},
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

TEST_CASE("the sonar tracks the dock at 12 m and fusion's estimate lands near the truth", "[perception][sil]") {
  CameraLock lock;
  std::string vns = unique("veh");
  Child l({dockline_bin(), "launch", source_dir() + "/tests/data/perception.launch.yaml", "vehicle_ns:=" + vns,
           "scenario:=" + source_dir() + "/tests/data/approach.yaml"},
          product_plugin_env());
  Executor e("obs", Runtime::get().clock());
  std::mutex mx;
  std::vector<double> sonar_ranges;
  std::shared_ptr<const m::DockEstimate> est;
  Subscription<m::SonarDetections> s("/" + vns + "/sonar/detections", topics::kSonarDetections.qos, e,
                                     [&](const MsgPtr<m::SonarDetections>& d) {
                                       std::lock_guard lk(mx);
                                       for (auto& c : seq_view(d->detections))
                                         if (c.is_tracked) sonar_ranges.push_back(c.range);
                                     });
  Subscription<m::DockEstimate> de("/" + vns + "/dock/estimate", topics::kDockEstimate.qos, e,
                                   [&](const MsgPtr<m::DockEstimate>& x) {
                                     std::lock_guard lk(mx);
                                     if (x->valid) est = x;
                                   });
  Publisher<m::WorldWaypointReq> hold("/" + vns + "/guidance/world_waypoint_req", topics::kWorldWaypointReq.qos);
  e.start_thread();
  bool enough = wait_until([&] {
    hold_at(hold, -12.0, 1.0, 2.5);
    std::lock_guard lk(mx);
    return sonar_ranges.size() >= 20 && est && est->fixes_used >= 20;
  }, 60, 0.1);
  e.stop();
  l.signal(SIGINT);
  // Clean shutdown is tested in int_launch; here it only has to end (Aravis may take ~10 s).
  CHECK(l.wait_exit(40).has_value());
  REQUIRE(enough);
  std::lock_guard lk(mx);
  // The sonar sits 0.9 m ahead of the vehicle's centre: about 11 m to the component (loose bounds:
  // the tracked cluster is the component with its buoy and marker plates).
  std::sort(sonar_ranges.begin(), sonar_ranges.end());
  CHECK(sonar_ranges[sonar_ranges.size() / 2] == Approx(11.1).margin(1.5));
  CHECK(std::hypot(est->position[0], est->position[1]) < 2.0);
  CHECK(est->position[2] == Approx(2.5).margin(0.5));
}
