// eval perception: the perception pipeline on a scripted straight approach (60 m to
// 1 m at constant depth, no guidance), in-process and deterministic, compared with the
// simulator's ground truth. Prints a table per range bin and one key=value line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include <opencv2/core.hpp>

#include "cli.hpp"
#include "dockline/camera_detector/camera_detector.hpp"
#include "dockline/base/error.hpp"
#include "dockline/base/frames.hpp"
#include "dockline/fusion/fixes.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/sim/world.hpp"
#include "dockline/sonar_detector/fls_detector.hpp"

namespace dockline::cli {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Bin {
  int pings = 0, fls_ok = 0, frames = 0, led_ok = 0, aruco_ok = 0;
};

}  // namespace

int eval_perception(Args& a) {
  std::string scenario = a.option("--scenario").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/scenarios/default.yaml");
  std::string calib = a.option("--calibration").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/calibration/manta_g917.yaml");
  auto seed = a.option("--seed");
  double start = a.number("--start", 60, 5, 200);
  double speed = a.number("--speed", 1.0, 0.1, 1.5);
  a.no_more_options();
  cv::setNumThreads(1);
  auto sc = sim::load_scenario(scenario);
  if (seed) sc.seed = std::stoull(*seed);
  // The approach line: from the scenario's start bearing, `start` m out, at its depth.
  Eigen::Vector2d dock = sc.dock_ne, dir = Eigen::Vector2d(sc.vehicle_start.x(), sc.vehicle_start.y()) - dock;
  if (dir.norm() < 1e-6) dir = {-1, 0};
  dir.normalize();
  const double depth = sc.vehicle_start.z();
  Eigen::Vector2d p0 = dock + dir * start;
  sc.vehicle_start = {p0.x(), p0.y(), depth};
  sc.vehicle_yaw = std::atan2(-dir.y(), -dir.x());
  sim::World world(sc);
  DockGeometry geom;
  sim::FlsConfig fc0;
  fc0.seed = sim::sonar_seed(sc);
  sim::FlsModel fls(sim::fls_config_for(sc, fc0));
  sim::FlsSceneBuilder builder(sc, geom);
  auto intr = sim::CameraIntrinsics::load(calib);
  sim::CameraModel cam(intr, geom, sim::camera_seed(sc));
  const VehicleMounts mounts = load_vehicle_mounts(std::string(DOCKLINE_SOURCE_DIR) + "/config/vehicle.yaml");
  const SensorMount sonar_mount = mounts.sonar, cam_mount = mounts.camera;
  sonar_detector::FlsDetector det({});
  camera_detector::MarkerDetector markers({});
  const PinholeCamera ci = intr.pinhole();
  fusion::FixConfig fc;
  fc.mounts = mounts;
  fc.dock_depth = sc.component_depth;
  fusion::FixBuilder fixes(fc);
  fusion::DockTracker tracker;
  const PinholeCamera& fk = ci;
  sim::Setpoint sp;
  Eigen::Vector2d goal = dock + dir * 1.0;
  sp.value = {goal.x(), goal.y(), depth, sc.vehicle_yaw};
  sp.max_speed = speed;

  std::map<int, Bin> bins;  // 5 m bins by true horizontal range
  std::vector<double> fused_err, aruco_err, tracker_err;
  // False fixes: camera-based (FLS-FLC) fixes more than 1 m from the truth, with the ROI
  // and without it (the paper's claim about surface light); FLS-only fixes counted apart.
  int false_fixes = 0, false_fixes_no_roi = 0, false_fls_only = 0;
  sonar_detector::Result res;
  sim::FlsScene scene;
  cv::Mat ping, frame;
  std::optional<fusion::SonarReturn> last_sonar;
  const double dt = 0.01;
  for (int k = 0;; ++k) {
    if (k % 50 == 0) world.set_setpoint(sp);
    world.step(dt);
    const double t = world.time();
    const auto& v = world.vehicle();
    Eigen::Vector3d truth = world.component_position();
    double hr = (truth.head<2>() - v.p.head<2>()).norm();
    if (hr < 1.2 || t > start / speed * 3) break;
    // 1 m bins in the near field, 5 m beyond.
    int bin = hr < 10 ? static_cast<int>(hr) : static_cast<int>(hr / 5) * 5;
    sim::WorldPoses w;
    w.vehicle_p = v.p;
    w.vehicle_rpy = {v.roll, v.pitch, v.yaw};
    w.component_p = truth;
    w.component_yaw = world.component_yaw();
    w.platform_p = world.platform_position();
    w.platform_rpy = {world.platform_roll(), world.platform_pitch(), world.component_yaw()};
    auto nav = world.nav();
    fusion::NavPose np{nav.p.x(), nav.p.y(), nav.depth, nav.roll, nav.pitch, nav.yaw};
    auto use_fix = [&](const fusion::Fix& f, bool count_false) {
      double err = (f.position - truth).norm();
      if (count_false && err > 1.0) ++false_fixes;
      tracker.update(f);
      return err;
    };
    if (k % 10 == 0) {  // sonar at 10 Hz
      builder.build(w, sonar_mount, scene);
      fls.render(scene, static_cast<uint64_t>(k / 10), ping);
      det.process(ping, fls.beam_azimuths(), fls.bin_ranges(), {nav.p.x(), nav.p.y(), nav.yaw}, res);
      auto& b = bins[bin];
      ++b.pings;
      last_sonar.reset();
      if (res.tracked >= 0) {
        const auto& c = res.candidates[static_cast<std::size_t>(res.tracked)];
        last_sonar = fusion::SonarReturn{c.range, c.azimuth};
        auto f = fixes.fls_only(*last_sonar, np, t);
        double herr = (f.position.head<2>() - truth.head<2>()).norm();
        if (herr < 1.0) ++b.fls_ok;
        use_fix(f, false);  // depth assumed: judged horizontally above
        if (herr > 1.0) ++false_fls_only;
      }
    }
    if (k % 25 == 0) {  // camera at 4 Hz
      auto cs = sim::build_camera_scene(sc, geom, w, cam_mount);
      cam.render(cs, static_cast<uint64_t>(k / 25), frame);
      auto& b = bins[bin];
      ++b.frames;
      camera_detector::LedParams lp;
      if (last_sonar) {
        auto roi = fixes.roi(*last_sonar, nav.depth, fk, intr.width, intr.height);
        if (roi.valid) {
          cv::Rect r(roi.u_min, roi.v_min, roi.u_max - roi.u_min + 1, roi.v_max - roi.v_min + 1);
          auto leds = camera_detector::detect_leds(frame, r, lp, ci);
          if (!leds.empty())
            if (auto f = fixes.fls_flc(*last_sonar, leds[0].px.x, leds[0].px.y, fk, np, t)) {
              double err = use_fix(*f, true);
              if (err < 1.0) ++b.led_ok;
              if (hr <= 5.0) fused_err.push_back(err);
            }
        }
        // The same LEDs without the ROI: what the surface light would do to the fixes (paper Fig. 12b).
        auto all = camera_detector::detect_leds(frame, std::nullopt, lp, ci);
        if (!all.empty())
          if (auto f = fixes.fls_flc(*last_sonar, all[0].px.x, all[0].px.y, fk, np, t))
            if ((f->position - truth).norm() > 1.0) ++false_fixes_no_roi;
      }
      // ArUco in the near field, inside the ROI when there is one, else on the whole frame
      // (close in, the dock may be under the sonar's fan).
      if (hr <= 6.0) {
        std::optional<cv::Rect> r;
        if (last_sonar) {
          auto roi = fixes.roi(*last_sonar, nav.depth, fk, intr.width, intr.height);
          if (roi.valid) r = cv::Rect(roi.u_min, roi.v_min, roi.u_max - roi.u_min + 1, roi.v_max - roi.v_min + 1);
        }
        auto found = markers.detect(frame, r);
        auto pose = camera_detector::estimate_dock_pose(found, geom, ci);
        if (pose.valid) {
          auto f = fixes.aruco(pose.T_cam_comp.translation(), pose.covariance.topLeftCorner<3, 3>(), np, t);
          // ArUco's own accuracy: the camera-frame position against the truth in the camera frame.
          double err = (pose.T_cam_comp.translation() - cs.T_cam_comp.translation()).norm();
          if (err < 0.1) ++b.aruco_ok;
          if (hr <= 3.0) aruco_err.push_back(err);
          use_fix(f, true);
        }
      }
    }
    if (k % 10 == 0) {
      tracker.predict(t);
      auto e = tracker.estimate();
      if (e.valid && hr <= 10.0) tracker_err.push_back((e.position - truth).norm());
      if (std::getenv("DOCKLINE_EVAL_TRACE") && k % 100 == 0)
        std::fprintf(stderr, "t=%.1f hr=%.1f est=[%.2f %.2f %.2f] valid=%d used=%llu rej=%llu resets=%llu\n", t, hr,
                     e.position.x(), e.position.y(), e.position.z(), e.valid, (unsigned long long)e.fixes_used,
                     (unsigned long long)e.fixes_rejected, (unsigned long long)e.resets);
    }
  }
  // Reliable range: the farthest bin where the sensor did its job in most of its samples.
  double fls_range = 0, led_range = 0, aruco_range = 0;
  std::printf("%8s %6s %8s %7s %8s %8s\n", "range_m", "pings", "fls_ok%", "frames", "led_ok%", "aruco_ok%");
  for (auto& [r, b] : bins) {
    double fr = b.pings ? 100.0 * b.fls_ok / b.pings : 0, lr = b.frames ? 100.0 * b.led_ok / b.frames : 0,
           ar = b.frames ? 100.0 * b.aruco_ok / b.frames : 0;
    const int top = r < 10 ? r + 1 : r + 5;
    std::printf("%3d-%-4d %6d %8.0f %7d %8.0f %8.0f\n", r, top, b.pings, fr, b.frames, lr, ar);
    if (fr >= 80) fls_range = std::max(fls_range, static_cast<double>(top));
    if (lr >= 50) led_range = std::max(led_range, static_cast<double>(top));
    if (ar >= 50) aruco_range = std::max(aruco_range, static_cast<double>(top));
  }
  std::printf("eval-perception fls_range_m=%.0f led_range_m=%.0f aruco_range_m=%.0f fused_err_p50_m=%.3f "
              "aruco_err_p50_m=%.3f tracker_err_p50_m=%.3f false_dock_fixes=%d false_dock_fixes_no_roi=%d "
              "false_fls_only_fixes=%d\n",
              fls_range, led_range, aruco_range, median(fused_err), median(aruco_err), median(tracker_err), false_fixes,
              false_fixes_no_roi, false_fls_only);
  return 0;
}

int cmd_eval(Args a) {
  const std::string what = a.rest().empty() ? "" : a.rest()[0];
  if (what != "perception" && what != "winch")
    throw Error("usage: dockline eval perception [--scenario F] [--seed N] [--start M] [--speed MPS]\n"
                "       dockline eval winch [--hs M] [--tp S] [--duration S] [--seed N]");
  a.rest().erase(a.rest().begin());
  return what == "winch" ? eval_winch(a) : eval_perception(a);
}

}  // namespace dockline::cli
