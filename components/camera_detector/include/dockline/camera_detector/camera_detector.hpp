#pragma once
// Camera detection of the docking component (paper §3.2): the guiding LEDs by
// HSV thresholds inside an optional region of interest (eq. 6 gives their
// direction), and the dock's pose from ALL visible ArUco markers at once.
// Plain types (cv::Mat, Eigen); no DDS.
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "dockline/base/camera_model.hpp"
#include "dockline/base/dock_geometry.hpp"

namespace dockline::camera_detector {

// The camera model is base's (eq. 5-6 with plumb_bob distortion), for the image as
// received (PinholeCamera::for_image applies the hardware ROI and binning).
using Intrinsics = PinholeCamera;

// eq. (6): direction of a pixel (distortion removed first).
using Direction = CameraAngles;
Direction pixel_direction(const Intrinsics& in, const cv::Point2d& px);

// A camera frame as the detectors take it: BGR for the HSV test (empty for mono8) and
// grey for the markers (and for the LEDs when there is no colour).
struct FrameViews {
  cv::Mat bgr;
  cv::Mat grey;
};
// The cv::cvtColor code that debayers a sensor_msgs encoding (bayer_rggb8, bayer_bggr8,
// bayer_gbrg8, bayer_grbg8) to BGR, or -1. OpenCV names a mosaic by its second row's second and
// third pixels (not by its first two), so bayer_rggb8 is cv::COLOR_BayerBG2BGR.
int bayer_to_bgr_code(std::string_view encoding);
// `raw` (CV_8UC1, one byte per pixel) in the encoding `encoding` as the detectors' views:
// mono8 as grey; bayer_*8 debayered. nullopt: an encoding the detector does not handle.
std::optional<FrameViews> frame_views(const cv::Mat& raw, std::string_view encoding);
// The same with the colour only where it is searched: `bgr` is full size but debayered
// only inside `colour` (aligned to the mosaic's 2x2 cells, with a margin); `grey` is the
// whole frame, straight from the mosaic (an empty `colour`: no BGR view at all). A tenth
// of the work for a small window.
std::optional<FrameViews> frame_views(const cv::Mat& raw, std::string_view encoding, const cv::Rect& colour);

struct LedParams {
  // HSV (OpenCV: H 0..180). Saturated centres (V >= v_saturated) pass at any hue and saturation.
  int h_min = 70, h_max = 100, s_min = 50, v_min = 240, v_saturated = 250;
  int open_px = 1;            // morphological opening radius (removes single hot pixels)
  int close_px = 3;           // closing radius (joins an LED's halo)
  double min_area_px = 20;    // [px^2]
  double max_area_px = 5e5;   // [px^2]
};

struct LedBlob {
  cv::Point2d px;             // centroid [px] in full-image coordinates
  double area = 0;            // [px^2]
  Direction dir{};
  double score = 0;           // [-] brightness x compactness
};

// Detects LED blobs in a BGR (HSV test) or grey (brightness only) image, inside `roi`
// when given (the FLS-derived region of eq. 14-16). Sorted by score, best first.
std::vector<LedBlob> detect_leds(const cv::Mat& image, const std::optional<cv::Rect>& roi, const LedParams& p,
                                 const Intrinsics& in);

struct Marker {
  int id;
  std::array<cv::Point2f, 4> corners;  // ArUco order, full-image pixels
};

struct MarkerParams {
  int dictionary = 0;         // cv::aruco::DICT_4X4_50
  bool aruco3 = true;         // OpenCV's faster ArUco3 mode (4.6: useAruco3Detection)
  bool subpixel = true;       // CORNER_REFINE_SUBPIX
};

// The one place that talks to OpenCV's aruco module (its API changes in 4.7).
class MarkerDetector {
 public:
  explicit MarkerDetector(const MarkerParams& p);
  ~MarkerDetector();
  std::vector<Marker> detect(const cv::Mat& gray, const std::optional<cv::Rect>& roi = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DockPose {
  bool valid = false;
  Eigen::Isometry3d T_cam_comp = Eigen::Isometry3d::Identity();  // component frame in the camera frame
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();  // [x y z rx ry rz]
  double reprojection_error = 0;  // [px] RMS
  int markers_used = 0;
};

// The dock's pose from every detected marker of the layout at once (solvePnP on all
// corners), not one marker at a time. Covariance from the reprojection residual.
DockPose estimate_dock_pose(const std::vector<Marker>& markers, const DockGeometry& layout, const Intrinsics& in);

}  // namespace dockline::camera_detector
