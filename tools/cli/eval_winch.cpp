// eval winch: the winch controller holding the docking component in a seeded sea, in
// process on the simulator's plant (sim::World, 100 Hz on simulated time, the component's
// pressure sampled at 10 Hz with its noise), with the limits and tuning of
// bringup/dock.launch.yaml. Then the kill switch is thrown while the drum runs fast.
// Prints a table and one key=value line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
  const std::string launch =
      a.option("--launch").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/bringup/dock.launch.yaml");
  a.no_more_options();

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
  sim::World world(sc);
  sim::WinchWorldHardware hw(world, 10.0);  // the SIL component pressure rate
  std::unique_ptr<wc::WinchController> ctl;
  try {
    ctl = std::make_unique<wc::WinchController>(cfg, wc::Mode::Standby, target);
  } catch (const std::invalid_argument& e) {
    throw Error(launch + ": " + e.what());
  }

  const double dt = 0.01, settle = 30.0;  // [s] the first 30 s are not scored (the integrator settles)
  Stats heave, resid, speed_abs;
  double max_err = 0, max_pull = 0, min_pull = 1e9, max_speed = 0;
  long fault_steps = 0, steps = 0;
  while (world.time() < settle + duration) {
    ctl->tick(world.time(), hw);
    world.step(dt);
    if (world.time() < settle) continue;
    const double err = world.component_position().z() - target;
    heave.add(world.platform_heave());
    resid.add(err);
    max_err = std::max(max_err, std::abs(err));
    max_pull = std::max(max_pull, world.line_pull());
    min_pull = std::min(min_pull, world.line_pull());
    max_speed = std::max(max_speed, std::abs(world.winch_line_speed()));
    speed_abs.add(std::abs(world.winch_line_speed()));
    ++steps;
    if (ctl->status().faults) ++fault_steps;
  }

  // Kill switch: thrown right after a control step (the worst case: one full loop period
  // before the controller sees it) while the drum runs at least at the mean + 2 sigma speed.
  const double kill_speed = std::min(speed_abs.mean() + 2 * speed_abs.stdev(), 0.9 * max_speed);
  double t_kill = NAN, t_stop = NAN, kill_pull = 0, speed_at_kill = 0;
  const double t_end = world.time() + 120.0;
  while (world.time() < t_end && std::isnan(t_stop)) {
    ctl->tick(world.time(), hw);
    if (std::isnan(t_kill) && std::abs(world.winch_line_speed()) >= kill_speed) {
      hw.kill_switch = true;
      t_kill = world.time();
      speed_at_kill = world.winch_line_speed();
    }
    world.step(dt);
    if (!std::isnan(t_kill)) {
      kill_pull = std::max(kill_pull, world.line_pull());
      if (world.winch_line_speed() == 0.0) t_stop = world.time();
    }
  }
  const bool kill_fault = ctl->status().faults & wc::fault::kKill;
  const double kill_ms = std::isnan(t_stop) ? NAN : (t_stop - t_kill) * 1e3;
  const double removed = 100.0 * (1.0 - resid.stdev() / heave.stdev());

  std::printf("sea: Hs %.2f m, Tp %.1f s, seed %.0f; %.0f s scored after %.0f s settling; target %.2f m\n", hs, tp, seed,
              duration, settle, target);
  std::printf("%-34s %10s\n", "quantity", "value");
  std::printf("%-34s %10.3f\n", "platform heave std [m]", heave.stdev());
  std::printf("%-34s %10.4f\n", "component depth error std [m]", resid.stdev());
  std::printf("%-34s %10.4f\n", "component depth error mean [m]", resid.mean());
  std::printf("%-34s %10.3f\n", "component depth error max [m]", max_err);
  std::printf("%-34s %10.1f\n", "heave removed [%]", removed);
  std::printf("%-34s %10.3f\n", "line speed max [m/s]", max_speed);
  std::printf("%-34s %10.1f\n", "line pull min, holding [N]", min_pull);
  std::printf("%-34s %10.1f\n", "line pull max, holding [N]", max_pull);
  std::printf("%-34s %10.1f\n", "steps with a fault, holding [%]", steps ? 100.0 * fault_steps / steps : 0.0);
  std::printf("%-34s %10.3f\n", "line speed at kill [m/s]", speed_at_kill);
  std::printf("%-34s %10.1f\n", "kill to drum stopped [ms]", kill_ms);
  std::printf("%-34s %10.1f\n", "line pull max, kill stop [N]", kill_pull);
  std::printf("%-34s %10s\n", "FAULT_KILL reported", kill_fault ? "yes" : "no");
  std::printf("eval-winch heave_std_m=%.3f residual_std_m=%.4f heave_removed_pct=%.1f max_line_pull_n=%.1f kill_stop_ms=%.0f\n",
              heave.stdev(), resid.stdev(), removed, std::max(max_pull, kill_pull), kill_ms);
  return 0;
}

}  // namespace dockline::cli
