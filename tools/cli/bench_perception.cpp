// bench perception: the detectors' frame rates on one core, on rendered SIL data:
// the FLS pipeline at 512 x 500 and 768 x 2000, the camera detector (LEDs + ArUco)
// at full 3384 x 2710 resolution with the FLS-derived ROI and without it.
#include <cstdio>

#include <opencv2/core.hpp>

#include "cli.hpp"
#include "dockline/camera_detector/camera_detector.hpp"
#include "dockline/core/clock.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/fls_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/sonar_detector/fls_detector.hpp"

namespace dockline::cli {

namespace {

double fls_hz(int beams, int bins, double seconds, const sim::Scenario& sc) {
  sim::FlsConfig c;
  c.beams = beams, c.bins = bins;
  sim::FlsModel model(c);
  sim::FlsSceneBuilder builder(sc, {});
  sim::WorldPoses w;
  w.vehicle_p = {-20, 0, 2.5};
  w.component_p = {0, 0, 2.5};
  // Pings of a slow approach, rendered up front: only the detector is timed.
  std::vector<cv::Mat> pings(16);
  std::vector<sonar_detector::Pose> poses(16);
  sim::FlsScene scene;
  for (int i = 0; i < 16; ++i) {
    w.vehicle_p.x() = -20 + 0.05 * i;
    builder.build(w, {{0.9, 0, 0.05}, 5 * M_PI / 180}, scene);
    model.render(scene, static_cast<uint64_t>(i), pings[i]);
    poses[i] = {w.vehicle_p.x(), w.vehicle_p.y(), 0};
  }
  sonar_detector::FlsDetector det({});
  sonar_detector::Result r;
  int n = 0;
  int64_t t0 = Clock::steady_ns(), end = t0 + static_cast<int64_t>(seconds * 1e9);
  while (Clock::steady_ns() < end) {
    det.process(pings[n % 16], model.beam_azimuths(), model.bin_ranges(), poses[n % 16], r);
    ++n;
  }
  return n / (static_cast<double>(Clock::steady_ns() - t0) * 1e-9);
}

double camera_hz(bool with_roi, double seconds, const std::string& calib) {
  auto in = sim::CameraIntrinsics::load(calib);
  DockGeometry g;
  sim::CameraModel model(in, g, 3);
  sim::CameraScene s;
  Eigen::Matrix3d R;
  R << 0, -1, 0, 0, 0, 1, -1, 0, 0;
  s.T_cam_comp.linear() = R;
  s.T_cam_comp.translation() = Eigen::Vector3d(0.1, 0.2, 2.5);
  s.camera_depth = 1.5;
  s.env.sun_glints = 6;
  cv::Mat frame;
  model.render(s, 1, frame);
  cv::Point2d c;
  model.project(s.T_cam_comp.translation(), c);
  // The ROI of eq. (14)-(16) at 2.5 m with w = 0.6 m and the depth limits: about 800 x 1600 px.
  std::optional<cv::Rect> roi;
  if (with_roi) roi = cv::Rect(static_cast<int>(c.x) - 400, static_cast<int>(c.y) - 800, 800, 1600);
  const PinholeCamera ci = in.pinhole();
  camera_detector::MarkerDetector markers({});
  camera_detector::LedParams lp;
  int n = 0;
  int64_t t0 = Clock::steady_ns(), end = t0 + static_cast<int64_t>(seconds * 1e9);
  while (Clock::steady_ns() < end) {
    auto leds = camera_detector::detect_leds(frame, roi, lp, ci);
    auto found = markers.detect(frame, roi);
    auto pose = camera_detector::estimate_dock_pose(found, g, ci);
    (void)leds, (void)pose;
    ++n;
  }
  return n / (static_cast<double>(Clock::steady_ns() - t0) * 1e-9);
}

}  // namespace

int bench_perception(Args& a) {
  double seconds = a.number("--seconds", 3, 0.5, 600);
  std::string scenario = a.option("--scenario").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/scenarios/default.yaml");
  std::string calib = a.option("--calibration").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/calibration/manta_g917.yaml");
  a.no_more_options();
  cv::setNumThreads(1);  // one core, as the goals are stated
  auto sc = sim::load_scenario(scenario);
  double f1 = fls_hz(512, 500, seconds, sc);
  double f2 = fls_hz(768, 2000, seconds, sc);
  double c1 = camera_hz(true, seconds, calib);
  double c2 = camera_hz(false, seconds, calib);
  std::printf("bench-perception fls_512x500_hz=%.1f fls_768x2000_hz=%.1f camera_full_roi_hz=%.1f camera_full_noroi_hz=%.1f\n",
              f1, f2, c1, c2);
  return 0;
}

}  // namespace dockline::cli
