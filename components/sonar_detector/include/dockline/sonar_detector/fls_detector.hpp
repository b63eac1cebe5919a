#pragma once
// Forward-looking sonar dock detector (paper §3.1, Fig. 10): beam-artifact masking with the
// Hough transform, motion-compensated two-frame averaging (eq. (3)-(4)), median blur,
// histogram threshold, connected components, hierarchical agglomerative clustering, dock
// size matching and a simple tracker. Plain types only (cv::Mat, structs in SI units).
//
// Image layout: CV_8UC1, rows = range bins (ranges [m] increasing), cols = beams (azimuths
// [rad] increasing). Sonar frame: x forward, y right; azimuth θ = atan2(y, x).
// Navigation pose: NED north/east [m], yaw [rad] (clockwise seen from above).
#include <cstdint>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

namespace dockline::sonar_detector {

struct Pose {
  double north = 0;  // [m]
  double east = 0;   // [m]
  double yaw = 0;    // [rad]
};

// Sonar pose in the vehicle body frame (x forward, y right).
struct SonarMount {
  double x = 0;    // [m]
  double y = 0;    // [m]
  double yaw = 0;  // [rad]
};

struct MaskParams {
  double background_ratio = 1.5;     // [-] > 1: a Hough point is a pixel above ratio × its row's mean
  double angle_tolerance = 2.0 * std::numbers::pi / 180;  // [rad] (0, pi/4]: lines this close to a column
  double theta_step = 0.5 * std::numbers::pi / 180;       // [rad] > 0: Hough angle resolution
  double min_votes_fraction = 0.35;  // [-] (0, 1]: votes / rows a line needs
  double min_contrast = 1.3;         // [-] >= 1: line mean / mean of its rows' means
  int neighbour_columns = 3;         // [beams] 1..32: each side, for the fill median
};

// One masked artifact: the Hough line rho = x cos(theta) + y sin(theta) (pixels).
struct MaskedLine {
  float rho = 0;       // [px]
  float theta = 0;     // [rad]
  int votes = 0;       // [-]
  float contrast = 0;  // [-]
};

struct ThresholdParams {
  double k_sigma = 4.0;  // [-] > 0: threshold = mode + k_sigma × background spread
  int min_offset = 8;    // [levels] 1..254: at least this far above the background mode
};

struct ComponentParams {
  int min_pixels = 4;         // [px] >= 1: smaller components are dropped
  int max_components = 200;   // [-] >= 1: the largest are kept (bounds the O(n^3) clustering)
};

enum class Linkage { kSingle, kAverage };

struct DockSize {
  double min_extent = 0.1;        // [m] > 0: smallest plausible major extent
  double max_extent = 3.0;        // [m] > min_extent: largest plausible major extent
  double extent_tolerance = 0.5;  // [m] > 0: score falls by 1/e per this much outside
};

struct TrackerParams {
  double gate = 2.0;           // [m] > 0: association distance in NED
  int min_hits = 3;            // [pings] >= 1: hits before a track can be reported
  int max_misses = 5;          // [pings] >= 0: misses before a track is dropped
  double min_score = 0.05;     // [-] 0..1: weaker candidates start no track
  double position_gain = 0.5;  // [-] (0, 1]: position update weight
  double quality_decay = 0.8;  // [-] (0, 1): per-ping decay of a track's accumulated score
  int max_tracks = 16;         // [-] >= 1
};

struct FlsDetectorParams {
  MaskParams mask;
  bool mask_enabled = true;
  bool averaging_enabled = true;
  int median_kernel = 5;            // [px] odd, 1..15 (1 = off); 9 is slow on large images
  double max_range = 50.0;          // [m] > 0: histogram and detection use bins up to here
  ThresholdParams threshold;
  ComponentParams components;
  double cluster_distance = 3.0;    // [m] > 0: ~ dock platform diagonal (1.4 × 2.6 m)
  Linkage linkage = Linkage::kSingle;
  DockSize dock;
  TrackerParams tracker;
  SonarMount mount;
  bool debug_images = false;
};

// A connected component (or a cluster of them) in sonar coordinates.
struct Blob {
  float range = 0;               // [m] centroid
  float azimuth = 0;             // [rad] centroid
  float x = 0, y = 0;            // [m] centroid, sonar frame
  float range_extent = 0;        // [m]
  float azimuth_extent = 0;      // [rad]
  float cross_range_extent = 0;  // [m] range × azimuth_extent
  float area = 0;                // [m^2]
  float mean_intensity = 0;      // [levels] of the image that was thresholded
  int pixels = 0;
  int row0 = 0, row1 = 0, col0 = 0, col1 = 0;  // inclusive bounding box [px]
};

using Component = Blob;

struct Cluster : Blob {
  std::vector<int> members;  // indices into the component list
};

struct Candidate {
  float range = 0;               // [m]
  float azimuth = 0;             // [rad]
  float range_extent = 0;        // [m]
  float azimuth_extent = 0;      // [rad]
  float cross_range_extent = 0;  // [m]
  float area = 0;                // [m^2]
  float mean_intensity = 0;      // [levels]
  float score = 0;               // [-] 0..1
  double north = 0, east = 0;    // [m] NED
  int track_id = -1;             // -1: not associated
  bool is_tracked = false;       // the reported dock
};

// Maps an increasing axis value to a fractional index (LUT on a uniform grid; exact for
// uniformly spaced axes). Needs at least two values.
class AxisLut {
 public:
  AxisLut() = default;
  explicit AxisLut(const std::vector<float>& axis);
  // Fractional index, or -1 outside [axis.front(), axis.back()].
  float index(float v) const {
    const float g = (v - v0_) * inv_step_;
    if (!(g >= 0.0f) || g > last_) return -1.0f;
    int i = static_cast<int>(g);
    if (i >= static_cast<int>(lut_.size()) - 1) i = static_cast<int>(lut_.size()) - 2;
    const float f = g - static_cast<float>(i);
    return lut_[i] + f * (lut_[i + 1] - lut_[i]);
  }
  const std::vector<float>& axis() const { return axis_; }
  // Axis value at a fractional index (linear interpolation, clamped).
  float value(float index) const;

 private:
  std::vector<float> axis_;
  std::vector<float> lut_;
  float v0_ = 0, inv_step_ = 0, last_ = 0;
};

// Step 1: masks constant-azimuth artifacts (Fig. 10b). Near-vertical Hough lines with enough
// votes and contrast are replaced, row by row, by the median of unmasked neighbour beams.
// out may alias nothing but is reused when it has the right size and type.
void mask_constant_azimuth(const cv::Mat& img, const MaskParams& p, cv::Mat& out,
                           std::vector<MaskedLine>* lines = nullptr);
cv::Mat mask_constant_azimuth(const cv::Mat& img, const MaskParams& p = {},
                              std::vector<MaskedLine>* lines = nullptr);

// Step 2: eq. (3)-(4). Each current pixel (r, θ) is moved into the previous sonar frame with
// the navigation delta and sampled bilinearly; outside the previous image the current pixel
// is kept. Rounded to nearest.
class PolarWarp {
 public:
  PolarWarp(const std::vector<float>& azimuths, const std::vector<float>& ranges,
            const SonarMount& mount = {});
  bool matches(const std::vector<float>& azimuths, const std::vector<float>& ranges) const;
  // Rows from row_limit on (when >= 0) are copied from cur unaveraged.
  void average(const cv::Mat& prev, const Pose& prev_pose, const cv::Mat& cur,
               const Pose& cur_pose, cv::Mat& out, int row_limit = -1) const;

 private:
  AxisLut az_, rg_;
  std::vector<float> cos_az_, sin_az_;
  SonarMount mount_;
};

cv::Mat average_motion_compensated(const cv::Mat& prev, const Pose& prev_pose,
                                   const cv::Mat& cur, const Pose& cur_pose,
                                   const std::vector<float>& azimuths,
                                   const std::vector<float>& ranges,
                                   const SonarMount& mount = {});

// Step 3.
void median_blur(const cv::Mat& img, int kernel, cv::Mat& out);

// Step 4: threshold from the histogram of rows [0, max_bin): background peak (mode) plus
// k_sigma × its spread (half width at half maximum on the bright side / 1.1774).
// Pixels > threshold are objects.
int adaptive_threshold(const cv::Mat& img, int max_bin, const ThresholdParams& p = {});

// Step 5: 8-connected components of binary (non-zero), measured on intensity.
std::vector<Component> find_components(const cv::Mat& binary, const cv::Mat& intensity,
                                       const std::vector<float>& azimuths,
                                       const std::vector<float>& ranges,
                                       const ComponentParams& p = {});

// Step 6: hierarchical agglomerative clustering on centroid distance [m] (sonar frame);
// merging stops when the closest pair is farther than distance_threshold.
std::vector<Cluster> cluster(const std::vector<Component>& components, double distance_threshold,
                             Linkage linkage = Linkage::kSingle);

// Step 7: 0..1 per cluster: size match of the major extent × mean intensity / 255.
std::vector<float> match_dock(const std::vector<Cluster>& clusters, const DockSize& dock);

// Step 8: keeps the most probable dock across pings.
class DockTracker {
 public:
  explicit DockTracker(const TrackerParams& p = {});
  // Sets candidates' track_id and is_tracked (north/east must be filled). Returns the index
  // of the tracked candidate, or -1.
  int update(std::vector<Candidate>& candidates);
  int tracked_id() const { return tracked_id_; }
  void reset();

 private:
  struct Track {
    int id;
    double north, east;
    int hits, misses;
    double quality;
  };
  TrackerParams p_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  int tracked_id_ = -1;
};

struct Result {
  std::vector<Candidate> candidates;
  int tracked = -1;    // index into candidates, -1: none
  int threshold = 0;   // [levels]
  int masked_lines = 0;
  // Filled when FlsDetectorParams::debug_images.
  cv::Mat masked, averaged, blurred, binary;
};

class FlsDetector {
 public:
  // Throws std::invalid_argument naming the bad parameter.
  explicit FlsDetector(const FlsDetectorParams& p);
  Result process(const cv::Mat& img, const std::vector<float>& azimuths,
                 const std::vector<float>& ranges, const Pose& pose);
  void process(const cv::Mat& img, const std::vector<float>& azimuths,
               const std::vector<float>& ranges, const Pose& pose, Result& out);
  void reset();
  const FlsDetectorParams& params() const { return p_; }

 private:
  FlsDetectorParams p_;
  DockTracker tracker_;
  std::vector<PolarWarp> warp_;  // 0 or 1: rebuilt when the axes change
  cv::Mat masked_, prev_, averaged_, blurred_, binary_;
  Pose prev_pose_;
  bool have_prev_ = false;
  std::vector<MaskedLine> lines_;
};

}  // namespace dockline::sonar_detector
