// Camera detector on frames rendered by the simulator's camera model.
#include <catch2/catch.hpp>

#include <cmath>

#include "dockline/camera_detector/camera_detector.hpp"
#include "dockline/sim/camera_model.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::camera_detector;

namespace {
sim::CameraIntrinsics calib() {
  return sim::CameraIntrinsics::load(dockline::testing::source_dir() + "/config/calibration/manta_g917.yaml");
}
Intrinsics intr(const sim::CameraIntrinsics& c) { return c.pinhole(); }
// The component `dist` metres ahead, seen at `yaw` (its marker 0 faces the camera at yaw 0).
sim::CameraScene scene_at(double dist, double yaw, double lateral = 0) {
  sim::CameraScene s;
  // Component frame: z down = camera y; marker 0 normal (+x) must point back at the camera (-z_cam).
  Eigen::Matrix3d R;
  R << 0, -1, 0,  //
      0, 0, 1,    //
      -1, 0, 0;   // comp x -> -z_cam, comp y -> -x_cam, comp z -> +y_cam
  s.T_cam_comp = Eigen::Isometry3d::Identity();
  s.T_cam_comp.linear() = R * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.T_cam_comp.translation() = Eigen::Vector3d(lateral, 0, dist);
  s.up_cam = {0, -1, 0};
  s.camera_depth = 3.0;
  s.env.attenuation = 0.1;
  return s;
}
}  // namespace

TEST_CASE("the dock pose from all visible markers is within 3 cm at 2 m", "[camera_detector]") {
  auto c = calib();
  DockGeometry g;
  sim::CameraModel model(c, g, 7);
  MarkerDetector det({});
  for (double yaw : {0.0, 0.3, M_PI / 4}) {
    auto s = scene_at(2.0, yaw, 0.2);
    cv::Mat img;
    model.render(s, 1, img);
    auto markers = det.detect(img);
    REQUIRE(!markers.empty());
    auto pose = estimate_dock_pose(markers, g, intr(c));
    REQUIRE(pose.valid);
    double err = (pose.T_cam_comp.translation() - s.T_cam_comp.translation()).norm();
    INFO("yaw " << yaw << ": " << markers.size() << " markers, error " << err << " m, reprojection "
                << pose.reprojection_error << " px");
    CHECK(err < 0.03);
    if (yaw == M_PI / 4) CHECK(pose.markers_used == 2);
    CHECK(pose.covariance(0, 0) > 0);
  }
}

TEST_CASE("markers outside the region of interest are not searched", "[camera_detector]") {
  auto c = calib();
  DockGeometry g;
  sim::CameraModel model(c, g, 7);
  cv::Mat img;
  model.render(scene_at(2.0, 0.0), 1, img);
  MarkerDetector det({});
  CHECK(!det.detect(img).empty());
  CHECK(det.detect(img, cv::Rect(0, 0, 400, 400)).empty());
}

TEST_CASE("LED detection: the ROI keeps the component and drops surface glints", "[camera_detector]") {
  auto c = calib();
  DockGeometry g;
  sim::CameraModel model(c, g, 11);
  auto s = scene_at(6.0, 0.0);
  s.camera_depth = 1.0;  // near the surface: glints in the upper image
  s.env.sun_glints = 8;
  s.env.ambient = 0.6;
  cv::Mat img;
  model.render(s, 1, img);
  cv::Point2d centre;
  REQUIRE(model.project(s.T_cam_comp.translation(), centre));
  LedParams p;
  auto all = detect_leds(img, std::nullopt, p, intr(c));
  cv::Rect roi(static_cast<int>(centre.x) - 300, static_cast<int>(centre.y) - 300, 600, 600);
  auto in_roi = detect_leds(img, roi, p, intr(c));
  REQUIRE(!in_roi.empty());
  CHECK(cv::norm(in_roi[0].px - centre) < 40);
  CHECK(all.size() > in_roi.size());  // without the ROI the glints come too (paper Fig. 12b)
  // eq. (6): the blob's direction matches the component's.
  double az = std::atan2(s.T_cam_comp.translation().x(), s.T_cam_comp.translation().z());
  CHECK(std::abs(in_roi[0].dir.azimuth - az) < 0.01);
}
