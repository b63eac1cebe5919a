// The winch controller on the simulator's dock plant in process (sim::World at 100 Hz:
// drive lag, elastic cable, the Bar02 at 10 Hz with its delay, noise and quantisation;
// optionally the platform motion sensor): step response, heave rejection on a seeded sea
// scored on the true depth, the heave estimator alone, every limit, the kill switch and
// stale pressure.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <random>
#include <string>

#include "dockline/sim/scenario.hpp"
#include "dockline/sim/world.hpp"
#include "dockline/winch_controller/winch_controller.hpp"
#include "dockline/sim/winch_hardware.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::winch_controller;

namespace {

// The limits of bringup/dock.launch.yaml, tightened per test where a limit is under test.
Config dock_config() {
  Config c;
  Limits& l = c.limits;
  l.cable_length = 10.0, l.min_payout = 0.4, l.max_payout = 9.5, l.min_depth = 0.5, l.max_depth = 8.0;
  l.cable_rating = 3000, l.max_line_pull = 1500, l.min_line_pull = 20;
  l.max_line_speed = 1.0, l.max_line_accel = 2.0, l.pressure_timeout = 0.5, l.feedback_timeout = 0.1;
  c.min_battery_voltage = 22.0, c.stow_payout = 0.5, c.retrieve_payout = 0.8;
  return c;
}

sim::Scenario sea(double hs, double tp = 6.0, uint64_t seed = 1, double depth = 2.5) {
  auto sc = sim::load_scenario(dockline::testing::source_dir() + "/config/scenarios/default.yaml");
  sc.wave_hs = hs, sc.wave_tp = tp, sc.seed = seed, sc.component_depth = depth;
  return sc;
}

Command cmd(Mode m, double depth, bool magnet = true, bool beacon = true) {
  Command c;
  c.mode = static_cast<uint8_t>(m);
  c.target_depth = depth;
  c.magnet_on = magnet, c.beacon_on = beacon;
  c.client = "test";
  return c;
}

// Controller + plant, stepped together at 100 Hz of simulated time.
struct Rig {
  Rig(const sim::Scenario& sc, const Config& c, Mode start = Mode::Standby, double start_depth = 2.5,
      const sim::DockPlantParams& dp = {})
      : world(sc, {}, {}, dp), hw(world), ctl(c, start, start_depth) {}
  void step(const std::function<void()>& each = {}) {
    ctl.tick(world.time(), hw);
    world.step(0.01);
    if (each) each();
  }
  void run(double s, const std::function<void()>& each = {}) {
    const double end = world.time() + s;
    while (world.time() < end - 1e-9) step(each);
  }
  bool run_until(const std::function<bool()>& pred, double max_s) {
    const double end = world.time() + max_s;
    while (world.time() < end - 1e-9) {
      step();
      if (pred()) return true;
    }
    return false;
  }
  double depth() const { return world.component_position().z(); }
  sim::World world;
  sim::WinchWorldHardware hw;
  WinchController ctl;
};

}  // namespace

TEST_CASE("a depth set-point step settles within limits and without overshoot", "[winch]") {
  Rig r(sea(0.0), dock_config());
  r.run(10);
  CHECK(r.depth() == Approx(2.5).margin(0.01));
  REQUIRE(r.ctl.command(cmd(Mode::Standby, 3.5)).accepted);
  double max_depth = 0, max_speed = 0, t_in = -1;
  const double t0 = r.world.time();
  r.run(15, [&] {
    max_depth = std::max(max_depth, r.depth());
    max_speed = std::max(max_speed, std::abs(r.world.winch_line_speed()));
    if (t_in < 0 && std::abs(r.depth() - 3.5) < 0.02) t_in = r.world.time() - t0;
  });
  CHECK(max_speed <= 1.0 + 1e-9);              // the drive's limit
  CHECK(t_in > 0.9);                           // 1 m at most 1 m/s
  CHECK(t_in < 3.0);
  CHECK(max_depth < 3.5 + 0.03);               // overshoot under 3 cm
  CHECK(r.depth() == Approx(3.5).margin(0.01));
  CHECK(r.ctl.status().mode == Mode::Standby);
  CHECK(r.ctl.status().faults == 0);
}

TEST_CASE("LOWER ramps at the transit speed and ends in STANDBY at the depth", "[winch]") {
  Rig r(sea(0.0), dock_config());
  r.run(5);
  REQUIRE(r.ctl.command(cmd(Mode::Lower, 4.0)).accepted);
  r.run(1.0);
  double v = 0, n = 0;
  r.run(1.0, [&] { v += r.world.winch_line_speed(), n += 1; });
  CHECK(r.ctl.status().mode == Mode::Lower);
  CHECK(v / n == Approx(0.3).margin(0.03));  // transit_speed, on average (pressure noise moves the drive)
  REQUIRE(r.run_until([&] { return r.ctl.status().mode == Mode::Standby; }, 10));
  r.run(5);
  CHECK(r.depth() == Approx(4.0).margin(0.02));
  // RAISE back, and a RAISE that would go deeper is refused with the reason.
  auto bad = r.ctl.command(cmd(Mode::Raise, 5.0));
  CHECK_FALSE(bad.accepted);
  CHECK(bad.reason.find("use LOWER") != std::string::npos);
  REQUIRE(r.ctl.command(cmd(Mode::Raise, 3.0)).accepted);
  REQUIRE(r.run_until([&] { return r.ctl.status().mode == Mode::Standby; }, 10));
  r.run(5);
  CHECK(r.depth() == Approx(3.0).margin(0.02));
}

namespace {
// Heave removed on a seeded sea: the TRUE component depth against the platform's true heave.
double heave_removed(bool motion_sensor, uint64_t seed) {
  sim::DockPlantParams dp;
  dp.motion_sensor = motion_sensor;
  Rig r(sea(1.25, 6.0, seed), dock_config(), Mode::Standby, 2.5, dp);
  r.run(20);
  double n = 0, h = 0, h2 = 0, e = 0, e2 = 0;
  r.run(120, [&] {
    const double heave = r.world.platform_heave(), err = r.depth() - 2.5;
    n += 1, h += heave, h2 += heave * heave, e += err, e2 += err * err;
  });
  const double heave_std = std::sqrt(h2 / n - (h / n) * (h / n));
  const double resid_std = std::sqrt(e2 / n - (e / n) * (e / n));
  INFO("heave std " << heave_std << " m, residual std " << resid_std << " m");
  CHECK(heave_std > 0.2);  // the sea is really there (Hs 1.25 m: about Hs/4)
  CHECK(r.ctl.status().faults == 0);
  CHECK(r.ctl.status().motion_sensor == motion_sensor);
  return 1.0 - resid_std / heave_std;
}
}  // namespace

TEST_CASE("STANDBY with the pressure sensor only removes at least 80 % of the platform's heave", "[winch][heave]") {
  CHECK(heave_removed(false, 1) >= 0.80);
}

TEST_CASE("STANDBY with the platform motion sensor removes at least 95 % of the platform's heave", "[winch][heave]") {
  CHECK(heave_removed(true, 1) >= 0.95);
}

TEST_CASE("the heave estimator follows a heaving platform from late, noisy 10 Hz depths", "[winch][estimator]") {
  HeaveEstimatorConfig c;
  HeaveEstimator est(c);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.002);
  const double a = 0.4, w = 2 * M_PI / 6;
  double e2 = 0, v2 = 0, n = 0;
  for (int k = 0; k < 6000; ++k) {  // 60 s at 100 Hz
    const double t = k * 0.01;
    est.predict(0.01, false);
    if (k % 10 == 3) est.update_depth(a * std::sin(w * (t - 0.03)) + noise(rng), 0.03);  // 30 ms late
    if (t > 10) {
      e2 += std::pow(est.depth() - a * std::sin(w * t), 2);
      v2 += std::pow(est.rate() - a * w * std::cos(w * t), 2);
      n += 1;
    }
  }
  INFO("depth error rms " << std::sqrt(e2 / n) << " m, rate error rms " << std::sqrt(v2 / n) << " m/s");
  CHECK(std::sqrt(e2 / n) < 0.005);   // a 0.4 m heave known to a few mm now, not 30 ms ago
  CHECK(std::sqrt(v2 / n) < 0.05);    // its rate (0.42 m/s amplitude) to a few cm/s
}

TEST_CASE("the heave estimator learns a motion sensor's heave-rate bias from the pressure", "[winch][estimator]") {
  HeaveEstimator est(HeaveEstimatorConfig{});
  const double a = 0.3, w = 2 * M_PI / 6, bias = 0.02;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * 0.01;
    est.predict(0.01, true);
    est.update_heave_rate(-a * w * std::cos(w * (t - 0.02)) + bias, 0.02);  // up positive, 20 ms late
    if (k % 10 == 0) est.update_depth(a * std::sin(w * (t - 0.03)), 0.03);
  }
  CHECK(est.bias() == Approx(bias).margin(0.003));
  CHECK(est.rate() == Approx(a * w * std::cos(w * 60.0)).margin(0.01));
}

TEST_CASE("bad commands are refused with the reason and change nothing", "[winch][limits]") {
  Rig r(sea(0.0), dock_config());
  r.run(3);
  auto deep = r.ctl.command(cmd(Mode::Standby, 9.0));
  CHECK_FALSE(deep.accepted);
  CHECK(deep.reason == "target depth 9.00 m is beyond max_depth 8.00 m");
  CHECK_FALSE(r.ctl.command(cmd(Mode::Lower, 0.2)).accepted);
  CHECK_FALSE(r.ctl.command(cmd(Mode::Standby, NAN)).accepted);
  auto unknown = r.ctl.command(cmd(static_cast<Mode>(7), 3.0));
  CHECK_FALSE(unknown.accepted);
  CHECK(unknown.reason.find("unknown mode 7") != std::string::npos);
  auto retrieve = r.ctl.command(cmd(Mode::Retrieve, 0));
  CHECK_FALSE(retrieve.accepted);
  CHECK(retrieve.reason.find("latched vehicle") != std::string::npos);
  r.run(1);
  CHECK(r.ctl.status().mode == Mode::Standby);
  CHECK(r.ctl.status().target_depth == 2.5);
  CHECK(r.ctl.status().fault_text.find("unknown mode 7") == std::string::npos);  // the last refusal only
  CHECK(r.ctl.status().fault_text.find("latched vehicle") != std::string::npos);
  // The runtime set-point goes through the same checks.
  CHECK_FALSE(r.ctl.set_target_depth(8.5).accepted);
  CHECK(r.ctl.set_target_depth(3.0).accepted);
  r.run(10);
  CHECK(r.depth() == Approx(3.0).margin(0.02));
}

TEST_CASE("the configuration is checked at configure time", "[winch][limits]") {
  auto msg = [](Config c) {
    try {
      WinchController w(c);
      return std::string();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
  };
  CHECK(msg(dock_config()).empty());
  Config c = dock_config();
  c.limits.max_line_pull = 3000;
  CHECK(msg(c).find("max_line_pull 3000.0 N must be below the cable_rating 3000.0 N") != std::string::npos);
  c = dock_config();
  c.limits.max_payout = 12;
  CHECK(msg(c).find("max_payout 12.000 m is more than the cable_length 10.000 m") != std::string::npos);
  c = dock_config();
  c.limits.pressure_timeout = 0;  // unset
  CHECK(msg(c).find("pressure_timeout: must be set") != std::string::npos);
  c = dock_config();
  c.drive_lag = 2;
  CHECK(msg(c).find("drive_lag: 2 s is outside 0 .. 1 s") != std::string::npos);
  c = dock_config();
  c.depth_noise = 0;
  CHECK(msg(c).find("depth_noise: 0 m is outside") != std::string::npos);
  // Safety limits have no defaults: a missing one is named.
  try {
    config_from([](const std::string& n) -> std::optional<double> {
      if (n == "max_line_pull") return std::nullopt;
      return 1.0;
    });
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()) == "safety parameter 'max_line_pull' is not set");
  }
}

TEST_CASE("a component beyond max_depth is reported and only hauled in", "[winch][limits]") {
  Config c = dock_config();
  c.limits.max_depth = 3.0;
  Rig r(sea(0.0, 6, 1, 3.5), c, Mode::Stop);  // the component hangs at 3.5 m
  r.run(1);
  CHECK(r.ctl.status().faults & fault::kOverDepth);
  CHECK(r.ctl.status().fault_text.find("beyond max_depth 3.00 m") != std::string::npos);
  REQUIRE(r.ctl.command(cmd(Mode::Standby, 2.8)).accepted);
  bool paid_out = false;
  r.run(0.5, [&] { paid_out = paid_out || r.hw.last_drive.line_speed > 0; });
  REQUIRE(r.run_until([&] { return !(r.ctl.status().faults & fault::kOverDepth); }, 10));
  CHECK_FALSE(paid_out);
  r.run(10);
  CHECK(r.depth() == Approx(2.8).margin(0.02));
}

TEST_CASE("the payout never passes max_payout, even when the heave asks for more", "[winch][limits]") {
  Config c = dock_config();
  c.limits.max_payout = 3.0, c.limits.max_depth = 3.0;
  Rig r(sea(1.25, 6.0, 2), c, Mode::Standby, 2.9);  // holding 2.9 m needs up to ~3.5 m of line
  double max_payout = 0;
  bool limited = false;
  r.run(120, [&] {
    max_payout = std::max(max_payout, r.world.payout());
    limited = limited || r.depth() < 2.9 - 0.1;  // it gives way instead
  });
  CHECK(max_payout <= 3.0 + 0.002);
  CHECK(limited);
  // Beyond the limit (a cable that slipped on the drum): reported, hauling only.
  Config c2 = dock_config();
  c2.limits.max_payout = 3.2, c2.limits.max_depth = 3.0;
  Rig over(sea(0.0, 6, 1, 3.4), c2, Mode::Stop);
  over.run(0.5);
  CHECK(over.ctl.status().faults & fault::kOverPayout);
  REQUIRE(over.ctl.command(cmd(Mode::Standby, 2.5)).accepted);
  bool paid_out = false;
  REQUIRE(over.run_until([&] {
    paid_out = paid_out || over.hw.last_drive.line_speed > 0;
    return !(over.ctl.status().faults & fault::kOverPayout);
  }, 5));
  CHECK_FALSE(paid_out);
}

TEST_CASE("an overload stops hauling", "[winch][limits]") {
  Config c = dock_config();
  c.limits.max_line_pull = 75;  // 60 N hanging; hauling at 2 m/s^2 adds 26 N (13.2 kg)
  Rig r(sea(0.0), c);
  r.run(5);
  REQUIRE(r.ctl.command(cmd(Mode::Standby, 1.5)).accepted);
  bool seen = false, hauled_in_overload = false;
  double max_pull = 0, prev = 0;
  r.run(10, [&] {
    const bool ov = r.ctl.status().faults & fault::kOverload;
    seen = seen || ov;
    // The step that reports the overload must not haul harder than the one before.
    if (ov && r.hw.last_drive.line_speed < prev - 1e-12) hauled_in_overload = true;
    prev = r.hw.last_drive.line_speed;
    max_pull = std::max(max_pull, r.world.line_pull());
  });
  CHECK(seen);
  CHECK_FALSE(hauled_in_overload);
  // The elastic cable: a step of acceleration at most doubles its dynamic load.
  CHECK(max_pull < 60 + 2 * 13.2 * 2.0 + 5);
}

TEST_CASE("a slack line stops paying out", "[winch][limits]") {
  Config c = dock_config();
  c.limits.min_line_pull = 45;  // paying out at 2 m/s^2 leaves 36 N
  c.slack_confirm_s = 0.05;
  Rig r(sea(0.0), c);
  r.run(5);
  REQUIRE(r.ctl.command(cmd(Mode::Standby, 4.0)).accepted);
  bool seen = false, paid_out_in_slack = false;
  std::string text;
  double prev = 0;
  r.run(10, [&] {
    const bool sl = r.ctl.status().faults & fault::kSlack;
    if (sl && !seen) text = r.ctl.status().fault_text;
    seen = seen || sl;
    // The step that reports slack must not pay out faster than the one before.
    if (sl && r.hw.last_drive.line_speed > prev + 1e-12) paid_out_in_slack = true;
    prev = r.hw.last_drive.line_speed;
  });
  CHECK(seen);
  CHECK(text.find("slack line") != std::string::npos);
  CHECK_FALSE(paid_out_in_slack);
}

TEST_CASE("the kill switch stops the drum within 100 ms and holds it until a new command", "[winch][kill]") {
  Rig r(sea(1.25, 6.0, 3), dock_config());
  r.run(30);
  REQUIRE(r.run_until([&] { return std::abs(r.world.winch_line_speed()) > 0.4; }, 60));
  const bool magnet = r.world.magnet_on();
  r.hw.kill_switch = true;
  const double t_kill = r.world.time();
  REQUIRE(r.run_until([&] { return r.world.winch_line_speed() == 0.0; }, 1.0));
  CHECK((r.world.time() - t_kill) * 1e3 <= 100.0);
  const auto& st = r.ctl.status();
  CHECK(st.faults & fault::kKill);
  CHECK(st.mode == Mode::Stop);
  CHECK(st.brake_on);
  CHECK_FALSE(r.hw.last_drive.beacon_on);       // a stopped dock does not call vehicles in
  CHECK(r.hw.last_drive.magnet_on == magnet);   // a latched vehicle is not dropped
  CHECK(r.hw.last_drive.line_speed == 0.0);
  auto refused = r.ctl.command(cmd(Mode::Standby, 2.5));
  CHECK_FALSE(refused.accepted);
  CHECK(refused.reason == "the kill switch is engaged");
  // Released: the drum stays braked until someone commands it again.
  r.hw.kill_switch = false;
  r.run(2);
  CHECK(r.ctl.status().brake_on);
  CHECK(r.ctl.status().mode == Mode::Stop);
  CHECK(r.world.winch_line_speed() == 0.0);
  REQUIRE(r.ctl.command(cmd(Mode::Standby, 2.5)).accepted);
  r.run(1);
  CHECK_FALSE(r.ctl.status().brake_on);
  CHECK(r.ctl.status().faults == 0);
}

TEST_CASE("the brake is commanded by the step that first sees the kill switch", "[winch][kill]") {
  Rig r(sea(0.0), dock_config());
  r.run(2);
  auto fb = r.hw.feedback();
  REQUIRE(fb);
  fb->kill_switch = true;
  const Drive d = r.ctl.step(r.world.time(), fb, r.hw.depth());
  CHECK(d.brake);
  CHECK(d.line_speed == 0.0);
  CHECK(r.ctl.status().mode == Mode::Stop);
}

TEST_CASE("stale component pressure sets the brake and reports it, and fresh data resumes the hold", "[winch][stale]") {
  Rig r(sea(0.5, 6.0, 4), dock_config());
  r.run(20);
  r.hw.pressure_dropout = true;
  const double t0 = r.world.time();
  REQUIRE(r.run_until([&] { return (r.ctl.status().faults & fault::kStalePressure) != 0; }, 2));
  CHECK(r.world.time() - t0 == Approx(0.5).margin(0.11));  // pressure_timeout after the last sample
  CHECK(r.ctl.status().brake_on);
  CHECK(r.ctl.status().fault_text.find("component pressure") != std::string::npos);
  r.run(0.2);
  CHECK(r.world.winch_line_speed() == 0.0);
  r.hw.pressure_dropout = false;
  REQUIRE(r.run_until([&] { return r.ctl.status().faults == 0; }, 1));
  CHECK_FALSE(r.ctl.status().brake_on);
  CHECK(r.ctl.status().mode == Mode::Standby);
  r.run(10);
  CHECK(std::abs(r.depth() - 2.5) < 0.05);
}

TEST_CASE("lost winch feedback sets the brake and keeps what it last reported", "[winch][stale]") {
  Rig r(sea(0.5, 6.0, 5), dock_config());
  r.hw.wet = {"floater_port"};
  r.run(10);
  CHECK(r.ctl.status().faults == fault::kLeak);
  r.hw.feedback_dropout = true;
  REQUIRE(r.run_until([&] { return r.ctl.status().brake_on; }, 1));
  CHECK_FALSE(r.ctl.status().feedback_ok);
  CHECK(r.ctl.status().faults & fault::kLeak);  // not confirmed dry
  CHECK(r.ctl.status().fault_text.find("winch feedback") != std::string::npos);
  r.hw.feedback_dropout = false;
  REQUIRE(r.run_until([&] { return !r.ctl.status().brake_on; }, 1));
}

TEST_CASE("a latched vehicle is lifted to the protected position on its own", "[winch][retrieve]") {
  auto sc = sea(0.0);
  sc.current_ne = {0, 0}, sc.turbulence = 0;
  sc.vehicle_start = {0, 0, 4.0};
  Config c = dock_config();
  c.auto_retrieve = true;
  Rig r(sc, c);
  REQUIRE(r.ctl.command(cmd(Mode::Standby, 2.5, true, true)).accepted);
  // The vehicle hovers up to the magnet (as in the paper's MISSION_COMPLETE state).
  auto hold_under_magnet = [&] {
    sim::Setpoint sp;
    Eigen::Vector3d p = r.world.component_position();
    sp.value = {p.x(), p.y(), p.z() + r.world.geometry().magnet_z - r.world.vehicle_params().latch_plate.z(), 0};
    sp.max_speed = 0.2;
    r.world.set_setpoint(sp);
  };
  REQUIRE(r.run_until([&] {
    hold_under_magnet();
    return r.world.latched();
  }, 60));
  REQUIRE(r.run_until([&] { return r.ctl.status().mode == Mode::Retrieve; }, 3));
  CHECK(r.ctl.status().latched);
  REQUIRE(r.run_until([&] { return r.ctl.status().parked; }, 30));
  CHECK(r.world.payout() == Approx(0.8).margin(0.02));
  CHECK(r.ctl.status().brake_on);
  CHECK(r.world.latched());
}

namespace {

// FNV-1a of a transcript: the golden test below compares runs bit for bit.
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char ch : s) h = (h ^ ch) * 0x100000001b3ull;
  return h;
}

// A plant written here, not sim::World, so the golden value depends on the controller
// only: the drum follows the drive exactly, the component hangs `payout` below a heaving
// platform, pressure arrives at 10 Hz 30 ms late with a little deterministic noise, and
// the script below breaks one input at a time.
struct ScriptedPlant {
  double t = 0, payout = 2.4, v = 0;
  Feedback fb;
  std::optional<DepthSample> sample;
  int k = 0;
  static double heave(double t) { return 0.3 * std::sin(2 * M_PI * t / 7) + 0.1 * std::sin(2 * M_PI * t / 3.1); }
  static double heave_rate(double t) {
    return 0.3 * 2 * M_PI / 7 * std::cos(2 * M_PI * t / 7) + 0.1 * 2 * M_PI / 3.1 * std::cos(2 * M_PI * t / 3.1);
  }
  double depth() const { return payout + 0.1 - heave(t); }
  std::optional<Feedback> feedback() {
    if (t < 0.05) return std::nullopt;                          // not reporting yet
    if (t >= 62 && t < 63) return fb;                            // frozen: stale feedback
    fb.stamp = t;
    fb.payout = payout + (t >= 100 && t < 101 ? 2.0 : 0.0);      // an encoder glitch: over payout
    fb.line_speed = v;
    fb.line_pull = 300 + 50 * std::sin(t);
    if (t >= 45 && t < 46) fb.line_pull = 1600;                  // overload
    if (t >= 50 && t < 50.5) fb.line_pull = 10;                  // slack
    fb.platform_heave = heave(t);
    fb.platform_heave_rate = heave_rate(t);
    fb.kill_switch = t >= 55 && t < 57;
    fb.leaks = {false, t >= 70 && t < 72};
    fb.leak_names = {"electronics", "battery"};
    fb.latch_switch = fb.magnet_on = t >= 140;
    fb.battery_voltage = t >= 74 && t < 76 ? 21.5 : 24.0;
    fb.temperature = 12;
    return fb;
  }
  std::optional<DepthSample> depth_sample() {
    const bool dropout = t >= 66 && t < 67.5;
    if (k % 10 == 0 && !dropout) sample = DepthSample{t - 0.03, depth() + 0.01 * std::sin(17.3 * k)};
    return sample;
  }
  void advance(const Drive& d, double dt) {
    v = d.brake ? 0.0 : d.line_speed;
    payout += v * dt;
    t += dt;
    ++k;
  }
};

void record(std::string& out, double t, const Drive& d, const Status& st) {
  char b[640];
  std::snprintf(b, sizeof b, "%a %a %d%d%d%d %a | %d %a %a %a %a %a %d%d%d%d %x %d %d\n", t, d.line_speed, int(d.brake),
                int(d.magnet_on), int(d.beacon_on), int(d.leds_on), d.led_intensity, int(st.mode), st.component_depth,
                st.depth_estimate, st.target_depth, st.pressure_age, st.payout, int(st.latched), int(st.parked),
                int(st.brake_on), int(st.feedback_ok), st.faults, int(st.low_battery), int(st.beacon_on));
  out += b + st.fault_text + "\n";
}

}  // namespace

// Golden value: it changes only with a deliberate behaviour change. Last changed when the
// depth estimate became the HeaveEstimator's (platform from pressure minus payout, the
// feedback's heave rate as a measurement) and the loop learnt the drive's lag and the
// square-root approach to a far set-point (issue 11).
TEST_CASE("golden: the winch's drive, status and events are unchanged over a scripted run", "[winch][golden]") {
  Config c = dock_config();
  c.auto_retrieve = true;
  WinchController ctl(c, Mode::Standby, 2.5);
  ScriptedPlant plant;
  std::string out;
  auto result = [&](const CommandResult& r) { out += (r.accepted ? "accepted " : "refused ") + r.reason + "\n"; };
  auto cmd_led = [](Mode m, double depth) {
    Command c = cmd(m, depth);
    c.leds_on = true, c.led_intensity = 0.7;
    return c;
  };
  // Commands at 100 Hz step indices (exact times, no float drift in the script).
  const std::vector<std::pair<int, std::function<void()>>> script = {
      {500, [&] { result(ctl.command(cmd_led(Mode::Standby, 3.5))); }},
      {1500, [&] { result(ctl.command(cmd_led(Mode::Lower, 5.0))); }},
      {2800, [&] { result(ctl.command(cmd_led(Mode::Raise, 2.0))); }},
      {3800, [&] { result(ctl.set_target_depth(3.0)); }},
      {4200, [&] { result(ctl.command(cmd(Mode::Lower, 1.0))); }},
      {4201, [&] { Command x = cmd(Mode::Standby, 3.0); x.mode = 9; result(ctl.command(x)); }},
      {5600, [&] { result(ctl.command(cmd(Mode::Standby, 3.0))); }},  // kill switch still engaged
      {5601, [&] { result(ctl.set_beacon(true)); }},
      {5800, [&] { result(ctl.command(cmd_led(Mode::Standby, 3.0))); }},
      {7800, [&] { result(ctl.command(cmd(Mode::Lower, 7.9))); }},
      // RAISE to the platform after a depth hold: as recorded it is back in STANDBY at once
      // (the old target_ still counts as a depth to hold), it does not park at stow_payout.
      {9500, [&] { result(ctl.command(cmd(Mode::Raise, 0))); }},
      {11000, [&] { result(ctl.command(cmd(Mode::Stop, 0))); }},
      {12000, [&] { result(ctl.command(cmd(Mode::Standby, 2.5))); }},
      {14500, [&] { result(ctl.command(cmd(Mode::Retrieve, 0))); }},
      {17000, [&] { result(ctl.set_magnet(false)); }},
  };
  size_t next = 0;
  for (int i = 0; i < 18000; ++i) {
    while (next < script.size() && script[next].first == i) script[next++].second();
    const double now = i * 0.01;
    plant.t = now;
    const Drive d = ctl.step(now, plant.feedback(), plant.depth_sample());
    record(out, now, d, ctl.status());
    for (const std::string& e : ctl.take_events()) out += e + "\n";
    plant.advance(d, 0.01);
  }
  if (std::getenv("GOLDEN_DUMP")) std::printf("%s", out.c_str());
  INFO(out.size() << " bytes of transcript, digest 0x" << std::hex << fnv1a(out));
  CHECK(fnv1a(out) == 0x3ba5c123a609eb7eull);
}
