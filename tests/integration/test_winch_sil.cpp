// The dock's winch in SIL over real DDS: the simulator and bringup/dock.launch.yaml as
// separate processes (tests/data/winch_sil.launch.yaml), the dock with the paper's sensor
// only (the component's Bar02; no platform motion sensor). STANDBY holds the depth, a
// winch/command and a runtime parameter move it, a bad command is refused, and the
// simulated kill switch (`dockline param set /sim/world kill_switch true`) stops the drum.
#include <catch2/catch.hpp>

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
namespace m = topics::m;

namespace {

struct Sample {
  double t;  // [s] sim time
  uint8_t mode;
  double depth, target, line_speed, heave;
  uint32_t faults;
  bool brake;
  std::string text;
};

int param_set(const std::string& node, const std::string& name, const std::string& value, std::string* out = nullptr) {
  Child c({dockline_bin(), "param", "set", node, name, value}, product_plugin_env());
  auto rc = c.wait_exit(20);
  if (out) *out = c.output();
  return rc.value_or(-1);
}

}  // namespace

TEST_CASE("the winch holds depth, follows commands and stops on the kill switch over DDS", "[winch][sil]") {
  Child l({dockline_bin(), "launch", source_dir() + "/tests/data/winch_sil.launch.yaml", "speed:=2.0"}, product_plugin_env());
  Executor e("obs", Runtime::get().clock());
  std::mutex mx;
  std::vector<Sample> st;
  std::shared_ptr<const m::DockHealth> health;
  Subscription<m::WinchStatus> s("/dock/winch/status", topics::kWinchStatus.qos, e, [&](const MsgPtr<m::WinchStatus>& w) {
    std::lock_guard lk(mx);
    st.push_back({static_cast<double>(w->header.stamp_ns) * 1e-9, w->mode, w->component_depth, w->target_depth,
                  w->line_speed, w->platform_heave, w->faults, static_cast<bool>(w->brake_on), std::string(get_string(w->fault_text))});
  });
  Subscription<m::DockHealth> h("/dock/health", topics::kDockHealth.qos, e, [&](const MsgPtr<m::DockHealth>& p) {
    std::lock_guard lk(mx);
    health = p;
  });
  Publisher<m::WinchCommand> cmd("/dock/winch/command", topics::kWinchCommand.qos);
  e.start_thread();
  auto last = [&] {
    std::lock_guard lk(mx);
    return st.empty() ? Sample{} : st.back();
  };
  auto settled_at = [&](double depth, double tol = 0.03) {
    auto x = last();
    return !st.empty() && x.mode == dockline_msgs_msg_dds__WinchCommand__MODE_STANDBY && x.faults == 0 &&
           x.target == depth && std::abs(x.depth - depth) < tol;
  };

  // STANDBY from the start (start_mode standby): pulls in the start offset (the platform's
  // heave at t = 0), then holds 2.5 m; scored over 15 s of sim time after 5 s more.
  REQUIRE(wait_until([&] { return settled_at(2.5, 0.01); }, 60));
  const double t0 = last().t + 5;
  REQUIRE(wait_until([&] { return last().t > t0 + 15; }, 60));
  const double t1 = t0 + 15;
  {
    std::lock_guard lk(mx);
    double max_err = 0, e2 = 0, h2 = 0, n = 0, faulted = 0;
    for (auto& x : st)
      if (x.t > t0 && x.t <= t1) {
        max_err = std::max(max_err, std::abs(x.depth - 2.5));
        e2 += (x.depth - 2.5) * (x.depth - 2.5);
        h2 += x.heave * x.heave, n += 1;
        if (x.faults) faulted += 1;
      }
    INFO("max depth error " << max_err << " m, rms " << std::sqrt(e2 / n) << " m, platform heave rms "
                            << std::sqrt(h2 / n) << " m, steps with a fault " << faulted << " of " << n);
    // The status depth is the Bar02's reading (2 mm noise) and the dock has only that
    // sensor (dock_sensors: pressure). Uncompensated the component would heave with the
    // platform (rms about 0.04 m, peaks about ±0.1 m); in this small, short sea (Hs 0.2 m,
    // Tp 5 s) the pressure-only loop has a noise floor of about 1 cm rms (`dockline eval
    // winch --hs 0.2 --tp 5`: about 80 % removed), so at least half is asked for here.
    CHECK(std::sqrt(e2 / n) < 0.5 * std::sqrt(h2 / n));
    CHECK(max_err < 0.06);
    // Simulated time runs faster than the wall clock: on a loaded machine a late sample can
    // trip the (simulated-time) staleness limits for a step; that must stay rare.
    CHECK(faulted < 0.02 * n);
    CHECK(std::sqrt(h2 / n) > 0.02);  // the default sea heaves the platform (Hs 0.2 m), as the controller estimates it
  }

  // A command over DDS lowers the component.
  REQUIRE(cmd.wait_for_readers(1, 20));
  auto c = make_msg<m::WinchCommand>();
  c->mode = dockline_msgs_msg_dds__WinchCommand__MODE_LOWER;
  c->target_depth = 3.5;
  c->magnet_on = true, c->beacon_on = true;
  set_string(c->client, "test_winch_sil");
  cmd.publish(c);
  REQUIRE(wait_until([&] { return settled_at(3.5); }, 60));

  // The depth set-point as a runtime parameter (the ESP32's WiFi set-point, paper §2.1).
  REQUIRE(param_set("/dock/winch_controller", "target_depth", "3.0") == 0);
  REQUIRE(wait_until([&] { return settled_at(3.0); }, 60));
  std::string out;
  CHECK(param_set("/dock/winch_controller", "target_depth", "9.0", &out) != 0);
  INFO(out);
  CHECK(out.find("beyond max_depth 8.00 m") != std::string::npos);  // the schema's range passes it; the limit does not

  // A command beyond the limits is refused with its reason in the status; nothing moves.
  auto bad = make_msg<m::WinchCommand>();
  bad->mode = dockline_msgs_msg_dds__WinchCommand__MODE_STANDBY;
  bad->target_depth = 20.0;
  set_string(bad->client, "test_winch_sil");
  cmd.publish(bad);
  REQUIRE(wait_until([&] { return last().text.find("beyond max_depth") != std::string::npos; }, 20));
  CHECK(last().target == 3.0);

  // The kill switch: drum stopped, brake set, FAULT_KILL reported.
  REQUIRE(param_set("/sim/world", "kill_switch", "true") == 0);
  REQUIRE(wait_until([&] {
    auto x = last();
    return (x.faults & dockline_msgs_msg_dds__WinchStatus__FAULT_KILL) && x.brake && x.line_speed == 0.0 &&
           x.mode == dockline_msgs_msg_dds__WinchCommand__MODE_STOP;
  }, 20));
  CHECK(last().text.find("kill switch") != std::string::npos);
  REQUIRE(wait_until([&] {
    std::lock_guard lk(mx);
    return health && health->kill_switch_engaged;
  }, 20));

  e.stop();
  l.signal(SIGINT);
  CHECK(l.wait_exit(20) == 0);
}
