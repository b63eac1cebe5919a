#pragma once
// The evaluations' two halves, kept apart so that truth cannot leak into the software:
//
//  * Approach (the world): a straight approach in the SIL world (sim::World on simulated
//    time, the vehicle's own controller steering it at constant depth and speed), with the
//    sonar pinged and the camera rendered on fixed rates. Each sample carries the sensor
//    data, the vehicle's navigation (with its errors) and, apart, the ground truth.
//  * Perception (the vehicle): the vehicle's detectors, fusion and tracker, fed only the
//    sensor data, the navigation and the operator's briefing. It never sees the truth.
//
// Used by `dockline eval perception` and `dockline eval table3`.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "dockline/base/camera_model.hpp"
#include "dockline/base/dock_geometry.hpp"
#include "dockline/base/frames.hpp"
#include "dockline/camera_detector/camera_detector.hpp"
#include "dockline/fusion/dock_tracker.hpp"
#include "dockline/fusion/fixes.hpp"
#include "dockline/sim/briefing.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/fls_model.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/sonar_detector/fls_detector.hpp"

namespace dockline::cli {

struct ApproachConfig {
  sim::Scenario sc;            // the world (start bearing, depth and the dock from it)
  double start = 40;           // [m] horizontal distance of the camera from the component at the start
  double stop = 1.0;           // [m] ... at the end
  double speed = 0.5;          // [m/s]
  double sonar_hz = 10, camera_hz = 4;
  sim::FlsConfig fls;          // the sonar's settings (range, bins); the scenario adds the sea's noise
  std::string calibration;     // camera calibration file
  VehicleMounts mounts;
  bool colour = true;          // Bayer rendering, debayered to BGR (else mono)
  bool camera = true;          // render camera frames
};

// The truth of one sample (for scoring only).
struct Truth {
  Eigen::Vector3d component;     // NED [m], centre of the enclosure
  double sonar_range = 0;        // [m] sonar to component
  double camera_range = 0;       // [m] camera to component
  Eigen::Isometry3d T_cam_comp;  // component frame in the camera optical frame
};

struct Sample {
  enum class Kind { Ping, Frame } kind = Kind::Ping;
  double t = 0;
  fusion::NavPose nav;           // the vehicle's navigation, with its errors
  const cv::Mat* data = nullptr; // ping (CV_8UC1, bins x beams) or frame (BGR or mono, full sensor)
  Truth truth;
};

class Approach {
 public:
  explicit Approach(const ApproachConfig& c);
  ~Approach();
  bool next(Sample& s);  // false when the approach has ended
  const std::vector<float>& beam_azimuths() const;
  const std::vector<float>& bin_ranges() const;
  const sim::CameraIntrinsics& intrinsics() const;
  const ApproachConfig& config() const { return c_; }

 private:
  struct Impl;
  ApproachConfig c_;
  std::unique_ptr<Impl> impl_;
};


struct PerceptionConfig {
  std::string name;
  sonar_detector::FlsDetectorParams fls;
  fusion::FixConfig fix;                 // mounts, depth limits of the ROI (eq. 16), registration
  // When set, the ROI's depth limits are the briefed depth ± this (paper §5.3's
  // enhancement) instead of fix.depth_min..depth_max.
  std::optional<double> roi_depth_margin;
  camera_detector::LedParams led;
  int led_width = 0, led_height = 0;     // image size the LED search runs at (0: the full sensor)
  bool roi = true;                       // LED search inside the FLS window (else the whole frame)
  bool aruco = true;
  camera_detector::MarkerParams marker;
  double sonar_max_age = 0.25;           // [s] a sonar return this old still places the window
  double gate = 15.0;                    // [m] sonar objects farther than this from the briefed dock are not it
};

struct PingResult {
  bool tracked = false;
  fusion::SonarReturn ret;          // the object's centroid
  double centre_range = 0;          // [m] the component's centre (front face + radius), for fusion
  std::optional<fusion::Fix> fix;  // FLS only (depth from the briefing)
};

struct FrameResult {
  std::optional<cv::Rect> roi;                  // full-sensor pixels
  std::vector<camera_detector::LedBlob> leds;   // full-sensor pixels, best first
  int chosen = -1;                              // the LED blob fusion registered, else -1
  std::optional<fusion::Fix> fused;             // FLS-FLC
  Eigen::Vector3d fused_cam = Eigen::Vector3d::Zero();
  std::optional<camera_detector::DockPose> aruco;
  std::optional<fusion::Fix> aruco_fix;
};

class Perception {
 public:
  Perception(const PerceptionConfig& c, const PinholeCamera& cam, const sim::OperatorBriefing& b);
  ~Perception();
  PingResult ping(const cv::Mat& ping, const std::vector<float>& az, const std::vector<float>& ranges,
                  const fusion::NavPose& nav, double t);
  FrameResult frame(const cv::Mat& image, const fusion::NavPose& nav, double t);
  fusion::DockEstimate estimate(double t);
  const PerceptionConfig& config() const { return c_; }

 private:
  PerceptionConfig c_;
  PinholeCamera cam_;
  sim::OperatorBriefing brief_;
  fusion::FixBuilder fixes_;
  sonar_detector::FlsDetector det_;
  camera_detector::MarkerDetector markers_;
  fusion::DockTracker tracker_;
  sonar_detector::Result res_;
  std::optional<fusion::SonarReturn> last_ret_, last_centre_;
  double last_ret_t_ = -1e9;
  DockGeometry geom_;
};

// Scoring helpers (truth side).
// Distance [m] from the ray of pixel px to the dock's visible structure (the segment from
// the buoy to the magnet), at the truth's pose.
double ray_miss_distance(const PinholeCamera& cam, const cv::Point2d& px, const Truth& t, const DockGeometry& g);
double median(std::vector<double> v);

struct Score;
// The per-bin table of a score (range_m = the bin's far edge).
void print_bins(const Score& sc);

// Range bins of a sensor's true distance to the component: 0.5 m below 10 m, 2.5 m to
// 30 m, 5 m beyond. The key is the bin's far edge in cm.
int range_bin(double r);

// What one perception pipeline did on one approach, scored against the truth.
struct Score {
  struct Counts {
    int n = 0, ok = 0;
  };
  std::map<int, Counts> fls, led, aruco;  // by range_bin (sonar's or camera's true range)
  std::vector<double> fused_err, fused_vs_aruco, aruco_err, tracker_err;
  int fused_fixes = 0, false_fixes = 0, false_fls_only = 0, false_leds = 0;
  void ping(const PingResult& r, const Sample& s);
  void frame(const FrameResult& r, const Sample& s, const PinholeCamera& cam, const DockGeometry& g);
  void estimate(const fusion::DockEstimate& e, const Sample& s);
  // The farthest bin [m] in which the detector found the dock in at least half of its
  // samples (bins with fewer than 2 samples do not count).
  static double reach(const std::map<int, Counts>& bins);
};
double percentile(std::vector<double> v, double q);

}  // namespace dockline::cli
