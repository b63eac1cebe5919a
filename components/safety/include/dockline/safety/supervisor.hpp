#pragma once
// The vehicle's safety supervisor (after COLA2's cola2_safety): rules that watch the whole
// vehicle and a recovery level that only an operator's RESET lowers. Pure C++ (no DDS):
// the component (safety_component.cpp) feeds it what arrives and acts on the level.
//
// Two clocks, on purpose. Navigation, depth, altitude, leak and mission rules use the
// component's clock (simulated time in SIL, so a lockstep run decides them
// deterministically). Component heartbeats come from each process's own thread at 1 Hz of
// wall time whatever the clock (core's HeartbeatService), so their silence is measured on
// the wall clock.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace dockline::safety {

// Recovery levels, mildest first (the values of SafetyStatus__LEVEL_*).
enum class Level : uint8_t {
  Ok = 0,
  Informative = 1,      // logged and reported, nothing done
  AbortMission = 2,     // guidance aborts: it holds its safe position clear of the dock
  AbortAndSurface = 3,  // abort, and the supervisor steers up to the surface at the current north/east (needs navigation)
  EmergencySurface = 4, // abort, and the supervisor asks for an upward body velocity (needs no navigation)
  StopThrusters = 5,    // abort, and every thruster axis is released: the positively buoyant vehicle rises
};
inline constexpr int kLevelCount = 6;
const char* level_name(Level l);
std::optional<Level> parse_level(const std::string& s);  // "abort_and_surface" etc.

// The rules, in the order of SafetyStatus_.active. Each has a level (configurable).
enum class Rule : uint8_t {
  Navigation,      // nav/state older than nav_timeout, or NAV_VALID clear
  DepthSensor,     // nav/pressure older than depth_timeout, or DEPTH_VALID clear
  Dvl,             // DVL_VALID clear for longer than dvl_timeout
  AltitudeSensor,  // ALTITUDE_VALID clear for longer than altitude_timeout
  MaxDepth,        // depth beyond max_depth
  MinAltitude,     // altitude below min_altitude
  MissionTimeout,  // a mission running for longer than mission_timeout
  WaterLeak,       // a leak sensor reports water
  LeakSensor,      // the leak sensors silent for longer than leak_timeout
  Component,       // a watched component silent, stuck in one callback, or in ERROR (level per component)
};
inline constexpr int kRuleCount = 10;
const char* rule_name(Rule r);

struct Config {
  double nav_timeout = 2.0;        // [s] component clock
  double depth_timeout = 2.0;      // [s]
  double dvl_timeout = 10.0;       // [s]
  double altitude_timeout = 10.0;  // [s]
  double max_depth = 10.0;         // [m]
  double min_altitude = 0.5;       // [m]
  double mission_timeout = 900.0;  // [s]
  double leak_timeout = 5.0;       // [s]
  double heartbeat_timeout = 5.0;  // [s] wall clock: five missed 1 Hz heartbeats (a respawn takes 1-2 s)
  double error_timeout = 5.0;      // [s] wall clock: in ERROR this long
  double busy_timeout = 5.0;       // [s] wall clock: one callback running this long (stuck; its heartbeat's busy_s)
  double startup_grace = 60.0;     // [s] wall clock: a watched component never heard of is missing after this
  double surface_depth = 0.3;      // [m] shallower than this: surfaced
  std::array<Level, kRuleCount> level{Level::EmergencySurface, Level::EmergencySurface, Level::AbortAndSurface,
                                      Level::Informative,      Level::AbortAndSurface,  Level::AbortAndSurface,
                                      Level::AbortAndSurface,  Level::EmergencySurface, Level::Informative,
                                      Level::Informative};
  // Watched components (fully qualified names) and the level of their silence or error.
  std::map<std::string, Level> components;
};

struct Finding {
  Rule rule;
  Level level;
  std::string detail;  // e.g. "nav/state 2.4 s old (limit 2.0 s)"
};

struct Status {
  Level level = Level::Ok;         // in force: the highest since the last reset
  Level active_level = Level::Ok;  // the highest of the rules active now
  std::vector<Finding> active;     // the rules active now
  std::string reason;              // the finding that raised `level` to what it is
  bool surfaced = false;           // believed at the surface (pressure depth)
  double depth = 0;                // [m] the newest depth believed (NaN: none)
};

class Supervisor {
 public:
  explicit Supervisor(Config c, double wall_start);

  // Inputs (t: component clock [s]; wall: steady clock [s]).
  void on_nav(double t, double depth, double altitude, uint32_t status_bits);
  void on_pressure(double t, double depth);
  void on_leaks(double t, const std::vector<std::pair<std::string, bool>>& sensors);
  void on_mission(double t, bool running, double elapsed);
  // busy_s: how long the component's running callback had run when it beat (0: idle).
  void on_heartbeat(double wall, const std::string& node, bool error, const std::string& reason, double busy_s = 0);

  // New limits and levels; what was heard and the level in force stay.
  void configure(Config c) { cfg_ = std::move(c); }
  // Evaluates every rule now; raises the latched level.
  const Status& evaluate(double t, double wall);
  // An operator's RESET: the level falls to what the rules find now.
  void reset(double t, double wall);

  const Status& status() const { return st_; }
  const Config& config() const { return cfg_; }

 private:
  Config cfg_;
  double wall_start_;
  std::optional<double> nav_t_, press_t_, leak_t_;
  double nav_depth_ = 0, nav_altitude_ = 0, press_depth_ = 0;
  uint32_t nav_bits_ = 0;
  std::optional<double> dvl_bad_since_, alt_bad_since_;
  bool mission_running_ = false;
  double mission_elapsed_ = 0;
  std::vector<std::string> wet_;
  struct Heard {
    double wall = 0;
    bool error = false;
    double error_since = 0;
    double busy_s = 0;
    std::string reason;
  };
  std::map<std::string, Heard> heard_;
  Status st_;
};

}  // namespace dockline::safety
