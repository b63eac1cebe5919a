#pragma once
// Simulated forward-looking camera (Allied Vision Manta G-917, 3384 x 2710, 8 bit) for the
// SIL world: pinhole projection with plumb_bob distortion (paper §3.2 eq. 5) and a fast
// renderer of what the camera sees of the docking station (§2.1): the water background lit
// by daylight from the surface, the clear LED-lit enclosure, the four backlit ArUco markers,
// the LED glow, the white buoy, the platform floaters and sun glints near the surface, all
// fading into the water colour with distance (turbidity), then exposure, gain and noise.
//
// Brightness model, in "relative radiance" (1.0 = 255 DN at exposure 10 ms, gain 0 dB; with
// auto exposure the exposure scales so that the horizontal water reads ae_target):
//   daylight E = ambient at the camera, exp(-Kd·Δdepth) elsewhere (Kd = 0.25·c + 0.02);
//   water seen along a ray with up-component s: E·(0.8 + 0.7·s/(1 + c/2)), brighter up, the
//   surface itself (Snell's window 3·E, outside it 1.2·E) weighted by
//   exp(-c·depth/s), plus the veil 0.6·backscatter;
//   an object at distance d: L·t + water·(1 - t), t = exp(-c·d)  (contrast falls to the
//   water colour), blurred by forward scattering of σ = forward_scatter·c·d [rad].
//   Guiding LEDs light the enclosure at 1.4·led_intensity (saturates: the "LED blob") and
//   the marker plates at 0.6·led_intensity + 0.8·daylight; their halo of scattered light
//   widens with c·d and outlives the direct image in turbid water. Sun glints peak at
//   6·ambient. LEDs and glints share one cyan-green hue; the buoy's top reflects 3.5·daylight.
#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "dockline/base/camera_model.hpp"
#include "dockline/base/dock_geometry.hpp"

namespace dockline::sim {

struct CameraIntrinsics {
  int width = 3384;   // [px]
  int height = 2710;  // [px]
  cv::Matx33d K{1630, 0, 1691.5, 0, 1630, 1354.5, 0, 0, 1};
  std::vector<double> dist{0, 0, 0, 0, 0};  // OpenCV plumb_bob (k1 k2 p1 p2 k3)

  // Reads an OpenCV FileStorage calibration YAML (the ROS camera_calibration / OpenCV
  // layout: image_width, image_height, camera_matrix {rows, cols, data},
  // distortion_model (plumb_bob), distortion_coefficients {rows, cols, data}).
  // Throws std::runtime_error "file: key: what" on a missing or bad key.
  static CameraIntrinsics load(const std::string& path);
  // The same calibration as the vehicle's camera model (base/camera_model.hpp).
  PinholeCamera pinhole() const { return PinholeCamera::from_k(K.val, dist.data(), int(dist.size()), width, height); }
};

struct CameraEnv {
  double attenuation = 0.1;         // beam attenuation coefficient c [1/m] (clear 0.05-0.2, turbid 0.5-2)
  double backscatter = 0.0;         // veiling light from turbidity [0..1] (adds 0.6·this to the water)
  double forward_scatter = 0.0015;  // blur per optical depth [rad]: σ = forward_scatter·c·d
  double ambient = 0.3;             // daylight level at the camera [0..1] (0 = night)
  int sun_glints = 0;               // bright surface glints that look like the LEDs (paper Fig. 12b)
  double led_intensity = 1.0;       // guiding LEDs and marker backlight [0..1+]
  double halo = 1.0;                // strength of the LEDs' scattered halo [-] (1: the reference below)
  double noise = 2.0;               // sensor noise sigma at 0 dB gain [DN]
  double exposure_s = 0.01;         // [s] (image brightness scales with exposure_s / 0.01)
  // Auto exposure (the camera's ExposureAuto): exposure set so that the water seen
  // horizontally lands at ae_target (relative units, 0.35 = 89 DN); exposure_s is then
  // the result, clamped to [ae_min_s, ae_max_s]. Off: exposure_s as given.
  bool auto_exposure = false;
  double ae_target = 0.35;
  double ae_min_s = 0.0005, ae_max_s = 0.05;
  double gain_db = 0.0;             // [dB] (scales brightness and noise)
};

struct CameraScene {
  // Pose of the docking-component frame (dock_geometry.hpp) in the camera optical frame
  // (x right, y down, z forward) [m]: p_cam = T_cam_comp * p_comp.
  Eigen::Isometry3d T_cam_comp = Eigen::Isometry3d::Identity();
  Eigen::Vector3d up_cam{0, -1, 0};  // unit "up" (towards the surface) in the camera frame
  double camera_depth = 3.0;         // [m] depth of the camera below the surface
  // Centres of the platform floaters in the camera frame [m] (optional) and the direction
  // of their axes (platform x) in the camera frame; zero = horizontal, across the view.
  std::vector<Eigen::Vector3d> floaters;
  Eigen::Vector3d floater_axis_cam = Eigen::Vector3d::Zero();
  double floater_albedo = 0.5;  // ABS floaters: 0 black .. 1 white
  CameraEnv env;
};

class CameraModel {
 public:
  CameraModel(const CameraIntrinsics& in, const DockGeometry& geom, uint64_t seed);
  ~CameraModel();

  const CameraIntrinsics& intrinsics() const { return in_; }
  const DockGeometry& geometry() const { return geom_; }

  // Projects a point of the camera frame (eq. 5 with plumb_bob distortion) to a pixel
  // (OpenCV convention: pixel centres at integers); false if it is not in front of the camera.
  bool project(const Eigen::Vector3d& p_cam, cv::Point2d& px) const;

  // The 4 projected corners of marker m (0..3) in ArUco order (top-left, top-right,
  // bottom-right, bottom-left), or empty if it faces away or a corner is off the image.
  std::vector<cv::Point2d> marker_corners(const CameraScene& s, int m) const;

  // Renders frame `frame` of the scene into out (reused when it already has the size):
  // CV_8UC1 mono8, or with bayer = true an RGGB mosaic (ROS bayer_rggb8; debayer with
  // cv::COLOR_BayerBG2BGR) of a colour rendering. Deterministic for (seed, frame).
  void render(const CameraScene& s, uint64_t frame, cv::Mat& out, bool bayer = false) const;

 private:
  struct NoiseTiles;
  std::shared_ptr<const NoiseTiles> noise_tiles(double sigma) const;

  // The steps of render() (types in camera_model.cpp): the water, then the objects far
  // to near, then the sensor noise.
  struct Optics;    // the frame's light, exposure and heading
  struct Canvas;    // the frame and the drawing primitives
  struct DrawList;  // objects by distance
  void draw_water(const Optics& op, cv::Mat& out, bool bayer) const;
  void queue_sun_glints(uint64_t frame, const Optics& op, Canvas& canvas, DrawList& objects) const;
  void queue_floaters(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const;
  void queue_buoy(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const;
  void draw_buoy(const Eigen::Vector3d& b, const Optics& op, Canvas& canvas) const;
  void queue_component(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const;
  void draw_component(const CameraScene& s, const Optics& op, Canvas& canvas) const;
  void draw_marker(const CameraScene& s, int m, double daylight, const Optics& op, Canvas& canvas) const;
  void queue_led_halo(const CameraScene& s, const Optics& op, Canvas& canvas, DrawList& objects) const;
  void add_sensor_noise(const Optics& op, uint64_t frame, cv::Mat& out) const;

  CameraIntrinsics in_;
  DockGeometry geom_;
  uint64_t seed_;
  double r2_max_;                       // radial distortion held constant beyond this (no fold-back)
  int lo_w_, lo_h_;                     // background grid (1/8 resolution)
  cv::Mat lo_rays_;                     // CV_32FC3 unit rays of the background grid's pixel centres
  std::vector<cv::Mat> marker_tex_[4];  // per marker: plate+pattern mip levels (CV_8UC1)
  std::vector<cv::Mat> plate_alpha_;    // matching all-255 levels (coverage)
  mutable std::mutex noise_mutex_;
  mutable std::shared_ptr<const NoiseTiles> noise_;
};

}  // namespace dockline::sim
