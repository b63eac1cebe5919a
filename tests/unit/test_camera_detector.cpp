// Camera detector on frames rendered by the simulator's camera model.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "dockline/camera_detector/camera_detector.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/scene.hpp"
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

// The sensor_msgs Bayer encodings with their 2x2 cells, colour letters at (0,0) (1,0) (0,1) (1,1).
const std::vector<std::pair<std::string, std::string>> kBayer{
    {"bayer_rggb8", "RGGB"}, {"bayer_bggr8", "BGGR"}, {"bayer_gbrg8", "GBRG"}, {"bayer_grbg8", "GRBG"}};

// A BGR image sampled as the mosaic `cell` (the test's own mosaicking, not OpenCV's).
cv::Mat mosaic(const cv::Mat& bgr, const std::string& cell) {
  cv::Mat out(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const char c = cell[2 * (y & 1) + (x & 1)];
      out.at<uint8_t>(y, x) = bgr.at<cv::Vec3b>(y, x)[c == 'B' ? 0 : c == 'G' ? 1 : 2];
    }
  return out;
}

// The default scenario's water with the camera `d` metres in front of the component, facing it.
struct DefaultWater {
  sim::Scenario sc = sim::load_scenario(dockline::testing::source_dir() + "/config/scenarios/default.yaml");
  VehicleMounts mounts = load_vehicle_mounts(dockline::testing::source_dir() + "/config/vehicle.yaml");
  DockGeometry g;
  sim::CameraScene at(double d) const {
    sim::WorldPoses w;
    w.component_p = {0, 0, 2.5};
    w.vehicle_p = {-d - mounts.camera.t_body.x(), 0, 2.5};
    return sim::build_camera_scene(sc, g, w, mounts.camera);
  }
};

// Only the hue test of LedParams (saturated centres of any hue are not accepted).
LedParams hue_only() {
  LedParams p;
  p.v_saturated = 256;
  return p;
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


TEST_CASE("each Bayer encoding debayers to the colour it was mosaicked from", "[camera_detector]") {
  const cv::Mat bgr(64, 64, CV_8UC3, cv::Scalar(40, 200, 120));  // B, G, R all different
  for (const auto& [enc, cell] : kBayer) {
    auto v = frame_views(mosaic(bgr, cell), enc);
    REQUIRE(v);
    INFO(enc);
    CHECK(v->bgr.at<cv::Vec3b>(32, 32) == cv::Vec3b(40, 200, 120));
    CHECK(v->grey.at<uint8_t>(32, 32) == Approx(0.114 * 40 + 0.587 * 200 + 0.299 * 120).margin(1));
  }
  auto mono = frame_views(cv::Mat(8, 8, CV_8UC1, cv::Scalar(77)), "mono8");
  REQUIRE(mono);
  CHECK(mono->bgr.empty());
  CHECK(mono->grey.at<uint8_t>(3, 3) == 77);
  for (const char* other : {"rgb8", "bgr8", "mono16", "bayer_rggb16", ""})
    CHECK_FALSE(frame_views(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)), other));
}

TEST_CASE("the rendered LEDs pass the HSV thresholds at 2 4 and 6 m in the default water", "[camera_detector]") {
  DefaultWater water;
  auto c = calib();
  sim::CameraModel model(c, water.g, sim::camera_seed(water.sc));
  for (double d : {2.0, 4.0, 6.0}) {
    auto s = water.at(d);
    cv::Mat raw;
    model.render(s, 1, raw, true);
    auto v = frame_views(raw, "bayer_rggb8");  // the camera model's mosaic
    REQUIRE(v);
    cv::Point2d ctr;
    REQUIRE(model.project(s.T_cam_comp.translation(), ctr));
    const double f = c.K(0, 0);
    // The enclosure (0.15 m x 0.40 m), with a margin for the glow.
    const cv::Rect enclosure(static_cast<int>(ctr.x - f * 0.15 / d), static_cast<int>(ctr.y - f * 0.25 / d),
                             static_cast<int>(f * 0.30 / d), static_cast<int>(f * 0.50 / d));
    const cv::Rect roi(enclosure.x - 200, enclosure.y - 200, enclosure.width + 400, enclosure.height + 400);
    auto blobs = detect_leds(v->bgr, roi, hue_only(), intr(c));
    REQUIRE(!blobs.empty());
    double area = 0;
    for (const auto& b : blobs)
      if (enclosure.contains(cv::Point(b.px))) area += b.area;
    // The hue of what passed (OpenCV H 0..180).
    cv::Mat hsv, mask;
    cv::cvtColor(v->bgr(enclosure), hsv, cv::COLOR_BGR2HSV);
    const LedParams p;
    cv::inRange(hsv, cv::Scalar(p.h_min, p.s_min, p.v_min), cv::Scalar(p.h_max, 255, 255), mask);
    const cv::Scalar mean = cv::mean(hsv, mask);
    INFO(d << " m: " << blobs.size() << " blobs in the ROI, " << area << " px^2 on the enclosure; passing pixels "
           << cv::countNonZero(mask) << ", mean H " << mean[0] << " S " << mean[1] << " V " << mean[2]);
    CHECK(enclosure.contains(cv::Point(blobs[0].px)));
    // At least a quarter of the enclosure's image passes the hue test.
    CHECK(area > 0.25 * (f * 0.1524 / d) * (f * 0.40 / d));
  }
}

TEST_CASE("the LED is found by its hue in every Bayer encoding but not when debayered in the wrong phase",
          "[camera_detector]") {
  DefaultWater water;
  auto c = calib();
  sim::CameraModel model(c, water.g, sim::camera_seed(water.sc));
  auto s = water.at(4.0);
  cv::Mat raw, bgr;
  model.render(s, 1, raw, true);
  cv::cvtColor(raw, bgr, cv::COLOR_BayerBG2BGR);  // the scene in colour, re-mosaicked below
  cv::Point2d ctr;
  REQUIRE(model.project(s.T_cam_comp.translation(), ctr));
  const cv::Rect roi(static_cast<int>(ctr.x) - 300, static_cast<int>(ctr.y) - 300, 600, 600);
  for (const auto& [enc, cell] : kBayer) {
    INFO(enc);
    const cv::Mat m = mosaic(bgr, cell);
    auto v = frame_views(m, enc);
    REQUIRE(v);
    auto blobs = detect_leds(v->bgr, roi, hue_only(), intr(c));
    REQUIRE(!blobs.empty());
    CHECK(std::abs(blobs[0].px.x - ctr.x) < 40);
    CHECK(std::abs(blobs[0].px.y - ctr.y) < 150);  // on the enclosure, above or below the marker
    // Read as the mosaic with red and blue swapped, the cyan LED turns yellow: no hue match.
    const std::string swapped = enc == "bayer_rggb8"   ? "bayer_bggr8"
                                : enc == "bayer_bggr8" ? "bayer_rggb8"
                                : enc == "bayer_gbrg8" ? "bayer_grbg8"
                                                       : "bayer_gbrg8";
    auto wrong = frame_views(m, swapped);
    REQUIRE(wrong);
    CHECK(detect_leds(wrong->bgr, roi, hue_only(), intr(c)).empty());
  }
  // mono8 stays: brightness alone.
  cv::Mat mono;
  model.render(s, 1, mono);
  auto v = frame_views(mono, "mono8");
  REQUIRE(v);
  auto blobs = detect_leds(v->grey, roi, LedParams{}, intr(c));
  REQUIRE(!blobs.empty());
  CHECK(std::abs(blobs[0].px.x - ctr.x) < 40);
}
