#include "camera_calibration.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dockline::camera_driver {

namespace {

// A matrix node: `!!opencv-matrix` and ROS-style maps both have rows, cols and data.
std::vector<double> read_matrix(const cv::FileNode& n, const std::string& key, int rows, int cols) {
  if (!n.isMap() || n["rows"].empty() || n["cols"].empty() || !n["data"].isSeq())
    throw std::runtime_error(key + ": expected a matrix {rows, cols, data}");
  const int r = static_cast<int>(n["rows"]), c = static_cast<int>(n["cols"]);
  std::vector<double> v;
  for (const auto& e : n["data"]) v.push_back(static_cast<double>(e));
  if (static_cast<int>(v.size()) != r * c)
    throw std::runtime_error(key + ": " + std::to_string(v.size()) + " values for " + std::to_string(r) + "x" +
                             std::to_string(c));
  if (rows > 0 && (r != rows || c != cols))
    throw std::runtime_error(key + ": expected " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                             std::to_string(r) + "x" + std::to_string(c));
  return v;
}

}  // namespace

CameraCalibration load_calibration(const std::string& path) {
  const std::string abs = std::filesystem::absolute(path).lexically_normal().string();
  auto fail = [&](const std::string& what) { return std::runtime_error(abs + ": " + what); };
  if (!std::filesystem::is_regular_file(abs)) throw fail("calibration file not found");
  std::ifstream in(abs);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw fail("cannot be read");
  // OpenCV insists on its "%YAML:1.0" line; ROS's calibration files have none.
  std::string yaml = text.str();
  if (!yaml.starts_with("%YAML")) yaml = "%YAML:1.0\n" + yaml;
  cv::FileStorage fs;
  try {
    fs.open(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw fail(std::string("not a valid YAML file: ") + e.err);
  }
  if (!fs.isOpened()) throw fail("not a valid YAML file");
  CameraCalibration c;
  c.file = abs;
  try {
    const auto w = fs["image_width"], h = fs["image_height"];
    if (!w.isInt() || !h.isInt() || static_cast<int>(w) <= 0 || static_cast<int>(h) <= 0)
      throw std::runtime_error("image_width and image_height must be positive integers");
    c.width = static_cast<uint32_t>(static_cast<int>(w));
    c.height = static_cast<uint32_t>(static_cast<int>(h));

    auto k = read_matrix(fs["camera_matrix"], "camera_matrix", 3, 3);
    std::copy(k.begin(), k.end(), c.k.begin());
    if (!(c.k[0] > 0 && c.k[4] > 0)) throw std::runtime_error("camera_matrix: fx and fy must be positive");

    c.distortion_model =
        fs["distortion_model"].empty() ? "plumb_bob" : static_cast<std::string>(fs["distortion_model"]);
    if (!fs["distortion_coefficients"].empty())
      c.d = read_matrix(fs["distortion_coefficients"], "distortion_coefficients", 0, 0);
    const std::size_t n = c.d.size();
    if (c.distortion_model == "plumb_bob") {
      if (n != 0 && n != 4 && n != 5)
        throw std::runtime_error("plumb_bob needs 5 distortion coefficients, got " + std::to_string(n));
      c.d.resize(5, 0.0);  // k1 k2 t1 t2 [k3]
    } else if (c.distortion_model == "rational_polynomial") {
      if (n != 8)
        throw std::runtime_error("rational_polynomial needs 8 distortion coefficients, got " + std::to_string(n));
    } else if (c.distortion_model == "equidistant") {
      if (n != 4) throw std::runtime_error("equidistant needs 4 distortion coefficients, got " + std::to_string(n));
    } else {
      throw std::runtime_error("distortion_model '" + c.distortion_model +
                               "' is not plumb_bob, rational_polynomial or equidistant");
    }

    if (!fs["rectification_matrix"].empty()) {
      auto r = read_matrix(fs["rectification_matrix"], "rectification_matrix", 3, 3);
      std::copy(r.begin(), r.end(), c.r.begin());
    } else {
      c.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    }
    if (!fs["projection_matrix"].empty()) {
      auto p = read_matrix(fs["projection_matrix"], "projection_matrix", 3, 4);
      std::copy(p.begin(), p.end(), c.p.begin());
    } else {
      c.p = {c.k[0], c.k[1], c.k[2], 0, c.k[3], c.k[4], c.k[5], 0, c.k[6], c.k[7], c.k[8], 0};
    }
  } catch (const cv::Exception& e) {
    throw fail(e.err);
  } catch (const std::runtime_error& e) {
    throw fail(e.what());
  }
  return c;
}

}  // namespace dockline::camera_driver
