#pragma once
// The dock winch controller (paper §2.1): holds the subsurface docking component at a
// commanded depth against the platform's heave (feedback from the component's pressure
// sensor, feed-forward from the platform's heave as a HeaveEstimator sees it: from the
// pressure and the payout alone, or with a platform motion sensor), lowers and raises it, lifts a
// latched vehicle to the protected position, and keeps the safety limits. Pure C++ (no
// DDS): stepped at a fixed rate against a WinchHardware (the simulator's plant over DDS in
// SIL, the drum drive at sea).
#include <cstdint>
#include <deque>
#include <functional>
#include <utility>
#include <optional>
#include <string>
#include <vector>

#include "dockline/winch_controller/heave_estimator.hpp"

namespace dockline::winch_controller {

// Same values as WinchCommand__MODE_* (dock.idl); the component checks they agree.
enum class Mode : uint8_t { Standby = 0, Lower = 1, Raise = 2, Retrieve = 3, Stop = 4 };
const char* mode_name(Mode m);

// Same bits as WinchStatus__FAULT_* (dock.idl).
namespace fault {
constexpr uint32_t kOverDepth = 1, kOverPayout = 2, kOverload = 4, kSlack = 8, kStalePressure = 16, kKill = 32,
                   kLeak = 64;
}

// What the winch hardware reports at the loop rate (SI units; heave up positive).
struct Feedback {
  double stamp = 0;                // [s] time of the reading
  double payout = 0;               // [m] line paid out (drum encoder)
  double line_speed = 0;           // [m/s] payout rate, + = lowering
  double line_pull = 0;            // [N] load cell at the drum
  double platform_heave = 0;       // [m] platform displacement, up positive (motion sensor; NaN: none)
  double platform_heave_rate = 0;  // [m/s] its rate, up positive (motion sensor; NaN: none)
  bool latch_switch = false;       // latch contact closed
  bool magnet_on = false;          // magnet current flowing
  bool kill_switch = false;        // 433 MHz kill switch engaged
  std::vector<bool> leaks;         // per compartment, true = wet
  std::vector<std::string> leak_names;
  double battery_voltage = 0;      // [V]
  double temperature = 0;          // [degC]
};

// One sample of the docking component's pressure sensor.
struct DepthSample {
  double stamp = 0;  // [s] time of the measurement
  double depth = 0;  // [m] positive down
};

// What the controller tells the hardware.
struct Drive {
  double line_speed = 0;  // [m/s] + = pay out
  bool brake = true;
  bool magnet_on = false;
  bool beacon_on = false;
  bool leds_on = false;
  double led_intensity = 0;  // [0..1]
};

// The hardware behind the controller: the simulator's winch plant over DDS in SIL, the
// drum drive, load cell and motion sensor at sea.
class WinchHardware {
 public:
  virtual ~WinchHardware() = default;
  virtual std::optional<Feedback> feedback() = 0;   // newest reading, if any
  virtual std::optional<DepthSample> depth() = 0;   // newest component depth, if any
  virtual void drive(const Drive& d) = 0;
};

// Safety limits: every one must be configured (no code defaults), checked by validate().
struct Limits {
  double min_depth = 0;          // [m] shallowest set-point accepted
  double max_depth = 0;          // [m] deepest the component may go (set-points and measured depth)
  double min_payout = 0;         // [m] line never hauled in below this (component clear of the platform)
  double max_payout = 0;         // [m] line never paid out beyond this
  double cable_length = 0;       // [m] cable on the drum; max_payout must stay below it
  double cable_rating = 0;       // [N] safe working load of the cable
  double max_line_pull = 0;      // [N] overload limit; must be below cable_rating
  double min_line_pull = 0;      // [N] below this the line is slack
  double pressure_timeout = 0;   // [s] older depth data brakes the drum
  double feedback_timeout = 0;   // [s] older winch feedback brakes the drum
  double max_line_speed = 0;     // [m/s] drive speed limit
  double max_line_accel = 0;     // [m/s^2] drive acceleration limit
};

struct Config {
  Limits limits;  // required, no defaults
  // Tuning: defaults here are the component's defaults too.
  double kp = 4.0;               // [1/s] depth error -> line speed
  double ki = 0.2;               // [1/s^2]
  double heave_ff_gain = 1.0;    // [-] feed-forward of the platform's estimated heave rate
  double drive_lag = 0.10;       // [s] the drum drive's speed time constant (identified by a speed step): led by the feed-forward
  // The heave estimator (HeaveEstimator): sensor figures and the platform model.
  double depth_noise = 0.002;          // [m] rms of one component pressure depth
  double heave_jerk = 1.0;             // [m/s^3/sqrt(Hz)] platform model's white jerk
  double heave_rate_noise = 0.005;     // [m/s] rms of one motion-sensor heave-rate sample
  double heave_rate_bias_drift = 0.002;  // [m/s/sqrt(s)] random walk of its bias
  double heave_rate_latency = 0.02;    // [s] the motion sensor's output behind the motion
  double transit_speed = 0.3;    // [m/s] LOWER / RAISE set-point rate
  double stow_payout = 0;        // [m] RAISE to the platform: payout to stop at (required: platform geometry)
  double retrieve_payout = 0;    // [m] RETRIEVE: payout of the protected position between the floaters (required)
  double retrieve_speed = 0.2;   // [m/s] RETRIEVE hauling speed
  bool auto_retrieve = false;    // RETRIEVE on its own once a latch is confirmed in STANDBY
  double latch_confirm_s = 1.0;  // [s] latch switch closed (magnet on) this long = latched
  double slack_confirm_s = 0.2;  // [s] pull below min_line_pull this long = slack
  double overload_confirm_s = 0.05;  // [s] pull above max_line_pull this long = overload
  double min_battery_voltage = 0;    // [V] below this the health reports a low battery (required)
};

// Every configuration problem, one line each (empty: fine). Called at configure time.
std::vector<std::string> validate(const Config& c);

// Config from named values (the component's parameters, or the dock's launch file in the
// evaluation): one mapping of names to fields. A missing safety limit throws
// std::invalid_argument naming it; a missing tuning value keeps Config's default (the
// component's schema takes its defaults from Config too, so they cannot drift).
using NumberLookup = std::function<std::optional<double>(const std::string& name)>;
Config config_from(const NumberLookup& number);

struct Command {
  uint8_t mode = 0;           // Mode, unchecked (a bad value is rejected)
  double target_depth = 0;    // [m]; RAISE with 0: to the platform (stow_payout)
  bool magnet_on = false;
  bool beacon_on = false;
  bool leds_on = false;
  double led_intensity = 0;
  std::string client;
};

struct CommandResult {
  bool accepted = false;
  std::string reason;  // why it was refused
};

struct Status {
  double stamp = 0;
  Mode mode = Mode::Stop;
  double component_depth = 0;    // [m] last measured (NaN before the first sample)
  double depth_estimate = 0;     // [m] measured, carried forward with payout and heave
  double target_depth = 0;       // [m] set-point being held
  double payout = 0, line_speed = 0, line_pull = 0;
  double platform_heave = 0;     // [m] up positive: the heave estimator's (NaN before the first depth)
  bool motion_sensor = false;    // the feedback carries a platform heave rate (used by the estimator)
  double pressure_age = 0;       // [s]
  bool magnet_on = false, latched = false, beacon_on = false, leds_on = false, brake_on = true;
  double led_intensity = 0;
  bool parked = false;           // RAISE-to-platform or RETRIEVE reached its payout (brake set)
  uint32_t faults = 0;
  std::string fault_text;        // active faults, then the last refused command
  bool feedback_ok = false;
  double battery_voltage = 0;
  bool low_battery = false;
};

class WinchController {
 public:
  // Throws std::invalid_argument with every validate() problem.
  explicit WinchController(const Config& c, Mode start = Mode::Stop, double start_depth = 0);

  // A request (winch/command). Rejected commands change nothing.
  CommandResult command(const Command& c);
  // Remote set-points (runtime parameters): a new depth moves there (LOWER/RAISE) when
  // the winch is holding depth, else it is kept for the next STANDBY.
  CommandResult set_target_depth(double depth);
  CommandResult set_beacon(bool on);
  CommandResult set_magnet(bool on);  // the lifting electromagnet (remote enable, as the paper's WiFi did)
  // Checks a depth against the limits ("" when fine).
  std::string check_depth(double depth) const;

  // One control step at time `now` [s]: reads the hardware, decides, drives it.
  void tick(double now, WinchHardware& hw);
  // The same without an interface (tick calls it).
  Drive step(double now, const std::optional<Feedback>& fb, const std::optional<DepthSample>& depth);

  const Status& status() const { return st_; }
  const Config& config() const { return cfg_; }
  // What happened since the last call (mode changes, faults raised and cleared), for the log.
  std::vector<std::string> take_events();

 private:
  struct Hist {
    double t, payout;
  };
  // What one step works from.
  struct Inputs {
    const Feedback* fresh = nullptr;   // the feedback if within feedback_timeout
    const Feedback* newest = nullptr;  // the newest, fresh or not (for the texts)
    double pressure_age = 0;           // [s]
    bool stale = true;                 // pressure older than pressure_timeout
    double depth = 0;                  // [m] component depth now: heave estimate + payout
  };
  // The steps of step(), in order.
  double loop_dt(double now);
  Inputs read_inputs(double now, double dt, const std::optional<Feedback>& fb, const std::optional<DepthSample>& depth);
  bool take_feedback(const std::optional<Feedback>& fb);  // true: a new reading
  double payout_at(double t) const;
  uint32_t check_faults(double now, const Inputs& in);
  void check_kill_switch(const Feedback& fb);
  void confirm_load(double now, const Feedback& fb);   // overload and slack
  void confirm_latch(double now, const Feedback& fb);
  void auto_retrieve();
  double depth_hold_speed(double dt, const Inputs& in);
  double park_speed(const Inputs& in, bool& brake);    // sets brake once parked
  void limit_speed(double v, uint32_t faults, const Inputs& in, double dt);  // -> v_cmd_
  void report_fault_changes(uint32_t faults, const Inputs& in);
  Drive drive_outputs(bool brake) const;
  void update_status(double now, const Inputs& in, uint32_t faults, const Drive& d);
  void estimate(double now, double dt, const Feedback* new_fb, bool new_depth, bool stale);
  void enter(Mode m);
  std::string describe_faults(uint32_t f, const Feedback* fb, double d_est) const;
  void event(std::string e) { events_.push_back(std::move(e)); }
  bool holding_depth() const;

  Config cfg_;
  Status st_;
  // Command state.
  Mode mode_ = Mode::Stop;
  double target_ = 0;         // [m] commanded depth
  double ref_ = 0;            // [m] moving set-point (ramps in LOWER/RAISE)
  double park_payout_ = 0;    // [m] payout goal of RAISE-to-platform / RETRIEVE
  bool parked_ = false;
  bool magnet_ = false, beacon_ = false, leds_ = false;
  double led_intensity_ = 0;
  bool killed_ = false;       // latched by the kill switch until the next accepted command after release
  std::string rejected_;      // last refusal, shown in fault_text until the next accepted command
  // Loop state.
  double last_t_ = -1;
  double v_cmd_ = 0;          // [m/s] commanded speed (rate limited)
  double integ_ = 0;          // [m s] integral of the depth error
  HeaveEstimator heave_;      // platform depth from pressure minus payout (and the motion sensor)
  double last_fb_stamp_ = -1;
  std::deque<Hist> hist_;     // recent (time, payout) to align late depth samples
  std::optional<DepthSample> depth_;
  double slack_since_ = -1, overload_since_ = -1, latch_since_ = -1;
  bool overload_ = false, slack_ = false;
  bool last_kill_switch_ = false;
  uint32_t last_faults_ = 0;
  std::vector<std::string> events_;
};

}  // namespace dockline::winch_controller
