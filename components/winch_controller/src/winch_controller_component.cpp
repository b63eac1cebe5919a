// winch_controller::WinchController: the dock's winch controller on its own fixed-rate
// thread (100 Hz on the component's clock: simulated time in SIL). The hardware is
// reached over DDS (winch/feedback in, winch/drive out); in SIL the simulator's plant
// answers, at sea the drum drive's bridge.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "dockline/core/component.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/topics.hpp"
#include "dockline/winch_controller/winch_controller.hpp"

namespace dockline::winch_controller {

namespace m = topics::m;

static_assert(static_cast<int>(Mode::Standby) == dockline_msgs_msg_dds__WinchCommand__MODE_STANDBY);
static_assert(static_cast<int>(Mode::Lower) == dockline_msgs_msg_dds__WinchCommand__MODE_LOWER);
static_assert(static_cast<int>(Mode::Raise) == dockline_msgs_msg_dds__WinchCommand__MODE_RAISE);
static_assert(static_cast<int>(Mode::Retrieve) == dockline_msgs_msg_dds__WinchCommand__MODE_RETRIEVE);
static_assert(static_cast<int>(Mode::Stop) == dockline_msgs_msg_dds__WinchCommand__MODE_STOP);
static_assert(fault::kOverDepth == dockline_msgs_msg_dds__WinchStatus__FAULT_OVER_DEPTH);
static_assert(fault::kOverPayout == dockline_msgs_msg_dds__WinchStatus__FAULT_OVER_PAYOUT);
static_assert(fault::kOverload == dockline_msgs_msg_dds__WinchStatus__FAULT_OVERLOAD);
static_assert(fault::kSlack == dockline_msgs_msg_dds__WinchStatus__FAULT_SLACK);
static_assert(fault::kStalePressure == dockline_msgs_msg_dds__WinchStatus__FAULT_STALE_PRESSURE);
static_assert(fault::kKill == dockline_msgs_msg_dds__WinchStatus__FAULT_KILL);
static_assert(fault::kLeak == dockline_msgs_msg_dds__WinchStatus__FAULT_LEAK);

namespace {

// The winch hardware over DDS: newest feedback and depth sample in, drive out.
class DdsHardware : public WinchHardware {
 public:
  DdsHardware(std::shared_ptr<Publisher<m::WinchDrive>> pub, Clock& clock) : pub_(std::move(pub)), clock_(clock) {}

  void on_feedback(const m::WinchFeedback& w) {
    Feedback f;
    f.stamp = static_cast<double>(w.header.stamp_ns) * 1e-9;
    f.payout = w.payout, f.line_speed = w.line_speed, f.line_pull = w.line_pull;
    f.platform_heave = w.platform_heave, f.platform_heave_rate = w.platform_heave_rate;
    f.latch_switch = w.latch_switch, f.magnet_on = w.magnet_on, f.kill_switch = w.kill_switch;
    for (bool b : seq_view(w.leaks)) f.leaks.push_back(b);
    for (const char* s : seq_view(w.leak_names)) f.leak_names.emplace_back(get_string(s));
    f.battery_voltage = w.battery_voltage, f.temperature = w.temperature;
    std::lock_guard lk(m_);
    fb_ = std::move(f);
  }
  void on_pressure(const m::Pressure& p) {
    std::lock_guard lk(m_);
    depth_ = DepthSample{static_cast<double>(p.header.stamp_ns) * 1e-9, p.depth};
  }

  std::optional<Feedback> feedback() override {
    std::lock_guard lk(m_);
    return fb_;
  }
  std::optional<DepthSample> depth() override {
    std::lock_guard lk(m_);
    return depth_;
  }
  void drive(const Drive& d) override {
    auto msg = make_msg<m::WinchDrive>();
    msg->header.stamp_ns = clock_.now_ns();
    set_string(msg->header.frame_id, "winch");
    msg->line_speed = d.line_speed;
    msg->brake = d.brake;
    msg->magnet_on = d.magnet_on;
    msg->beacon_on = d.beacon_on;
    pub_->publish(std::move(msg));
  }

 private:
  std::shared_ptr<Publisher<m::WinchDrive>> pub_;
  Clock& clock_;
  std::mutex m_;
  std::optional<Feedback> fb_;
  std::optional<DepthSample> depth_;
};

std::string fault_names(uint32_t f) {
  static const std::pair<uint32_t, const char*> kNames[] = {
      {fault::kKill, "KILL"},       {fault::kStalePressure, "STALE_PRESSURE"}, {fault::kOverDepth, "OVER_DEPTH"},
      {fault::kOverPayout, "OVER_PAYOUT"}, {fault::kOverload, "OVERLOAD"},    {fault::kSlack, "SLACK"},
      {fault::kLeak, "LEAK"}};
  std::string s;
  for (auto& [bit, name] : kNames)
    if (f & bit) s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

}  // namespace

class WinchControllerComponent : public Component {
 public:
  static ParamSchema schema() {
    // Safety limits are required: they come from the dock's launch/parameter file, never from code.
    // Tuning defaults are the library's (one place).
    const Config d;
    return ParamSchema()
        .add_double("min_depth", std::nullopt, "m", "safety: shallowest depth set-point accepted").range(0, 200).read_only()
        .add_double("max_depth", std::nullopt, "m", "safety: deepest the docking component may go (set-points refused beyond, hauling only beyond)")
        .range(0, 200).read_only()
        .add_double("min_payout", std::nullopt, "m", "safety: line never hauled in below this (component clear of the platform)")
        .range(0, 1000).read_only()
        .add_double("max_payout", std::nullopt, "m", "safety: line never paid out beyond this").range(0, 1000).read_only()
        .add_double("cable_length", std::nullopt, "m", "cable on the drum; max_payout must not exceed it").range(0, 1000).read_only()
        .add_double("cable_rating", std::nullopt, "N", "safe working load of the cable; max_line_pull must be below it")
        .range(0, 1e6).read_only()
        .add_double("max_line_pull", std::nullopt, "N", "safety: overload limit (no hauling above it)").range(0, 1e6).read_only()
        .add_double("min_line_pull", std::nullopt, "N", "safety: slack below this (no paying out)").range(0, 1e6).read_only()
        .add_double("pressure_timeout", std::nullopt, "s", "safety: older component depth brakes the drum").range(0.01, 10).read_only()
        .add_double("feedback_timeout", std::nullopt, "s", "safety: older winch feedback brakes the drum").range(0.005, 10).read_only()
        .add_double("max_line_speed", std::nullopt, "m/s", "safety: drive speed limit").range(0.01, 5).read_only()
        .add_double("max_line_accel", std::nullopt, "m/s^2", "safety: drive acceleration limit").range(0.01, 20).read_only()
        .add_double("min_battery_voltage", std::nullopt, "V", "health reports a low battery below this").range(0, 60).read_only()
        .add_double("stow_payout", std::nullopt, "m", "RAISE to the platform (target_depth 0) stops at this payout")
        .range(0, 1000).read_only()
        .add_double("retrieve_payout", std::nullopt, "m", "RETRIEVE: payout of the protected position between the floaters")
        .range(0, 1000).read_only()
        .add_double("kp", d.kp, "1/s", "depth error to line speed").range(0.01, 20).read_only()
        .add_double("ki", d.ki, "1/s^2", "integral of the depth error to line speed").range(0, 20).read_only()
        .add_double("heave_ff_gain", d.heave_ff_gain, "-", "feed-forward of the platform's estimated heave rate").range(0, 2).read_only()
        .add_double("drive_lag", d.drive_lag, "s", "the drum drive's speed time constant (identified by a speed step); the feed-forward leads it").range(0, 1).read_only()
        .add_double("depth_noise", d.depth_noise, "m", "heave estimator: rms of one component pressure depth").range(1e-5, 0.5).read_only()
        .add_double("heave_jerk", d.heave_jerk, "m/s^3/sqrt(Hz)", "heave estimator: white jerk of the platform model (higher: follows faster, passes more noise)").range(1e-3, 100).read_only()
        .add_double("heave_rate_noise", d.heave_rate_noise, "m/s", "heave estimator: rms of one motion-sensor heave-rate sample (used when the feedback has one)").range(1e-5, 1).read_only()
        .add_double("heave_rate_bias_drift", d.heave_rate_bias_drift, "m/s/sqrt(s)", "heave estimator: random walk of the motion sensor's heave-rate bias").range(0, 1).read_only()
        .add_double("heave_rate_latency", d.heave_rate_latency, "s", "heave estimator: the motion sensor's output behind the motion (its datasheet)").range(0, 0.5).read_only()
        .add_double("transit_speed", d.transit_speed, "m/s", "LOWER / RAISE set-point rate").range(0.01, 5).read_only()
        .add_double("retrieve_speed", d.retrieve_speed, "m/s", "RETRIEVE hauling speed").range(0.01, 5).read_only()
        .add_bool("auto_retrieve", d.auto_retrieve, "RETRIEVE on its own once a latch is confirmed in STANDBY (the vehicle cannot command the dock underwater)")
        .read_only()
        .add_double("latch_confirm_s", d.latch_confirm_s, "s", "latch switch closed with the magnet on this long = latched").range(0, 60).read_only()
        .add_double("slack_confirm_s", d.slack_confirm_s, "s", "pull below min_line_pull this long = slack").range(0, 10).read_only()
        .add_double("overload_confirm_s", d.overload_confirm_s, "s", "pull above max_line_pull this long = overload").range(0, 10).read_only()
        .add_double("control_rate", 100.0, "Hz", "control loop rate on the component's clock").range(10, 1000).read_only()
        .add_double("health_rate", 1.0, "Hz", "health publication rate").range(0.1, 10).read_only()
        .add_string("start_mode", std::string("stop"), "mode at start: stop (brake set) or standby (hold target_depth)")
        .choices({"stop", "standby"}).read_only()
        .add_double("target_depth", std::nullopt, "m", "depth set-point: the start depth, and at run time moves the component there (LOWER/RAISE) while it holds depth")
        .range(0, 200)
        .add_bool("beacon_on", false, "drive the EM beacon (remote enable)")
        .add_bool("magnet_on", false, "energise the lifting electromagnet (remote enable)");
  }

  explicit WinchControllerComponent(Context& ctx)
      : ctx_(ctx),
        drive_pub_(ctx.publisher(topics::kWinchDrive)),
        status_pub_(ctx.publisher(topics::kWinchStatus)),
        health_pub_(ctx.publisher(topics::kDockHealth)),
        hw_(drive_pub_, ctx.clock()),
        ctl_(make_controller(ctx.params())) {
    auto& p = ctx.params();
    period_ns_ = static_cast<int64_t>(1e9 / p.get<double>("control_rate"));
    health_every_ = std::max<int64_t>(1, std::llround(p.get<double>("control_rate") / p.get<double>("health_rate")));
    if (p.get<bool>("beacon_on")) ctl_->set_beacon(true);
    if (p.get<bool>("magnet_on")) ctl_->set_magnet(true);
    ctx.on_param_change([this](const std::string& name, const ParamValue& v) -> std::optional<std::string> {
      std::lock_guard lk(ctl_m_);
      CommandResult r{true, ""};
      if (name == "target_depth") r = ctl_->set_target_depth(std::get<double>(v));
      else if (name == "beacon_on") r = ctl_->set_beacon(std::get<bool>(v));
      else if (name == "magnet_on") r = ctl_->set_magnet(std::get<bool>(v));
      if (!r.accepted) return r.reason;
      return std::nullopt;
    });
    // Malformed samples (issue 16; e.g. a foreign writer under our names) are dropped and
    // counted, never acted on. NaN is the IDL's "unknown" only where a unit says so
    // (platform heave rate, battery voltage, temperature); the drum's own measurements and
    // the depth the loop holds must be numbers.
    ctx.subscribe(topics::kWinchFeedback, [this](const MsgPtr<m::WinchFeedback>& f) {
      if (!std::isfinite(f->payout) || !std::isfinite(f->line_speed) || !std::isfinite(f->line_pull))
        return ctx_.reject_input("winch/feedback", "a non-finite payout, line speed or line pull");
      if (f->leaks._length != f->leak_names._length)
        return ctx_.reject_input("winch/feedback", "leaks and leak_names of different lengths");
      hw_.on_feedback(*f);
    });
    ctx.subscribe(topics::kComponentPressure, [this](const MsgPtr<m::Pressure>& pr) {
      if (!std::isfinite(pr->depth)) return ctx_.reject_input("component/pressure", "a non-finite depth");
      hw_.on_pressure(*pr);
    });
    ctx.subscribe(topics::kWinchCommand, [this](const MsgPtr<m::WinchCommand>& c) { on_command(*c); });
    ctx.log().info("limits: depth {:.2f}..{:.2f} m, payout {:.2f}..{:.2f} m (cable {:.1f} m), line pull {:.0f}..{:.0f} N "
                   "(cable rating {:.0f} N), pressure timeout {:.2f} s; start {} at {:.2f} m",
                   p.get<double>("min_depth"), p.get<double>("max_depth"), p.get<double>("min_payout"),
                   p.get<double>("max_payout"), p.get<double>("cable_length"), p.get<double>("min_line_pull"),
                   p.get<double>("max_line_pull"), p.get<double>("cable_rating"), p.get<double>("pressure_timeout"),
                   p.get<std::string>("start_mode"), p.get<double>("target_depth"));
    // The listener holds the wake state itself: Clock may still run a copy of it while we are destroyed.
    listener_ = ctx.clock().add_listener([w = wake_] {
      { std::lock_guard lk(w->m); }
      w->cv.notify_one();
    });
    // In lockstep the loop is a timer of the executor, so that each control step runs in
    // the round of its simulated time (a thread of its own would race the world).
    if (lockstep::enabled())
      loop_timer_ = ctx.timer(static_cast<double>(period_ns_) * 1e-9, [this] { control_step(ctx_.clock().now_ns()); });
    else
      thread_ = std::thread([this] { run(); });
  }

  ~WinchControllerComponent() override {
    {
      std::lock_guard lk(wake_->m);
      wake_->stop = true;
    }
    wake_->cv.notify_one();
    ctx_.clock().remove_listener(listener_);
    if (thread_.joinable()) thread_.join();
  }

 private:
  static std::unique_ptr<WinchController> make_controller(Params& p) {
    Config c;
    try {
      c = config_from([&](const std::string& name) -> std::optional<double> {
        if (name == "auto_retrieve") return p.get<bool>(name) ? 1.0 : 0.0;
        return p.get<double>(name);
      });
    } catch (const std::invalid_argument& e) {
      throw Error(e.what());
    }
    const Mode start = p.get<std::string>("start_mode") == "standby" ? Mode::Standby : Mode::Stop;
    try {
      return std::make_unique<WinchController>(c, start, p.get<double>("target_depth"));
    } catch (const std::invalid_argument& e) {
      throw Error(e.what());  // configuration problems refuse the start
    }
  }

  void on_command(const m::WinchCommand& c) {
    Command cmd;
    cmd.mode = c.mode;
    cmd.target_depth = c.target_depth;
    cmd.magnet_on = c.magnet_on, cmd.beacon_on = c.beacon_on, cmd.leds_on = c.leds_on;
    cmd.led_intensity = c.led_intensity;
    cmd.client = std::string(get_string(c.client));
    CommandResult r;
    {
      std::lock_guard lk(ctl_m_);
      r = ctl_->command(cmd);
      ctl_->take_events();  // logged here with the command's context
    }
    const char* mode = c.mode <= 4 ? mode_name(static_cast<Mode>(c.mode)) : "?";
    if (r.accepted)
      ctx_.log().info("command from {}: {} {:.2f} m, magnet {}, beacon {}, leds {} ({:.2f})", cmd.client, mode,
                      c.target_depth, c.magnet_on, c.beacon_on, c.leds_on, c.led_intensity);
    else
      ctx_.log().warn("command from {} refused: {}", cmd.client, r.reason);
  }

  // Waits until the component's clock reaches t_ns (sim: woken by each /clock update).
  bool wait_until_ns(int64_t t_ns) {
    Clock& clk = ctx_.clock();
    std::unique_lock lk(wake_->m);
    if (clk.source() == ClockSource::Sim) {
      while (!wake_->stop && (!clk.started() || clk.now_ns() < t_ns)) wake_->cv.wait_for(lk, std::chrono::milliseconds(50));
    } else {
      while (!wake_->stop) {
        int64_t left = t_ns - clk.now_ns();
        if (left <= 0) break;
        wake_->cv.wait_for(lk, std::chrono::nanoseconds(left));
      }
    }
    return !wake_->stop;
  }

  // The fixed-rate loop: its own thread (not the executor's) so that callbacks never delay a step.
  void run() {
    Clock& clk = ctx_.clock();
    if (!wait_until_ns(0)) return;
    int64_t next = clk.now_ns();
    for (; wait_until_ns(next);) {
      const int64_t now = clk.now_ns();
      control_step(now);
      // Fixed rate: the next tick boundary after now. After a stall (or a jump of simulated
      // time) the missed ticks are skipped, not run back to back at one instant.
      next += period_ns_;
      const int64_t after = clk.now_ns();
      if (next <= after) next += ((after - next) / period_ns_ + 1) * period_ns_;
    }
  }

  // One control step at `now` (the loop thread, or the lockstep timer).
  void control_step(int64_t now) {
    Status st;
    std::vector<std::string> events;
    std::optional<Feedback> fb = hw_.feedback();
    {
      std::lock_guard lk(ctl_m_);
      ctl_->tick(static_cast<double>(now) * 1e-9, hw_);
      st = ctl_->status();
      events = ctl_->take_events();
    }
    for (auto& e : events) {
      if (e.starts_with("fault") || e.starts_with("command refused") || e.starts_with("kill")) ctx_.log().warn("{}", e);
      else ctx_.log().info("{}", e);
    }
    publish_status(st, now);
    if (steps_++ % health_every_ == 0) publish_health(st, fb, now);
    // Node state follows the faults (names only, so the heartbeat does not change every
    // step); back to ACTIVE after a second without one, so a blip is one report, not a flurry.
    if (st.faults || !st.feedback_ok) {
      ctx_.set_state(NodeState::Error, st.faults ? "winch faults: " + fault_names(st.faults) : "no winch feedback");
      last_fault_ns_ = now;
    } else if (now - last_fault_ns_ > 1'000'000'000) {
      ctx_.set_state(NodeState::Active);
    }
  }

  void publish_status(const Status& st, int64_t now) {
    auto s = make_msg<m::WinchStatus>();
    s->header.stamp_ns = now;
    set_string(s->header.frame_id, "winch");
    s->mode = static_cast<uint8_t>(st.mode);
    s->component_depth = st.component_depth;
    s->target_depth = st.target_depth;
    s->payout = st.payout, s->line_speed = st.line_speed, s->line_pull = st.line_pull;
    s->platform_heave = -st.platform_heave;  // status: positive down (the motion sensor: up)
    s->pressure_age = std::isfinite(st.pressure_age) ? st.pressure_age : 1e9;
    s->magnet_on = st.magnet_on, s->latched = st.latched, s->beacon_on = st.beacon_on;
    s->leds_on = st.leds_on, s->led_intensity = st.led_intensity;
    s->brake_on = st.brake_on;
    s->faults = st.faults;
    set_string(s->fault_text, st.fault_text);
    status_pub_->publish(std::move(s));
  }

  void publish_health(const Status& st, const std::optional<Feedback>& fb, int64_t now) {
    auto h = make_msg<m::DockHealth>();
    h->header.stamp_ns = now;
    set_string(h->header.frame_id, "dock");
    std::string text = st.fault_text;
    if (fb) {
      auto* leaks = seq_resize(h->leaks, fb->leaks.size());
      for (size_t i = 0; i < fb->leaks.size(); ++i) leaks[i] = fb->leaks[i];
      auto* names = seq_resize(h->leak_names, fb->leak_names.size());
      for (size_t i = 0; i < fb->leak_names.size(); ++i) set_string(names[i], fb->leak_names[i]);
      h->battery_voltage = fb->battery_voltage;
      h->kill_switch_engaged = fb->kill_switch;
      h->temperature = fb->temperature;
      if (st.low_battery) text = "low battery " + std::to_string(fb->battery_voltage).substr(0, 5) + " V" + (text.empty() ? "" : "; " + text);
    } else {
      h->battery_voltage = NAN;
      h->temperature = NAN;
    }
    // Not measured by this hardware (the feedback carries no currents).
    h->battery_current = NAN;
    h->magnet_current = NAN;
    h->beacon_current = NAN;
    h->latch_engaged = st.latched;
    set_string(h->status_text, text.empty() ? "ok" : text);
    health_pub_->publish(std::move(h));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::WinchDrive>> drive_pub_;
  std::shared_ptr<Publisher<m::WinchStatus>> status_pub_;
  std::shared_ptr<Publisher<m::DockHealth>> health_pub_;
  DdsHardware hw_;
  std::mutex ctl_m_;  // the controller: the loop thread, command and parameter callbacks
  std::unique_ptr<WinchController> ctl_;
  int64_t period_ns_ = 10'000'000;
  int64_t health_every_ = 100;
  int64_t last_fault_ns_ = INT64_MIN / 2;
  struct Wake {
    std::mutex m;
    std::condition_variable cv;
    bool stop = false;
  };
  std::shared_ptr<Wake> wake_ = std::make_shared<Wake>();
  int listener_ = 0;
  std::thread thread_;
  std::shared_ptr<Timer> loop_timer_;  // lockstep: the loop as an executor timer
  int64_t steps_ = 0;
};

}  // namespace dockline::winch_controller

DOCKLINE_REGISTER_COMPONENT(dockline::winch_controller::WinchControllerComponent, "winch_controller::WinchController",
                            "dock winch: heave-compensated depth hold, lower/raise, retrieve, magnet, beacon, safety limits")
