// eval winch: the winch controller holding the docking component in a seeded sea, in
// process on the simulator's dock plant (sim::World at 500 Hz on simulated time: drive lag
// and limits, elastic cable, the component's Bar02 at 10 Hz with its conversion delay,
// noise and quantisation, and with --sensors pressure+imu a platform motion sensor with
// noise, drifting bias and latency), the controller at 100 Hz with the limits and tuning of
// bringup/dock.launch.yaml. Heave removed is scored on the TRUE component depth against
// the platform's true heave; the controller sees only its sensors. Then the kill switch is
// thrown five times while the drum runs fast, at five phases of the control period:
// kill_brake_ms is input to the controller's brake command (the step that issues it, plus
// that step's compute time on this machine), kill_stop_ms input to the drum standing still
// (the modelled brake: engagement delay, then its deceleration). Worst of the five each.
// Prints a table and one key=value line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cli.hpp"
#include "dockline/bringup/launch.hpp"
#include "dockline/base/error.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/sim/world.hpp"
#include "dockline/winch_controller/winch_controller.hpp"
#include "dockline/sim/winch_hardware.hpp"

namespace dockline::cli {

namespace {

namespace wc = winch_controller;

struct Stats {
  double n = 0, sum = 0, sum2 = 0;
  void add(double x) { n += 1, sum += x, sum2 += x * x; }
  double mean() const { return n > 0 ? sum / n : NAN; }
  double stdev() const { return n > 1 ? std::sqrt(std::max(0.0, sum2 / n - mean() * mean())) : NAN; }
};

// The winch controller's parameters as dock.launch.yaml sets them.
std::map<std::string, double> dock_params(const std::string& launch_file) {
  bringup::LoadOptions o;
  o.check_components = false;  // the component's plugin is not loaded here; the library checks the values
  auto plan = bringup::load_launch(launch_file, o);
  for (auto& p : plan.processes)
    for (auto& c : p.components) {
      if (c.type != "winch_controller::WinchController") continue;
      std::map<std::string, double> v;
      for (auto& a : c.params) {
        if (!a.value.IsScalar()) continue;
        const std::string s = a.value.Scalar();
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (s == "true" || s == "false") v[a.name] = s == "true" ? 1.0 : 0.0;
        else if (!s.empty() && end && *end == 0) v[a.name] = x;  // numbers; strings (start_mode) are not the library's
      }
      return v;
    }
  throw Error(launch_file + ": no winch_controller::WinchController component");
}

}  // namespace

int eval_winch(Args& a) {
  const double hs = a.number("--hs", 1.25, 0, 6);
  const double tp = a.number("--tp", 6.0, 2, 20);
  const double duration = a.number("--duration", 300, 10, 36000);
  const double seed = a.number("--seed", 1, 0, 1e12);
  const std::string sensors = a.option("--sensors").value_or("pressure");
  const bool wave_pressure = a.flag("--wave-pressure");
  const std::string launch =
      a.option("--launch").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/bringup/dock.launch.yaml");
  a.no_more_options();
  if (sensors != "pressure" && sensors != "pressure+imu")
    throw Error("--sensors: '" + sensors + "' is not one of pressure, pressure+imu");

  auto sc = sim::load_scenario(std::string(DOCKLINE_SOURCE_DIR) + "/config/scenarios/default.yaml");
  sc.wave_hs = hs, sc.wave_tp = tp, sc.seed = static_cast<uint64_t>(seed);
  auto params = dock_params(launch);
  wc::Config cfg;
  try {
    cfg = wc::config_from([&](const std::string& n) -> std::optional<double> {
      auto it = params.find(n);
      if (it == params.end()) return std::nullopt;
      return it->second;
    });
  } catch (const std::invalid_argument& e) {
    throw Error(launch + ": " + e.what());
  }
  const double target = sc.component_depth;
  sim::DockPlantParams dp;
  dp.motion_sensor = sensors == "pressure+imu";
  dp.bar02_wave_pressure = wave_pressure;
  sim::World world(sc, {}, {}, dp);
  sim::WinchWorldHardware hw(world);
  std::unique_ptr<wc::WinchController> ctl;
  try {
    ctl = std::make_unique<wc::WinchController>(cfg, wc::Mode::Standby, target);
  } catch (const std::invalid_argument& e) {
    throw Error(launch + ": " + e.what());
  }

  // The plant at 500 Hz, the controller every 5th step (100 Hz, as control_rate).
  const double dt = 0.002, settle = 30.0;  // [s] the first 30 s are not scored (the integrator settles)
  const int per_tick = 5;
  long iter = 0;
  double tick_s = 0;  // [s] compute time of the last tick (this machine)
  wc::Drive last_drive;
  auto step = [&](const std::function<void(long)>& after_tick = {}) {
    if (iter % per_tick == 0) {
      const auto t0 = std::chrono::steady_clock::now();
      last_drive = ctl->step(world.time(), hw.feedback(), hw.depth());
      tick_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      hw.drive(last_drive);
    }
    if (after_tick) after_tick(iter);
    world.step(dt);
    ++iter;
  };
  Stats heave, resid, est_err, speed_abs;
  double max_err = 0, max_pull = 0, min_pull = 1e9, max_speed = 0;
  long fault_steps = 0, steps = 0;
  while (world.time() < settle + duration) {
    step();
    if (world.time() < settle) continue;
    const double err = world.component_position().z() - target;
    heave.add(world.platform_heave());
    resid.add(err);
    if (std::isfinite(ctl->status().depth_estimate)) est_err.add(ctl->status().depth_estimate - world.component_position().z());
    max_err = std::max(max_err, std::abs(err));
    max_pull = std::max(max_pull, world.line_pull());
    min_pull = std::min(min_pull, world.line_pull());
    max_speed = std::max(max_speed, std::abs(world.winch_line_speed()));
    speed_abs.add(std::abs(world.winch_line_speed()));
    ++steps;
    if (ctl->status().faults) ++fault_steps;
  }

  // Kill switch, five times: thrown `phase` plant steps after a control step while the drum
  // runs at least at the mean + 2 sigma speed; between throws released, commanded back to
  // STANDBY and resettled.
  const double kill_speed = std::min(speed_abs.mean() + 2 * speed_abs.stdev(), 0.9 * max_speed);
  double brake_ms = 0, stop_ms = 0, kill_pull = 0, speed_at_kill = 0;
  int kills = 0;
  bool kill_fault = true;
  for (int phase = 0; phase < per_tick; ++phase) {
    double t_kill = NAN, t_brake = NAN, t_stop = NAN;
    const double t_end = world.time() + 120.0;
    while (world.time() < t_end && std::isnan(t_stop)) {
      step([&](long i) {
        if (!std::isnan(t_kill) && std::isnan(t_brake) && i % per_tick == 0 && last_drive.brake)
          t_brake = world.time() + tick_s;
        if (std::isnan(t_kill) && i % per_tick == phase && std::abs(world.winch_line_speed()) >= kill_speed) {
          hw.kill_switch = true;
          t_kill = world.time();
          speed_at_kill = std::max(speed_at_kill, std::abs(world.winch_line_speed()));
        }
      });
      if (!std::isnan(t_kill)) {
        kill_pull = std::max(kill_pull, world.line_pull());
        if (world.winch_line_speed() == 0.0) t_stop = world.time();
      }
    }
    if (std::isnan(t_stop) || std::isnan(t_brake)) continue;
    ++kills;
    brake_ms = std::max(brake_ms, (t_brake - t_kill) * 1e3);
    stop_ms = std::max(stop_ms, (t_stop - t_kill) * 1e3);
    kill_fault = kill_fault && (ctl->status().faults & wc::fault::kKill);
    hw.kill_switch = false;
    for (int k = 0; k < 2 * per_tick; ++k) step();
    wc::Command c;
    c.mode = static_cast<uint8_t>(wc::Mode::Standby);
    c.target_depth = target;
    c.client = "eval winch";
    ctl->command(c);
    const double t_settled = world.time() + 30.0;
    while (world.time() < t_settled) step();
  }
  const double kill_brake_ms = kills == per_tick ? brake_ms : NAN, kill_stop_ms = kills == per_tick ? stop_ms : NAN;
  const double removed = 100.0 * (1.0 - resid.stdev() / heave.stdev());

  std::printf("sea: Hs %.2f m, Tp %.1f s, seed %.0f; %.0f s scored after %.0f s settling; target %.2f m\n", hs, tp, seed,
              duration, settle, target);
  std::printf("dock sensors: %s%s; scored on the true component depth\n", sensors.c_str(),
              wave_pressure ? " (the waves' dynamic pressure reaches the Bar02)" : "");
  std::printf("%-36s %10s\n", "quantity", "value");
  std::printf("%-36s %10.3f\n", "platform heave std [m]", heave.stdev());
  std::printf("%-36s %10.4f\n", "component depth error std [m]", resid.stdev());
  std::printf("%-36s %10.4f\n", "component depth error mean [m]", resid.mean());
  std::printf("%-36s %10.3f\n", "component depth error max [m]", max_err);
  std::printf("%-36s %10.1f\n", "heave removed [%]", removed);
  std::printf("%-36s %10.4f\n", "controller's depth estimate err std [m]", est_err.stdev());
  std::printf("%-36s %10.3f\n", "line speed max [m/s]", max_speed);
  std::printf("%-36s %10.1f\n", "line pull min, holding [N]", min_pull);
  std::printf("%-36s %10.1f\n", "line pull max, holding [N]", max_pull);
  std::printf("%-36s %10.1f\n", "steps with a fault, holding [%]", steps ? 100.0 * fault_steps / steps : 0.0);
  std::printf("%-36s %10d\n", "kill switch throws", kills);
  std::printf("%-36s %10.3f\n", "line speed at kill, max [m/s]", speed_at_kill);
  std::printf("%-36s %10.1f\n", "kill to brake command, worst [ms]", kill_brake_ms);
  std::printf("%-36s %10.1f\n", "kill to drum stopped, worst [ms]", kill_stop_ms);
  std::printf("%-36s %10.1f\n", "line pull max, kill stops [N]", kill_pull);
  std::printf("%-36s %10s\n", "FAULT_KILL reported", kills && kill_fault ? "yes" : "no");
  std::printf("eval-winch sensors=%s heave_std_m=%.3f residual_std_m=%.4f heave_removed_pct=%.1f max_line_pull_n=%.1f "
              "kill_brake_ms=%.1f kill_stop_ms=%.0f\n",
              sensors.c_str(), heave.stdev(), resid.stdev(), removed, std::max(max_pull, kill_pull), kill_brake_ms,
              kill_stop_ms);
  return 0;
}

}  // namespace dockline::cli
