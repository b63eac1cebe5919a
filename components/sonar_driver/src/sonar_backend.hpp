#pragma once
// Where sonar pings come from. The driver asks its backend for one ping at a
// time; `sim` renders from the simulator's world, hardware backends (a network
// sonar such as an Oculus) implement the same interface.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace dockline::sonar_driver {

struct SonarSettings {
  int beams = 512, bins = 500;
  double min_range = 0.5, max_range = 60;   // [m]
  double gain_db = 0;                        // [dB]
  double fov_h = 130 * M_PI / 180, fov_v = 20 * M_PI / 180;  // [rad]
  double sound_speed = 1500;                 // [m/s]
  double frequency = 900e3;                  // [Hz]
};

struct SonarPing {
  cv::Mat image;                     // CV_8UC1, rows = bins, cols = beams (data[bin*beams + beam])
  std::vector<float> azimuths;       // [rad] per beam
  std::vector<float> ranges;         // [m] per bin
  double range_resolution = 0;       // [m]
  double beam_width = 0;             // [rad]
};

class SonarBackend {
 public:
  virtual ~SonarBackend() = default;
  virtual std::string name() const = 0;
  // Highest ping rate the settings allow (two-way travel time to max range) [Hz].
  virtual double max_ping_rate() const = 0;
  // Produces ping `n`; false when no ping is available now (not ready, no data).
  virtual bool ping(uint64_t n, SonarPing& out) = 0;
};

}  // namespace dockline::sonar_driver
