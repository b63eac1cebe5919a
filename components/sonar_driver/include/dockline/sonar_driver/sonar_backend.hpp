#pragma once
// Where sonar pings come from. The driver asks its backend for one ping at a time.
// Backends register by name (SonarBackends::add, usually from a static initialiser in
// their plugin library): the simulator registers `sim` (components/sim), a network
// sonar such as an Oculus registers its own. No DDS here: a backend that needs the
// runtime (the simulator's, which follows the ground truth) gets the Context.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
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
  // rows = bins, cols = beams (data[bin*beams + beam]); CV_8UC1, CV_16UC1 or CV_32SC1
  // (unsigned 32-bit samples), published as SonarImage DTYPE_UINT8/16/32.
  cv::Mat image;
  std::vector<float> azimuths;       // [rad] per beam (a real sonar's own table: not equally spaced)
  std::vector<float> ranges;         // [m] per bin
  double range_resolution = 0;       // [m]
  double beam_width = 0;             // [rad]
  // What a real sonar reports of itself; unset: the driver's settings and clock.
  int64_t stamp_ns = -1;             // [ns] component clock when the ping was received
  std::optional<uint64_t> ping_id;   // the sonar's own ping counter
  std::optional<SonarSettings> actual;  // range, gain, frequency, sound speed it pinged with
};

// How a backend is doing; the driver's state follows it (Waiting: CONFIGURING before the
// first ping, Failed: ERROR with the reason).
struct SonarHealth {
  enum State { Ok, Waiting, Failed } state = Ok;
  std::string reason;
};

class SonarBackend {
 public:
  virtual ~SonarBackend() = default;
  virtual std::string name() const = 0;
  // True for a real sonar, false for a simulated one (SonarImage.source).
  virtual bool live() const = 0;
  // Highest ping rate the settings allow (two-way travel time to max range) [Hz].
  virtual double max_ping_rate() const = 0;
  // Produces ping `n` for the component clock's time t_ns; false when no ping is
  // available now (not ready, no data). A live backend returns the newest ping received
  // since the last call; in lockstep it may block (wall time) until the sonar has
  // answered for t_ns.
  virtual bool ping(uint64_t n, int64_t t_ns, SonarPing& out) = 0;
  virtual SonarHealth health() const { return {}; }
  // Pings dropped by the backend (malformed, or superseded before the driver took them).
  virtual uint64_t dropped() const { return 0; }
  // A ping rate change at run time (already checked against max_ping_rate).
  virtual void set_ping_rate(double /*hz*/) {}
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
