#pragma once
// The simulator's dock-hardware adapter: winch_controller::WinchHardware on the
// simulator's plant in the same process (sim::World), for the evaluation
// (`dockline eval winch`) and the unit tests. The same plant, feedback and sensors as the
// sim::World component gives over DDS, without the transport: the Bar02's readings when
// they are ready (stamped with their measurement time), the platform motion sensor's
// output in the feedback when the plant has one (NaN without). It lives
// with the simulator: the dock's controller never includes or links anything of it.
#include <cmath>
#include <string>
#include <vector>

#include "dockline/sim/world.hpp"
#include "dockline/winch_controller/winch_controller.hpp"

namespace dockline::sim {

class WinchWorldHardware : public winch_controller::WinchHardware {
 public:
  explicit WinchWorldHardware(World& w) : w_(w) {}

  // The dock's discrete inputs (the sim component's runtime parameters in SIL).
  bool kill_switch = false;
  std::vector<std::string> wet;  // of floater_port, floater_stbd, component, electronics
  double battery_voltage = 25.2;
  bool pressure_dropout = false;  // the component's pressure sensor stops answering
  bool feedback_dropout = false;  // the drum's feedback link stops (the last reading stays)

  std::optional<winch_controller::Feedback> feedback() override {
    if (feedback_dropout) return last_feedback_;
    auto& f = last_feedback_.emplace();
    f.stamp = w_.time();
    f.payout = w_.payout();
    f.line_speed = w_.winch_line_speed();
    f.line_pull = w_.line_pull();
    const auto& m = w_.platform_motion();  // up positive, as dock.idl
    f.platform_heave = m ? m->heave : std::nan("");
    f.platform_heave_rate = m ? m->heave_rate : std::nan("");
    f.latch_switch = w_.latched();
    f.magnet_on = w_.magnet_on();
    f.kill_switch = kill_switch;
    for (const char* c : {"floater_port", "floater_stbd", "component", "electronics"}) {
      f.leak_names.emplace_back(c);
      bool is_wet = false;
      for (auto& x : wet) is_wet = is_wet || x == c;
      f.leaks.push_back(is_wet);
    }
    f.battery_voltage = battery_voltage;
    f.temperature = 24.0;
    return f;
  }

  std::optional<winch_controller::DepthSample> depth() override {
    // The Bar02 model's newest reading, once it is ready.
    const auto& r = w_.component_pressure();
    if (!pressure_dropout && r && (!last_ || r->stamp > last_->stamp)) last_ = winch_controller::DepthSample{r->stamp, r->depth};
    return last_;
  }

  void drive(const winch_controller::Drive& d) override {
    last_drive = d;
    w_.set_winch_brake(d.brake);
    w_.set_winch_speed(d.brake ? 0.0 : d.line_speed);
    w_.set_magnet(d.magnet_on);
    w_.set_beacon(d.beacon_on);
  }

  winch_controller::Drive last_drive;

 private:
  World& w_;
  std::optional<winch_controller::DepthSample> last_;
  std::optional<winch_controller::Feedback> last_feedback_;
};

}  // namespace dockline::sim
