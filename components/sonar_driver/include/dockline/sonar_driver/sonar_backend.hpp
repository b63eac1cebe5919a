#pragma once
// Where sonar pings come from. The driver asks its backend for one ping at a time.
// Backends register by name (SonarBackends::add, usually from a static initialiser in
// their plugin library): the simulator registers `sim` (components/sim), a network
// sonar such as an Oculus registers its own. No DDS here: a backend that needs the
// runtime (the simulator's, which follows the ground truth) gets the Context.
#include <cstdint>
#include <functional>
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
  // True for a real sonar, false for a simulated one (SonarImage.source).
  virtual bool live() const = 0;
  // Highest ping rate the settings allow (two-way travel time to max range) [Hz].
  virtual double max_ping_rate() const = 0;
  // Produces ping `n`; false when no ping is available now (not ready, no data).
  virtual bool ping(uint64_t n, SonarPing& out) = 0;
};

}  // namespace dockline::sonar_driver

namespace dockline {
class Context;
class ParamSchema;
}  // namespace dockline

namespace dockline::sonar_driver {

struct SonarBackendInfo {
  std::string name;         // the driver's `backend` parameter
  std::string description;
  // Declares the backend's own parameters, named "<name>.<key>" (e.g. sim.scenario).
  std::function<void(ParamSchema&)> declare;
  // Opens the backend; throws Error (naming the parameter) when it cannot. It may
  // complete the settings with what it knows (e.g. the sound speed of its water).
  std::function<std::unique_ptr<SonarBackend>(Context&, SonarSettings&)> create;
};

// The backends known to this process (a shared library, so that every plugin sees one).
class SonarBackends {
 public:
  static bool add(SonarBackendInfo info);
  static const SonarBackendInfo* find(const std::string& name);
  static std::vector<std::string> names();
  static void declare_all(ParamSchema& s);
};

}  // namespace dockline::sonar_driver
