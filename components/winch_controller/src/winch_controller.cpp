#include "dockline/winch_controller/winch_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace dockline::winch_controller {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(const char* f, double a) {
  char b[128];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
std::string fmt(const char* f, double a, double c) {
  char b[192];
  std::snprintf(b, sizeof b, f, a, c);
  return b;
}

// Fastest speed towards a limit `room` metres away that the drive can still stop from.
double stop_speed(double room, double accel) { return std::sqrt(2.0 * accel * std::max(0.0, room)); }

HeaveEstimatorConfig estimator_config(const Config& c) {
  HeaveEstimatorConfig e;
  e.depth_noise = c.depth_noise;
  e.jerk = c.heave_jerk;
  e.rate_noise = c.heave_rate_noise;
  e.bias_drift = c.heave_rate_bias_drift;
  return e;
}

}  // namespace

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::Standby: return "STANDBY";
    case Mode::Lower: return "LOWER";
    case Mode::Raise: return "RAISE";
    case Mode::Retrieve: return "RETRIEVE";
    case Mode::Stop: return "STOP";
  }
  return "?";
}

std::vector<std::string> validate(const Config& c) {
  std::vector<std::string> e;
  const Limits& l = c.limits;
  auto positive = [&](const char* name, double v) {
    if (!std::isfinite(v) || v <= 0) e.push_back(std::string(name) + ": must be set and > 0 (got " + fmt("%g", v) + ")");
  };
  positive("max_depth", l.max_depth);
  positive("min_payout", l.min_payout);
  positive("max_payout", l.max_payout);
  positive("cable_length", l.cable_length);
  positive("cable_rating", l.cable_rating);
  positive("max_line_pull", l.max_line_pull);
  positive("pressure_timeout", l.pressure_timeout);
  positive("feedback_timeout", l.feedback_timeout);
  positive("max_line_speed", l.max_line_speed);
  positive("max_line_accel", l.max_line_accel);
  if (!std::isfinite(l.min_depth) || l.min_depth < 0) e.push_back("min_depth: must be set and >= 0");
  if (!std::isfinite(l.min_line_pull) || l.min_line_pull < 0) e.push_back("min_line_pull: must be set and >= 0");
  if (l.min_depth >= l.max_depth)
    e.push_back(fmt("min_depth %.3f m must be shallower than max_depth %.3f m", l.min_depth, l.max_depth));
  if (l.min_payout >= l.max_payout)
    e.push_back(fmt("min_payout %.3f m must be below max_payout %.3f m", l.min_payout, l.max_payout));
  if (l.max_payout > l.cable_length)
    e.push_back(fmt("max_payout %.3f m is more than the cable_length %.3f m on the drum", l.max_payout, l.cable_length));
  if (l.max_line_pull >= l.cable_rating)
    e.push_back(fmt("max_line_pull %.1f N must be below the cable_rating %.1f N", l.max_line_pull, l.cable_rating));
  if (l.min_line_pull >= l.max_line_pull)
    e.push_back(fmt("min_line_pull %.1f N (slack) must be below max_line_pull %.1f N", l.min_line_pull, l.max_line_pull));
  if (l.max_depth > l.max_payout + 1e-9)
    e.push_back(fmt("max_depth %.3f m cannot be reached with max_payout %.3f m", l.max_depth, l.max_payout));
  if (!(c.kp > 0) || !(c.ki >= 0) || !(c.heave_ff_gain >= 0)) e.push_back("gains: kp > 0, ki >= 0, heave_ff_gain >= 0");
  auto in_range = [&](const char* name, double v, double lo, double hi, const char* unit) {
    if (!std::isfinite(v) || v < lo || v > hi)
      e.push_back(std::string(name) + ": " + fmt("%g", v) + " " + unit + " is outside " + fmt("%g", lo) + " .. " +
                  fmt("%g", hi) + " " + unit);
  };
  in_range("drive_lag", c.drive_lag, 0, 1, "s");
  in_range("depth_noise", c.depth_noise, 1e-5, 0.5, "m");
  in_range("heave_jerk", c.heave_jerk, 1e-3, 100, "m/s^3/sqrt(Hz)");
  in_range("heave_rate_noise", c.heave_rate_noise, 1e-5, 1, "m/s");
  in_range("heave_rate_bias_drift", c.heave_rate_bias_drift, 0, 1, "m/s/sqrt(s)");
  in_range("heave_rate_latency", c.heave_rate_latency, 0, 0.5, "s");
  if (!(c.transit_speed > 0) || c.transit_speed > l.max_line_speed)
    e.push_back(fmt("transit_speed %.3f m/s must be > 0 and at most max_line_speed %.3f m/s", c.transit_speed,
                    l.max_line_speed));
  if (!(c.retrieve_speed > 0) || c.retrieve_speed > l.max_line_speed)
    e.push_back(fmt("retrieve_speed %.3f m/s must be > 0 and at most max_line_speed %.3f m/s", c.retrieve_speed,
                    l.max_line_speed));
  if (c.stow_payout < l.min_payout || c.stow_payout > l.max_payout)
    e.push_back(fmt("stow_payout %.3f m must lie within min_payout %.3f m .. max_payout", c.stow_payout, l.min_payout));
  if (c.retrieve_payout < l.min_payout || c.retrieve_payout > l.max_payout)
    e.push_back(fmt("retrieve_payout %.3f m must lie within min_payout %.3f m .. max_payout", c.retrieve_payout,
                    l.min_payout));
  if (c.latch_confirm_s < 0 || c.slack_confirm_s < 0 || c.overload_confirm_s < 0)
    e.push_back("confirmation times must be >= 0");
  return e;
}

Config config_from(const NumberLookup& number) {
  Config c;
  Limits& l = c.limits;
  auto req = [&](const char* name, double& field) {
    auto v = number(name);
    if (!v) throw std::invalid_argument(std::string("safety parameter '") + name + "' is not set");
    field = *v;
  };
  auto opt = [&](const char* name, double& field) {
    if (auto v = number(name)) field = *v;
  };
  req("min_depth", l.min_depth);
  req("max_depth", l.max_depth);
  req("min_payout", l.min_payout);
  req("max_payout", l.max_payout);
  req("cable_length", l.cable_length);
  req("cable_rating", l.cable_rating);
  req("max_line_pull", l.max_line_pull);
  req("min_line_pull", l.min_line_pull);
  req("pressure_timeout", l.pressure_timeout);
  req("feedback_timeout", l.feedback_timeout);
  req("max_line_speed", l.max_line_speed);
  req("max_line_accel", l.max_line_accel);
  req("min_battery_voltage", c.min_battery_voltage);
  req("stow_payout", c.stow_payout);
  req("retrieve_payout", c.retrieve_payout);
  opt("kp", c.kp);
  opt("ki", c.ki);
  opt("heave_ff_gain", c.heave_ff_gain);
  opt("drive_lag", c.drive_lag);
  opt("depth_noise", c.depth_noise);
  opt("heave_jerk", c.heave_jerk);
  opt("heave_rate_noise", c.heave_rate_noise);
  opt("heave_rate_bias_drift", c.heave_rate_bias_drift);
  opt("heave_rate_latency", c.heave_rate_latency);
  opt("transit_speed", c.transit_speed);
  opt("retrieve_speed", c.retrieve_speed);
  opt("latch_confirm_s", c.latch_confirm_s);
  opt("slack_confirm_s", c.slack_confirm_s);
  opt("overload_confirm_s", c.overload_confirm_s);
  if (auto v = number("auto_retrieve")) c.auto_retrieve = *v != 0;
  return c;
}

WinchController::WinchController(const Config& c, Mode start, double start_depth)
    : cfg_(c), heave_(estimator_config(c)) {
  auto errs = validate(c);
  if (!errs.empty()) {
    std::string all = "winch controller configuration:";
    for (auto& s : errs) all += "\n  " + s;
    throw std::invalid_argument(all);
  }
  st_.component_depth = st_.depth_estimate = st_.platform_heave = kNaN;
  target_ = ref_ = start_depth;
  if (start != Mode::Stop) {
    if (auto why = check_depth(start_depth); !why.empty()) throw std::invalid_argument("start depth: " + why);
    if (start != Mode::Standby) throw std::invalid_argument("the winch starts in STOP or STANDBY only");
  }
  mode_ = start;
  st_.mode = start;
  st_.target_depth = target_;
}

std::vector<std::string> WinchController::take_events() { return std::exchange(events_, {}); }

std::string WinchController::check_depth(double d) const {
  const Limits& l = cfg_.limits;
  if (!std::isfinite(d)) return "target depth is not a number";
  if (d < l.min_depth) return fmt("target depth %.2f m is shallower than min_depth %.2f m", d, l.min_depth);
  if (d > l.max_depth) return fmt("target depth %.2f m is beyond max_depth %.2f m", d, l.max_depth);
  return "";
}

bool WinchController::holding_depth() const {
  return !killed_ && !parked_ && (mode_ == Mode::Standby || mode_ == Mode::Lower || (mode_ == Mode::Raise && target_ > 0));
}

CommandResult WinchController::command(const Command& c) {
  auto refuse = [&](std::string why) {
    rejected_ = "command refused (" + (c.client.empty() ? std::string("?") : c.client) + "): " + why;
    event(rejected_);
    return CommandResult{false, why};
  };
  if (c.mode > static_cast<uint8_t>(Mode::Stop))
    return refuse("unknown mode " + std::to_string(c.mode) + " (STANDBY 0, LOWER 1, RAISE 2, RETRIEVE 3, STOP 4)");
  const Mode m = static_cast<Mode>(c.mode);
  if (last_kill_switch_ && m != Mode::Stop) return refuse("the kill switch is engaged");
  if (!std::isfinite(c.led_intensity) || c.led_intensity < 0 || c.led_intensity > 1)
    return refuse(fmt("led_intensity %g is outside 0..1", c.led_intensity));
  // The depth the winch holds now: where a LOWER or RAISE ramp starts.
  const double here = holding_depth() ? ref_ : (std::isfinite(st_.depth_estimate) ? st_.depth_estimate : target_);
  switch (m) {
    case Mode::Standby:
      if (auto why = check_depth(c.target_depth); !why.empty()) return refuse(why);
      break;
    case Mode::Lower:
      if (auto why = check_depth(c.target_depth); !why.empty()) return refuse(why);
      if (c.target_depth < here - 1e-6)
        return refuse(fmt("LOWER to %.2f m is shallower than the present %.2f m (use RAISE)", c.target_depth, here));
      break;
    case Mode::Raise:
      if (c.target_depth == 0) break;  // to the platform
      if (auto why = check_depth(c.target_depth); !why.empty()) return refuse(why);
      if (c.target_depth > here + 1e-6)
        return refuse(fmt("RAISE to %.2f m is deeper than the present %.2f m (use LOWER)", c.target_depth, here));
      break;
    case Mode::Retrieve:
      if (!st_.latched) return refuse("RETRIEVE needs a latched vehicle (latch switch open or magnet off)");
      break;
    case Mode::Stop: break;
  }
  rejected_.clear();
  killed_ = false;
  magnet_ = c.magnet_on;
  beacon_ = c.beacon_on;
  leds_ = c.leds_on;
  led_intensity_ = c.led_intensity;
  const bool was_holding = holding_depth();
  if (m == Mode::Standby || m == Mode::Lower || (m == Mode::Raise && c.target_depth > 0)) {
    // STANDBY steps the set-point; LOWER/RAISE ramp it from where the winch is at transit_speed.
    ref_ = m == Mode::Standby ? c.target_depth : here;
    target_ = c.target_depth;
    if (!was_holding) integ_ = 0;
  } else if (m == Mode::Raise) {
    park_payout_ = cfg_.stow_payout;
  } else if (m == Mode::Retrieve) {
    park_payout_ = cfg_.retrieve_payout;
  }
  enter(m);
  return {true, ""};
}

CommandResult WinchController::set_target_depth(double d) {
  if (auto why = check_depth(d); !why.empty()) return {false, why};
  if (!holding_depth())
    return {false, std::string("the winch is not holding depth (mode ") + mode_name(mode_) +
                       (parked_ ? ", parked" : "") + "): send a STANDBY command"};
  Command c;
  c.mode = static_cast<uint8_t>(d >= ref_ ? Mode::Lower : Mode::Raise);
  c.target_depth = d;
  c.magnet_on = magnet_, c.beacon_on = beacon_, c.leds_on = leds_, c.led_intensity = led_intensity_;
  c.client = "parameter target_depth";
  return command(c);
}

CommandResult WinchController::set_beacon(bool on) {
  if (killed_ && on) return {false, "the kill switch stopped the dock: send a command first"};
  beacon_ = on;
  return {true, ""};
}

CommandResult WinchController::set_magnet(bool on) {
  // Switching the magnet off while a vehicle hangs on it drops the vehicle: only a
  // command (which names its client) may do that, not a parameter change.
  if (!on && st_.latched) return {false, "a vehicle is latched: send a command to release it"};
  magnet_ = on;
  return {true, ""};
}

void WinchController::enter(Mode m) {
  if (m != mode_) event(std::string("mode ") + mode_name(mode_) + " -> " + mode_name(m));
  mode_ = m;
  parked_ = false;
}

// Payout at time t from the feedback history (the newest before the first, the oldest
// kept before that).
double WinchController::payout_at(double t) const {
  if (hist_.empty()) return kNaN;
  if (t >= hist_.back().t) return hist_.back().payout;
  if (t <= hist_.front().t) return hist_.front().payout;
  auto it = std::lower_bound(hist_.begin(), hist_.end(), t, [](const Hist& h, double x) { return h.t < x; });
  const Hist& b = *it;
  const Hist& a = *(it - 1);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return a.payout + w * (b.payout - a.payout);
}

// The heave estimator, advanced to now: each new pressure sample, less the payout at its
// measurement time, is a late look at the platform's depth (depth = platform depth + payout
// + cable stretch); a motion sensor's heave rate, where the feedback has one, adds the
// platform's motion with its latency and bias. Stale pressure restarts it on the next sample.
void WinchController::estimate(double now, double dt, const Feedback* new_fb, bool new_depth, bool stale) {
  heave_.predict(dt, st_.motion_sensor);
  if (new_fb && std::isfinite(new_fb->platform_heave_rate)) {
    st_.motion_sensor = true;
    heave_.update_heave_rate(new_fb->platform_heave_rate, now - new_fb->stamp + cfg_.heave_rate_latency);
  }
  if (stale) heave_.reset();
  else if (new_depth && !hist_.empty()) heave_.update_depth(depth_->depth - payout_at(depth_->stamp), now - depth_->stamp);
}

std::string WinchController::describe_faults(uint32_t f, const Feedback* fb, double d_est) const {
  const Limits& l = cfg_.limits;
  std::vector<std::string> parts;
  if (f & fault::kKill) parts.push_back("kill switch engaged: drum stopped, brake set");
  if (f & fault::kStalePressure)
    parts.push_back(std::isfinite(st_.pressure_age)
                        ? fmt("component pressure %.2f s old (limit %.2f s): brake set", st_.pressure_age, l.pressure_timeout)
                        : std::string("no component pressure yet: brake set"));
  if (f & fault::kOverDepth) parts.push_back(fmt("component at %.2f m, beyond max_depth %.2f m: hauling only", d_est, l.max_depth));
  if (fb && (f & fault::kOverPayout))
    parts.push_back(fmt("payout %.2f m beyond max_payout %.2f m: hauling only", fb->payout, l.max_payout));
  if (fb && (f & fault::kOverload))
    parts.push_back(fmt("line pull %.0f N above max_line_pull %.0f N: not hauling", fb->line_pull, l.max_line_pull));
  if (fb && (f & fault::kSlack))
    parts.push_back(fmt("slack line: pull %.0f N below %.0f N: not paying out", fb->line_pull, l.min_line_pull));
  if (fb && (f & fault::kLeak)) {
    std::string wet;
    for (size_t i = 0; i < fb->leaks.size(); ++i)
      if (fb->leaks[i]) wet += (wet.empty() ? "" : ", ") + (i < fb->leak_names.size() ? fb->leak_names[i] : std::to_string(i));
    parts.push_back("leak: " + wet);
  }
  std::string s;
  for (auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

void WinchController::tick(double now, WinchHardware& hw) { hw.drive(step(now, hw.feedback(), hw.depth())); }

// One control step: read and age the inputs, raise and clear faults, decide the line
// speed for the mode (depth hold or parking), apply the limits, then drive and report.
Drive WinchController::step(double now, const std::optional<Feedback>& fb_in, const std::optional<DepthSample>& depth) {
  const double dt = loop_dt(now);
  const Inputs in = read_inputs(now, dt, fb_in, depth);
  const uint32_t f = check_faults(now, in);
  auto_retrieve();

  // Decide the line speed.
  const bool depth_mode = mode_ == Mode::Standby || mode_ == Mode::Lower || (mode_ == Mode::Raise && target_ > 0);
  bool brake = killed_ || !in.fresh || mode_ == Mode::Stop || parked_ || (depth_mode && in.stale);
  double v = 0;
  if (!brake && depth_mode) v = depth_hold_speed(dt, in);
  else if (!brake) v = park_speed(in, brake);
  if (!brake) {
    limit_speed(v, f, in, dt);
  } else {
    v_cmd_ = 0;
    if (depth_mode && in.stale) integ_ = 0;
  }

  report_fault_changes(f, in);
  const Drive d = drive_outputs(brake);
  update_status(now, in, f, d);
  return d;
}

double WinchController::loop_dt(double now) {
  const double dt = last_t_ < 0 ? 0.0 : std::clamp(now - last_t_, 0.0, 0.1);
  last_t_ = now;
  return dt;
}

WinchController::Inputs WinchController::read_inputs(double now, double dt, const std::optional<Feedback>& fb_in,
                                                     const std::optional<DepthSample>& depth) {
  const Limits& l = cfg_.limits;
  Inputs in;
  in.newest = fb_in ? &*fb_in : nullptr;
  in.fresh = fb_in && now - fb_in->stamp <= l.feedback_timeout ? &*fb_in : nullptr;
  const bool new_fb = take_feedback(fb_in);
  const bool new_depth = depth && (!depth_ || depth->stamp > depth_->stamp);
  if (new_depth) depth_ = depth;
  in.pressure_age = depth_ ? now - depth_->stamp : std::numeric_limits<double>::infinity();
  in.stale = in.pressure_age > l.pressure_timeout;
  estimate(now, dt, new_fb ? &*fb_in : nullptr, new_depth, in.stale);
  // Component depth now = platform depth + payout now (the encoder is current).
  if (!depth_) in.depth = kNaN;
  else if (heave_.initialised() && !hist_.empty()) in.depth = heave_.depth() + hist_.back().payout;
  else in.depth = depth_->depth;
  st_.pressure_age = in.pressure_age;  // the fault texts read it
  return in;
}

// Keeps a short payout history to align late depth samples.
bool WinchController::take_feedback(const std::optional<Feedback>& fb) {
  if (!fb || fb->stamp <= last_fb_stamp_) return false;
  last_fb_stamp_ = fb->stamp;
  hist_.push_back({fb->stamp, fb->payout});
  while (hist_.size() > 2 && hist_.front().t < fb->stamp - 3.0) hist_.pop_front();
  return true;
}

uint32_t WinchController::check_faults(double now, const Inputs& in) {
  const Limits& l = cfg_.limits;
  uint32_t f = 0;
  if (in.stale) f |= fault::kStalePressure;
  if (const Feedback* fb = in.fresh) {
    check_kill_switch(*fb);
    if (fb->kill_switch) f |= fault::kKill;
    if (std::any_of(fb->leaks.begin(), fb->leaks.end(), [](bool b) { return b; })) f |= fault::kLeak;
    if (fb->payout > l.max_payout) f |= fault::kOverPayout;
    confirm_load(now, *fb);
    confirm_latch(now, *fb);
  } else {
    // Without fresh feedback nothing it reported can be confirmed cleared: keep those faults.
    f |= last_faults_ & (fault::kKill | fault::kLeak | fault::kOverPayout | fault::kOverload | fault::kSlack);
    st_.latched = false;
  }
  if (overload_) f |= fault::kOverload;
  if (slack_) f |= fault::kSlack;
  if (!in.stale && in.depth > l.max_depth) f |= fault::kOverDepth;
  return f;
}

// The kill switch stops the winch and keeps it stopped until a command after its release.
void WinchController::check_kill_switch(const Feedback& fb) {
  last_kill_switch_ = fb.kill_switch;
  if (fb.kill_switch && !killed_) {
    killed_ = true;
    event("kill switch engaged");
    enter(Mode::Stop);
  }
}

// Overload and slack are confirmed over a short time (one noisy load-cell sample is not a fault).
void WinchController::confirm_load(double now, const Feedback& fb) {
  const Limits& l = cfg_.limits;
  if (fb.line_pull > l.max_line_pull) {
    if (overload_since_ < 0) overload_since_ = now;
    if (now - overload_since_ >= cfg_.overload_confirm_s) overload_ = true;
  } else {
    overload_since_ = -1;
    if (fb.line_pull <= 0.9 * l.max_line_pull) overload_ = false;
  }
  if (fb.line_pull < l.min_line_pull) {
    if (slack_since_ < 0) slack_since_ = now;
    if (now - slack_since_ >= cfg_.slack_confirm_s) slack_ = true;
  } else {
    slack_since_ = -1;
    slack_ = false;
  }
}

void WinchController::confirm_latch(double now, const Feedback& fb) {
  if (fb.latch_switch && fb.magnet_on) {
    if (latch_since_ < 0) latch_since_ = now;
  } else {
    latch_since_ = -1;
  }
  st_.latched = latch_since_ >= 0 && now - latch_since_ >= cfg_.latch_confirm_s;
}

// The vehicle cannot command the dock underwater: lift it once the latch is confirmed.
void WinchController::auto_retrieve() {
  if (cfg_.auto_retrieve && st_.latched && mode_ == Mode::Standby && !killed_) {
    event("latch confirmed: automatic RETRIEVE");
    park_payout_ = cfg_.retrieve_payout;
    enter(Mode::Retrieve);
  }
}

// Heave compensation (paper §2.1): LOWER / RAISE ramp the set-point at transit_speed, then
// a PI loop on the depth estimate plus feed-forward of the platform's estimated heave rate,
// led by the drive's lag (the drum reaches a speed command drive_lag late).
double WinchController::depth_hold_speed(double dt, const Inputs& in) {
  const Limits& l = cfg_.limits;
  double ref_rate = 0;
  if (mode_ != Mode::Standby) {
    const double step = cfg_.transit_speed * dt;
    if (std::abs(target_ - ref_) <= step) {
      ref_ = target_;
      event(fmt("reached %.2f m", target_));
      enter(Mode::Standby);
    } else {
      ref_rate = target_ > ref_ ? cfg_.transit_speed : -cfg_.transit_speed;
      ref_ += ref_rate * dt;
    }
  }
  // depth = platform depth + payout, so payout rate = platform rise rate + wanted depth rate.
  // The drum reaches the last command drive_lag late: the depth it is heading for is
  // further on by drive_lag * (drum speed - command), which the error sees (no overshoot).
  const double e = ref_ - (in.depth + cfg_.drive_lag * (in.fresh->line_speed - v_cmd_));
  const double platform_rise = heave_.initialised() ? -(heave_.rate() + cfg_.drive_lag * heave_.accel()) : 0.0;
  const double v_ff = cfg_.heave_ff_gain * platform_rise + ref_rate;
  // Far from the set-point the error's speed is what the drive can still stop from in
  // time (a square-root law at half its deceleration), near it the PI.
  const double room = stop_speed(std::abs(e), 0.5 * l.max_line_accel);
  const double v_unsat = v_ff + std::clamp(cfg_.kp * e + cfg_.ki * integ_, -room, room);
  const double v = std::clamp(v_unsat, -l.max_line_speed, l.max_line_speed);
  // The integral only trims the steady error (sensor offsets, feed-forward gain): it runs
  // near the set-point and not while saturated, so a set-point step does not wind it up.
  if (v == v_unsat && std::abs(e) < 0.1)
    integ_ = std::clamp(integ_ + e * dt, -0.2 / std::max(cfg_.ki, 1e-9), 0.2 / std::max(cfg_.ki, 1e-9));
  return v;
}

// RETRIEVE or RAISE to the platform: drive the payout to its goal, then set the brake.
double WinchController::park_speed(const Inputs& in, bool& brake) {
  const Feedback* fb = in.fresh;
  const double e = park_payout_ - fb->payout;
  const double speed = mode_ == Mode::Retrieve ? cfg_.retrieve_speed : cfg_.transit_speed;
  if (std::abs(e) < 0.01 && std::abs(fb->line_speed) < 0.05) {
    parked_ = true;
    brake = true;
    event(fmt("parked at payout %.2f m", fb->payout));
    return 0;
  }
  const double room = stop_speed(std::abs(e), 0.5 * cfg_.limits.max_line_accel);
  return std::copysign(std::min({speed, room, cfg_.kp * std::abs(e)}), e);
}

// Limits, never switched off: slow down in time for the payout and depth limits (at half
// the drive's deceleration, after its lag: margin for the loop's one-step lag), then the
// acceleration limit.
void WinchController::limit_speed(double v, uint32_t f, const Inputs& in, double dt) {
  const Limits& l = cfg_.limits;
  const Feedback* fb = in.fresh;
  const double a_stop = 0.5 * l.max_line_accel;
  // The drum runs on for drive_lag at its speed before a new command takes hold.
  const double run_on = cfg_.drive_lag * std::abs(fb->line_speed);
  v = std::min(v, stop_speed(l.max_payout - fb->payout - (fb->line_speed > 0 ? run_on : 0.0), a_stop));
  v = std::max(v, -stop_speed(fb->payout - l.min_payout - (fb->line_speed < 0 ? run_on : 0.0), a_stop));
  if (std::isfinite(in.depth) && !in.stale)
    v = std::min(v, stop_speed(l.max_depth - in.depth - (fb->line_speed > 0 ? run_on : 0.0), a_stop));
  if (f & (fault::kOverPayout | fault::kOverDepth | fault::kSlack)) v = std::min(v, 0.0);
  if (f & fault::kOverload) v = std::max(v, 0.0);
  v_cmd_ += std::clamp(v - v_cmd_, -l.max_line_accel * dt, l.max_line_accel * dt);
}

void WinchController::report_fault_changes(uint32_t f, const Inputs& in) {
  if (f != last_faults_) {
    uint32_t raised = f & ~last_faults_, cleared = last_faults_ & ~f;
    if (raised) event("fault: " + describe_faults(raised, in.newest, in.depth));
    if (cleared) event("cleared: " + describe_faults(cleared, in.newest, in.depth));
    last_faults_ = f;
  }
}

Drive WinchController::drive_outputs(bool brake) const {
  Drive d;
  d.line_speed = v_cmd_;
  d.brake = brake;
  // The kill switch stops motion and silences the dock, but keeps the magnet as it was:
  // dropping a latched vehicle is itself an uncontrolled event.
  d.magnet_on = magnet_;
  d.beacon_on = beacon_ && !killed_;
  d.leds_on = leds_ && !killed_;
  d.led_intensity = d.leds_on ? led_intensity_ : 0.0;
  return d;
}

void WinchController::update_status(double now, const Inputs& in, uint32_t f, const Drive& d) {
  const Limits& l = cfg_.limits;
  st_.stamp = now;
  st_.mode = mode_;
  st_.component_depth = depth_ ? depth_->depth : kNaN;
  st_.depth_estimate = in.depth;
  st_.platform_heave = heave_.initialised() ? -heave_.depth() : kNaN;
  st_.target_depth = target_;
  st_.feedback_ok = in.fresh != nullptr;
  if (const Feedback* fb = in.newest) {
    st_.payout = fb->payout, st_.line_speed = fb->line_speed, st_.line_pull = fb->line_pull;
    st_.magnet_on = fb->magnet_on;
    st_.battery_voltage = fb->battery_voltage;
    st_.low_battery = fb->battery_voltage < cfg_.min_battery_voltage;
  }
  st_.beacon_on = d.beacon_on, st_.leds_on = d.leds_on, st_.led_intensity = d.led_intensity;
  st_.brake_on = d.brake;
  st_.parked = parked_;
  st_.faults = f;
  st_.fault_text = describe_faults(f, in.newest, in.depth);
  if (!in.fresh) {
    std::string s = in.newest ? fmt("winch feedback %.2f s old (limit %.2f s): brake set", now - in.newest->stamp,
                                    l.feedback_timeout)
                              : std::string("no winch feedback yet: brake set");
    st_.fault_text = st_.fault_text.empty() ? s : s + "; " + st_.fault_text;
  }
  if (!rejected_.empty()) st_.fault_text += (st_.fault_text.empty() ? "" : "; ") + rejected_;
}

}  // namespace dockline::winch_controller
