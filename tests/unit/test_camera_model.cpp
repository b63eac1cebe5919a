// The simulated forward-looking camera: projection (eq. 5), rendering that OpenCV's ArUco
// and a brightness/HSV detector can work on, turbidity, glints, determinism, calibration.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "dockline/sim/camera_model.hpp"

using namespace dockline;
using namespace dockline::sim;

namespace {

const std::string kCalibration = DOCKLINE_SOURCE_DIR "/config/calibration/manta_g917.yaml";

CameraIntrinsics pinhole() {  // Manta G-917 size, no distortion
  CameraIntrinsics in;
  in.K = cv::Matx33d(1630, 0, 1691.5, 0, 1630, 1354.5, 0, 0, 1);
  in.dist.assign(5, 0.0);
  return in;
}

// The component `range` metres ahead of the camera (offset sideways/down by x, y), turned
// by `yaw` about its vertical axis; at yaw 0 marker 0 faces the camera.
CameraScene scene_at(double range, double yaw_deg, double x = 0, double y = 0) {
  CameraScene s;
  Eigen::Matrix3d R;  // columns: comp x, y, z in the camera frame (comp x towards the camera)
  R << 0, -1, 0,      //
      0, 0, 1,        //
      -1, 0, 0;
  s.T_cam_comp = Eigen::Isometry3d::Identity();
  s.T_cam_comp.linear() =
      R * Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.T_cam_comp.translation() = Eigen::Vector3d(x, y, range);
  s.up_cam = Eigen::Vector3d(0, -1, 0);
  s.camera_depth = 3.0;
  return s;
}

struct Found {
  std::map<int, std::vector<cv::Point2f>> corners;  // by id
};

Found detect_aruco(const cv::Mat& img, const DockGeometry& g) {
  auto dict = cv::aruco::getPredefinedDictionary(g.aruco_dictionary);
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(img, dict, corners, ids, params);
  Found f;
  for (size_t i = 0; i < ids.size(); ++i) f.corners[ids[i]] = corners[i];
  return f;
}

std::set<int> facing_ids(const CameraModel& cam, const CameraScene& s) {
  std::set<int> ids;
  for (int m = 0; m < 4; ++m)
    if (!cam.marker_corners(s, m).empty()) ids.insert(cam.geometry().marker_ids[m]);
  return ids;
}

std::set<int> found_ids(const Found& f) {
  std::set<int> ids;
  for (const auto& [id, c] : f.corners) ids.insert(id);
  return ids;
}

// Largest distance between detected corners and the model's corners of the same marker.
double corner_error(const CameraModel& cam, const CameraScene& s, const Found& f) {
  double worst = 0;
  for (int m = 0; m < 4; ++m) {
    const auto it = f.corners.find(cam.geometry().marker_ids[m]);
    if (it == f.corners.end()) continue;
    const auto truth = cam.marker_corners(s, m);
    REQUIRE(truth.size() == 4);
    for (int k = 0; k < 4; ++k) worst = std::max(worst, cv::norm(cv::Point2d(it->second[k]) - truth[k]));
  }
  return worst;
}

}  // namespace

TEST_CASE("marker corners land where the pinhole model of eq. (5) puts them", "[camera]") {
  const CameraModel cam(pinhole(), DockGeometry{}, 1);
  // Component 2 m ahead, marker 0 facing: its plate lies 0.085 m in front of the axis, so
  // the corners are at (±0.06, ±0.06, 1.915) m: u = 1630·(±0.06/1.915) + 1691.5.
  const auto c = cam.marker_corners(scene_at(2.0, 0), 0);
  REQUIRE(c.size() == 4);
  const double o = 1630 * 0.06 / 1.915;  // 51.07 px
  const cv::Point2d expect[4] = {
      {1691.5 - o, 1354.5 - o}, {1691.5 + o, 1354.5 - o}, {1691.5 + o, 1354.5 + o}, {1691.5 - o, 1354.5 + o}};
  for (int k = 0; k < 4; ++k) {
    CHECK(c[k].x == Approx(expect[k].x).margin(1.0));
    CHECK(c[k].y == Approx(expect[k].y).margin(1.0));
  }
  // Off-centre and turned: every corner still follows u = fx·x/z + cx, v = fy·y/z + cy.
  const CameraScene s = scene_at(2.5, 30, 0.4, -0.3);
  for (int m = 0; m < 4; ++m) {
    const auto px = cam.marker_corners(s, m);
    if (px.empty()) continue;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p = s.T_cam_comp * cam.geometry().marker_corner(m, k);
      CHECK(px[k].x == Approx(1630 * p.x() / p.z() + 1691.5).margin(1.0));
      CHECK(px[k].y == Approx(1630 * p.y() / p.z() + 1354.5).margin(1.0));
    }
  }
}

TEST_CASE("with distortion the projection matches cv::projectPoints", "[camera]") {
  const CameraIntrinsics in = CameraIntrinsics::load(kCalibration);
  const CameraModel cam(in, DockGeometry{}, 1);
  // Near the image corner, where the plumb_bob terms matter most.
  for (const CameraScene& s :
       {scene_at(2.0, 20, 1.6, 1.2), scene_at(3.0, -35, -2.5, -1.8), scene_at(1.5, 0)}) {
    int checked = 0;
    for (int m = 0; m < 4; ++m) {
      const auto px = cam.marker_corners(s, m);
      if (px.empty()) continue;
      std::vector<cv::Point3d> pts;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = s.T_cam_comp * cam.geometry().marker_corner(m, k);
        pts.emplace_back(p.x(), p.y(), p.z());
      }
      std::vector<cv::Point2d> ref;
      cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(in.K), in.dist, ref);
      for (int k = 0; k < 4; ++k) CHECK(cv::norm(px[k] - ref[k]) < 1.0);
      ++checked;
    }
    CHECK(checked >= 1);
  }
}

TEST_CASE("ArUco finds the facing marker at 2 m in clear water where marker_corners says", "[camera]") {
  const CameraModel cam(CameraIntrinsics::load(kCalibration), DockGeometry{}, 7);
  for (const CameraScene& s : {scene_at(2.0, 0), scene_at(2.0, 10, 0.5, 0.3)}) {
    cv::Mat img;
    cam.render(s, 0, img);
    REQUIRE(img.type() == CV_8UC1);
    REQUIRE(img.size() == cv::Size(3384, 2710));
    const Found f = detect_aruco(img, cam.geometry());
    CHECK(found_ids(f).count(0) == 1);
    for (int id : found_ids(f)) CHECK(facing_ids(cam, s).count(id) == 1);  // no wrong ids
    CHECK(corner_error(cam, s, f) < 1.5);
  }
}

TEST_CASE("at 2 m with the component turned 45 degrees two markers are found", "[camera]") {
  const CameraModel cam(CameraIntrinsics::load(kCalibration), DockGeometry{}, 7);
  const CameraScene s = scene_at(2.0, 45);
  REQUIRE(facing_ids(cam, s).size() == 2);
  cv::Mat img;
  cam.render(s, 0, img);
  const Found f = detect_aruco(img, cam.geometry());
  CHECK(found_ids(f) == facing_ids(cam, s));
  CHECK(corner_error(cam, s, f) < 1.5);
}

TEST_CASE("in turbid water at 6 m the markers fade but the LED glow stays the brightest spot", "[camera]") {
  const CameraModel cam(CameraIntrinsics::load(kCalibration), DockGeometry{}, 7);
  CameraScene s = scene_at(6.0, 0);
  s.env.attenuation = 1.5;
  cv::Mat img;
  cam.render(s, 0, img);
  CHECK(detect_aruco(img, cam.geometry()).corners.empty());

  cv::Point2d led;
  REQUIRE(cam.project(s.T_cam_comp * Eigen::Vector3d(0, 0, cam.geometry().led_z), led));
  // Within 300 px (1.1 m at 6 m) of the component, the brightest spot is the LED glow.
  const cv::Rect near =
      cv::Rect(int(led.x) - 300, int(led.y) - 300, 600, 600) & cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat smooth;
  cv::GaussianBlur(img(near), smooth, cv::Size(0, 0), 8);
  double hi;
  cv::Point at;
  cv::minMaxLoc(smooth, nullptr, &hi, nullptr, &at);
  // ... on the component itself (the enclosure is 0.4 m tall: ±54 px at 6 m).
  CHECK(cv::norm(cv::Point2d(at + near.tl()) - led) < 1630 * 0.2 / 6);
  // A clear blob, not noise: well above the water on either side of it.
  const double side = std::max(smooth.at<uint8_t>(300, 20), smooth.at<uint8_t>(300, 580));
  CHECK(hi - side > 8);
}

TEST_CASE("the same seed and frame give identical bytes, other frames other noise", "[camera]") {
  const CameraIntrinsics in = CameraIntrinsics::load(kCalibration);
  const CameraModel a(in, DockGeometry{}, 42), b(in, DockGeometry{}, 42);
  const CameraScene s = scene_at(3.0, 20);
  for (bool bayer : {false, true}) {
    cv::Mat f1, f1_again, f2;
    a.render(s, 5, f1, bayer);
    b.render(s, 5, f1_again, bayer);
    a.render(s, 6, f2, bayer);
    CHECK(cv::norm(f1, f1_again, cv::NORM_INF) == 0);
    cv::Mat diff;
    cv::absdiff(f1, f2, diff);
    CHECK(cv::countNonZero(diff) > int(f1.total() / 4));  // noise everywhere differs
    CHECK(cv::mean(diff)[0] < 4);                         // but only noise: the scene is the same
  }
}

TEST_CASE("near the surface sun glints appear as bright blobs high in the image", "[camera]") {
  const CameraModel cam(CameraIntrinsics::load(kCalibration), DockGeometry{}, 3);
  CameraScene s = scene_at(3.0, 0, 0.0, 1.5);  // component 1.5 m below the camera
  s.camera_depth = 1.0;
  s.env.ambient = 0.4;
  s.env.sun_glints = 6;
  cv::Point2d comp;
  REQUIRE(cam.project(s.T_cam_comp.translation(), comp));

  auto upper_blobs = [&](const cv::Mat& img) {
    cv::Mat bright, labels, stats, centroids;
    cv::threshold(img, bright, 235, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponentsWithStats(bright, labels, stats, centroids);
    int count = 0;
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) < 9) continue;
      const cv::Point2d c(centroids.at<double>(i, 0), centroids.at<double>(i, 1));
      if (cv::norm(c - comp) < 500) continue;  // the component's own glow
      CHECK(c.y < img.rows / 2.0);             // glints are near the surface: upper half
      ++count;
    }
    return count;
  };
  cv::Mat img;
  cam.render(s, 11, img);
  CHECK(upper_blobs(img) >= 3);
  s.env.sun_glints = 0;
  cam.render(s, 11, img);
  CHECK(upper_blobs(img) == 0);
}

TEST_CASE("the Bayer mosaic is RGGB: blue-green water, bright cyan-green LEDs", "[camera]") {
  const CameraModel cam(CameraIntrinsics::load(kCalibration), DockGeometry{}, 3);
  const CameraScene s = scene_at(4.0, 0);
  cv::Mat raw, bgr, hsv;
  cam.render(s, 0, raw, true);
  REQUIRE(raw.type() == CV_8UC1);
  cv::cvtColor(raw, bgr, cv::COLOR_BayerBG2BGR);  // OpenCV's name for an RGGB sensor
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const cv::Scalar water = cv::mean(bgr(cv::Rect(200, 1300, 400, 200)));
  CHECK(water[1] > water[2] + 10);  // green over red
  CHECK(water[0] > water[2] + 10);  // blue over red
  // The lit enclosure above the marker plate: the LED blob.
  cv::Point2d p;
  REQUIRE(cam.project(s.T_cam_comp * Eigen::Vector3d(0, 0, -0.14), p));
  const cv::Vec3b led = hsv.at<cv::Vec3b>(cv::Point(p));
  CHECK(led[2] >= 230);                   // V: near saturation
  CHECK((led[0] >= 75 && led[0] <= 95));  // H: cyan-green (OpenCV 0..180)
}

TEST_CASE("the calibration file loads", "[camera]") {
  const CameraIntrinsics in = CameraIntrinsics::load(kCalibration);
  CHECK(in.width == 3384);
  CHECK(in.height == 2710);
  CHECK(in.K(0, 0) == Approx(1630).margin(20));
  CHECK(in.K(1, 1) == Approx(in.K(0, 0)));
  CHECK(std::abs(in.K(0, 2) - 3384 / 2.0) < 50);
  CHECK(std::abs(in.K(1, 2) - 2710 / 2.0) < 50);
  REQUIRE(in.dist.size() == 5);
  CHECK(in.dist[0] == Approx(-0.05).margin(0.02));
}

TEST_CASE("a calibration file without a key is refused naming the file and the key", "[camera]") {
  const auto path =
      std::filesystem::temp_directory_path() / ("dockline_calib_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream f(path);
    f << "%YAML:1.0\n---\nimage_width: 3384\nimage_height: 2710\ndistortion_model: plumb_bob\n"
         "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
         "   data: [ -0.05, 0., 0., 0., 0. ]\n";
  }
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(CameraIntrinsics::load(path.string()),
                    Contains(path.string()) && Contains("camera_matrix"));
  std::filesystem::remove(path);
}

namespace {

// FNV-1a of an image's bytes, row by row (the golden test compares renders bit for bit).
uint64_t fnv1a(const cv::Mat& img) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (int y = 0; y < img.rows; ++y) {
    const uint8_t* p = img.ptr<uint8_t>(y);
    for (size_t x = 0; x < img.cols * img.elemSize(); ++x) h = (h ^ p[x]) * 0x100000001b3ull;
  }
  return h;
}

}  // namespace

// Golden values recorded with CameraModel::render before it was split into named steps
// (the split must not change a bit, nor the order of the random draws); they change only
// with a deliberate change of the renderer (or of OpenCV's filters).
TEST_CASE("golden: rendered frames are unchanged, byte for byte", "[camera][golden]") {
  const CameraModel cam(CameraIntrinsics::load(kCalibration), DockGeometry{}, 42);
  struct Frame {
    const char* name;
    CameraScene scene;
    uint64_t frame;
    bool bayer;
    uint64_t golden;
  };
  CameraScene turbid = scene_at(6.0, 0);
  turbid.env.attenuation = 1.5, turbid.env.backscatter = 0.3, turbid.env.forward_scatter = 0.004;
  CameraScene surface = scene_at(3.0, 15, 0.3, 1.5);
  surface.camera_depth = 1.0;
  surface.up_cam = Eigen::Vector3d(0, -0.95, 0.31).normalized();
  surface.env.ambient = 0.4, surface.env.sun_glints = 6, surface.env.gain_db = 4, surface.env.exposure_s = 0.012;
  surface.floaters = {Eigen::Vector3d(-1.0, -1.2, 4.0), Eigen::Vector3d(1.2, -1.1, 5.0)};
  surface.floater_albedo = 0.3;
  CameraScene night = scene_at(2.5, -30, -0.2, 0.1);
  night.env.ambient = 0, night.env.led_intensity = 0.5, night.env.noise = 0;
  const std::vector<Frame> frames = {
      {"clear water, 2 m, mono", scene_at(2.0, 10, 0.5, 0.3), 0, false, 0xd7c650626b64174bull},
      {"clear water, 3 m, Bayer", scene_at(3.0, 20), 5, true, 0x3b13336f90c05068ull},
      {"turbid water, 6 m, mono", turbid, 3, false, 0xe253936beafe3595ull},
      {"near the surface: glints and floaters, Bayer", surface, 11, true, 0x1ae0983d488bc208ull},
      {"near the surface: glints and floaters, mono, next frame", surface, 12, false, 0x4e72a65e7daadd53ull},
      {"night, no noise, mono", night, 0, false, 0xd0d12e9d63fc2a87ull},
  };
  cv::Mat img;
  for (const Frame& f : frames) {
    cam.render(f.scene, f.frame, img, f.bayer);
    INFO(f.name << ": digest 0x" << std::hex << fnv1a(img));
    CHECK(fnv1a(img) == f.golden);
  }
}
