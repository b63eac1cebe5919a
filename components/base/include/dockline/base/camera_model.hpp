#pragma once
// The camera model (paper §3.2 eq. 5-6) with OpenCV's plumb_bob distortion, used alike by
// the camera detector and fusion; the simulator's calibration converts to it
// (sim::CameraIntrinsics::pinhole), while its renderer keeps its own OpenCV-form projection. Coordinates follow OpenCV and
// sensor_msgs/CameraInfo: pixel centres at integers, optical frame x right, y down,
// z forward. A calibration refers to the full sensor; for_image() gives the model of an
// image taken with a hardware ROI and binning.
#include <array>

#include <Eigen/Core>

namespace dockline {

struct CameraAngles {
  double azimuth{0.0};    // theta_c [rad], positive towards +x_c (image right)
  double elevation{0.0};  // phi_c [rad], positive towards +y_c (image down)
};

struct PinholeCamera {
  double fx{1.0}, fy{1.0};           // [px] focal lengths
  double cx{0.0}, cy{0.0};           // [px] principal point
  std::array<double, 5> dist{};      // plumb_bob k1 k2 p1 p2 k3 (all 0: none)
  int width{0}, height{0};           // [px] image size (0: unknown)

  // From a row-major 3x3 camera matrix and up to 5 plumb_bob coefficients.
  static PinholeCamera from_k(const double* k9, const double* d, int nd, int width, int height);
  bool distorted() const;

  // Normalised image coordinates (x/z, y/z) <-> distorted normalised coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // Inverse of distort() by fixed-point iteration (as cv::undistortPoints).
  Eigen::Vector2d undistort_normalized(const Eigen::Vector2d& xd) const;

  // eq. (5) with distortion; false if the point is not in front of the camera.
  bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d& px) const;
  // The ray through pixel (u, v), distortion removed, scaled so that z = 1.
  Eigen::Vector3d ray(double u, double v) const;
  // The undistorted pinhole pixel of (u, v): K applied to ray(u, v).
  Eigen::Vector2d undistort_pixel(double u, double v) const;
  // eq. (6) on the undistorted ray: azimuth atan(x/z), elevation atan(y/z).
  CameraAngles angles(double u, double v) const;
  // Inverse of eq. (6) with distortion: the pixel of the ray at (azimuth, elevation).
  Eigen::Vector2d pixel(const CameraAngles& a) const;

  // The model of an image whose pixel (u, v) is sensor pixel (x0 + u*bx, y0 + v*by)
  // (hardware ROI at x0, y0 of size w x h on the sensor, then binning bx x by; as
  // dockline's Image message and sensor_msgs/CameraInfo's roi and binning describe).
  PinholeCamera for_image(int x0, int y0, int w, int h, int bx, int by) const;
};

// Where an image lies on the sensor (hardware ROI and binning), to move pixel
// coordinates between the image and the full calibrated sensor.
struct ImageWindow {
  int x0{0}, y0{0};  // [px] ROI origin on the sensor
  int bx{1}, by{1};  // binning
  Eigen::Vector2d to_sensor(double u, double v) const {
    return {x0 + u * bx + 0.5 * (bx - 1), y0 + v * by + 0.5 * (by - 1)};
  }
  Eigen::Vector2d to_image(double xs, double ys) const {
    return {(xs - x0 - 0.5 * (bx - 1)) / bx, (ys - y0 - 0.5 * (by - 1)) / by};
  }
};

}  // namespace dockline
