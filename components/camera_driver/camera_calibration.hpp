#pragma once
// Camera intrinsics from an OpenCV FileStorage YAML file: plain types, no DDS.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace dockline::camera_driver {

// As sensor_msgs/CameraInfo: everything refers to the full calibrated resolution
// (no binning, no ROI); consumers apply binning and ROI themselves.
struct CameraCalibration {
  uint32_t width = 0;            // [px] calibrated image width (0: no calibration)
  uint32_t height = 0;           // [px]
  std::string distortion_model;  // "plumb_bob", "rational_polynomial" or "equidistant"
  std::vector<double> d;         // [-] distortion coefficients of the model
  std::array<double, 9> k{};     // [px] row-major intrinsic matrix
  std::array<double, 9> r{};     // [-] rectification rotation (identity if absent)
  std::array<double, 12> p{};    // [px] projection matrix ([K | 0] if absent)
  std::string file;              // absolute path it came from ("" = none)
  bool empty() const { return width == 0; }
};

// Reads `path` (relative paths resolve against the current directory). Keys:
// image_width, image_height, camera_matrix (3x3), distortion_model (default
// plumb_bob), distortion_coefficients, optional rectification_matrix (3x3) and
// projection_matrix (3x4). Matrices are `!!opencv-matrix` or ROS-style maps
// {rows, cols, data}. Throws std::runtime_error("<path>: <what is wrong>").
CameraCalibration load_calibration(const std::string& path);

}  // namespace dockline::camera_driver
