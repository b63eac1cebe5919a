// Scenario validation, world physics and the sensor scenes of the simulator.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "dockline/base/error.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/sim/world.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::sim;
using dockline::testing::TempDir;

namespace {
std::string scen(const std::string& name) { return dockline::testing::source_dir() + "/config/scenarios/" + name; }
std::string error_of(const TempDir& d, const std::string& text) {
  try {
    load_scenario(d.write("s.yaml", text));
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}
Scenario calm() {
  Scenario s;
  s.vehicle_start = {-10, 0, 3};
  return s;
}
}  // namespace

TEST_CASE("the shipped scenarios load with the paper's numbers", "[sim][scenario]") {
  auto d = load_scenario(scen("default.yaml"));
  CHECK(d.vehicle_start == Eigen::Vector3d(-50, 0, 3));  // 50 m in front, 3 m deep (paper 5.1)
  CHECK(d.component_depth == 2.5);
  auto p = load_scenario(scen("pool.yaml"));
  CHECK(p.pool);
  CHECK(p.pool_length == 9.0);
  CHECK(p.pool_width == 3.0);
  CHECK(p.pool_depth == 2.8);
  CHECK(p.component_depth == 1.5);
  auto s = load_scenario(scen("sea.yaml"));
  CHECK(s.component_depth == 4.5);
  CHECK(s.vehicle_start.z() == 3.0);
  CHECK(s.sonar_noise > d.sonar_noise);
}

TEST_CASE("malformed scenarios name the file, line and key", "[sim][scenario]") {
  TempDir d;
  CHECK_THAT(error_of(d, "vehicle:\n  start: {north: far}\n"),
             Catch::Contains("s.yaml:2: scenario: vehicle.start.north: expected double, got 'far'"));
  CHECK_THAT(error_of(d, "waves:\n  hs: 9\n"), Catch::Contains("s.yaml:2: scenario: waves.hs: value 9.0 is above the maximum 4.0"));
  CHECK_THAT(error_of(d, "dock:\n  depth: 3\n"), Catch::Contains("s.yaml:2: scenario: unknown parameter 'dock.depth'"));
  CHECK_THAT(error_of(d, "a: [1, 2\n"), Catch::Contains("YAML syntax error"));
  CHECK_THAT(error_of(d, "dock: {component_depth: 9, cable_length: 5}\n"), Catch::Contains("deeper than the cable"));
  CHECK_THAT(error_of(d, "distractors: {floaters: [1, 2, 3]}\n"), Catch::Contains("odd count"));
  CHECK_THAT(error_of(d, "- 1\n"), Catch::Contains("a scenario is a map"));
}

TEST_CASE("with no setpoint the slightly buoyant vehicle rises", "[sim][world]") {
  World w(calm());
  for (int i = 0; i < 3000; ++i) w.step(0.01);
  CHECK(w.vehicle().p.z() < 2.5);  // ~4 cm/s: 1.5 N of buoyancy against the heave drag
}

TEST_CASE("the pilot reaches a world waypoint and holds depth", "[sim][world]") {
  World w(calm());
  Setpoint sp;
  sp.value = {0, 5, 4, M_PI / 2};
  w.set_setpoint(sp);
  for (int i = 0; i < 9000; ++i) {
    if (i % 50 == 0) w.set_setpoint(sp);  // re-sent like a guidance node does
    w.step(0.01);
  }
  CHECK((w.vehicle().p - Eigen::Vector3d(0, 5, 4)).norm() < 0.1);
  CHECK(std::abs(w.vehicle().yaw - M_PI / 2) < 0.05);
}

TEST_CASE("speed never exceeds 3 knots", "[sim][world]") {
  World w(calm());
  Setpoint sp;
  sp.value = {200, 0, 3, 0};
  w.set_setpoint(sp);
  double vmax = 0;
  for (int i = 0; i < 6000; ++i) {
    if (i % 50 == 0) w.set_setpoint(sp);
    w.step(0.01);
    vmax = std::max(vmax, w.vehicle().v.norm());
  }
  CHECK(vmax <= 1.55);
  CHECK(vmax > 1.3);
}

TEST_CASE("a higher-priority request wins over a lower one", "[sim][world]") {
  World w(calm());
  Setpoint normal, safety;
  normal.value = {0, 0, 3, 0};
  normal.priority = 10;
  safety.is_velocity = true;
  safety.value = {0, 0, -0.3, 0};  // go up
  safety.priority = 50;
  for (int i = 0; i < 1000; ++i) {
    w.set_setpoint(safety);
    w.set_setpoint(normal);
    w.step(0.01);
  }
  CHECK(w.vehicle().p.z() < 1.0);
}

TEST_CASE("the controller releases its thrusters when the safety supervisor falls silent", "[sim][world][safety]") {
  // Guidance holds the vehicle at 4 m; the supervisor is heard for 20 s, then dies.
  World w(calm());
  w.set_supervisor_timeout(3.0);
  Setpoint hold;
  hold.value = {-10, 5, 4, 0};  // clear of the dock
  for (int i = 0; i < 2000; ++i) {
    if (i % 10 == 0) w.set_setpoint(hold);
    if (i % 50 == 0) w.supervisor_heard();
    w.step(0.01);
  }
  CHECK_FALSE(w.supervisor_lost());
  CHECK(std::abs(w.vehicle().p.z() - 4.0) < 0.2);
  for (int i = 0; i < 40000; ++i) {
    if (i % 10 == 0) w.set_setpoint(hold);  // guidance still asks to stay down
    w.step(0.01);
  }
  CHECK(w.supervisor_lost());
  CHECK(w.vehicle().p.z() < 1.0);  // buoyancy alone took it up, against guidance's request
  // The supervisor back: the controller obeys again.
  for (int i = 0; i < 9000; ++i) {
    if (i % 10 == 0) w.set_setpoint(hold), w.supervisor_heard();
    w.step(0.01);
  }
  CHECK_FALSE(w.supervisor_lost());
  CHECK(std::abs(w.vehicle().p.z() - 4.0) < 0.3);
}

TEST_CASE("a controller that never heard a supervisor is not held to one", "[sim][world][safety]") {
  World w(calm());
  w.set_supervisor_timeout(3.0);
  Setpoint hold;
  hold.value = {-10, 5, 4, 0};  // clear of the dock
  for (int i = 0; i < 6000; ++i) {
    if (i % 10 == 0) w.set_setpoint(hold);
    w.step(0.01);
  }
  CHECK_FALSE(w.supervisor_lost());
  CHECK(std::abs(w.vehicle().p.z() - 4.0) < 0.2);
}

TEST_CASE("waves heave the platform with the significant height asked for", "[sim][world]") {
  Scenario s = calm();
  s.wave_hs = 1.0;
  s.wave_tp = 6;
  World w(s);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int i = 0; i < 60000; ++i) {
    w.step(0.01);
    double h = w.platform_heave();
    sum += h, sum2 += h * h, ++n;
  }
  double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  CHECK(4 * sd == Approx(1.0).epsilon(0.25));  // Hs = 4 sigma
  // With the payout fixed (the cable's static stretch below it) the component follows the platform.
  CHECK(w.payout() == Approx(s.component_depth - w.dock_params().component_weight * w.payout() / w.dock_params().cable_ea));
  CHECK(w.component_position().z() - w.platform_position().z() == Approx(s.component_depth).margin(0.01));
}

TEST_CASE("the vehicle rising under the magnet latches", "[sim][world]") {
  Scenario s = calm();
  s.vehicle_start = {0, 0, s.component_depth + 0.25 + 0.4};
  World w(s);
  Setpoint sp;
  sp.value = {0, 0, 0, 0};
  sp.disable = {false, false, true, false};  // vertical thruster off: buoyancy lifts it
  for (int i = 0; i < 3000 && !w.latched(); ++i) {
    if (i % 50 == 0) w.set_setpoint(sp);
    w.step(0.01);
  }
  REQUIRE(w.latched());
  CHECK(w.contact());
  CHECK(w.max_contact_speed() < 0.3);
}

TEST_CASE("a hull striking the component is a contact with its speed", "[sim][world]") {
  Scenario s = calm();
  s.vehicle_start = {-3, 0, s.component_depth};
  World w(s);
  Setpoint sp;
  sp.is_velocity = true;
  sp.value = {0.5, 0, 0, 0};
  for (int i = 0; i < 2000 && w.max_contact_speed() == 0; ++i) {
    w.set_setpoint(sp);
    w.step(0.01);
  }
  CHECK(w.max_contact_speed() == Approx(0.5).margin(0.1));
}

TEST_CASE("the docking component appears in the sonar at its range and bearing", "[sim][scene]") {
  Scenario s = calm();
  s.sonar_noise = 0;
  FlsSceneBuilder b(s, DockGeometry{});
  FlsConfig c;
  c.stripe_count = 0;
  c.spikes_per_ping = 0;
  c.dvl_burst_probability = 0;
  FlsModel fls(c);
  WorldPoses w;
  w.vehicle_p = {-20, -5, 2.5};       // 20 m south, 5 m west of the component at 2.5 m
  w.component_p = {0, 0, 2.5};
  w.platform_p = {0, 0, -60};  // platform out of the fan: only the component is seen
  SensorMount m{{0, 0, 0}, 0};
  FlsScene scene;
  b.build(w, m, scene);
  cv::Mat img;
  fls.render_clean(scene, img);
  double mx;
  cv::Point at;
  cv::minMaxLoc(img, nullptr, &mx, nullptr, &at);
  const double r = std::hypot(20.0, 5.0), az = std::atan2(5.0, 20.0);
  CHECK(std::abs(at.y - fls.bin_of(r)) <= 3);
  CHECK(std::abs(at.x - fls.beam_of(az)) <= 2);
}

TEST_CASE("the camera scene puts the component straight ahead when the vehicle faces it", "[sim][scene]") {
  WorldPoses w;
  w.vehicle_p = {-2, 0, 2.5};
  w.component_p = {0, 0, 2.5};
  SensorMount m{{0, 0, 0}, 0};
  auto cs = build_camera_scene(calm(), DockGeometry{}, w, m);
  Eigen::Vector3d t = cs.T_cam_comp.translation();
  CHECK(t.z() == Approx(2.0));   // forward
  CHECK(t.x() == Approx(0.0).margin(1e-9));
  CHECK(t.y() == Approx(0.0).margin(1e-9));
  CHECK(cs.up_cam.y() == Approx(-1.0));  // up is -y in the optical frame
  CHECK(cs.camera_depth == Approx(2.5));
}

TEST_CASE("the winch plant pays out at the commanded speed and moves the component", "[sim][world]") {
  Scenario s = calm();
  World w(s);
  const double z0 = w.component_position().z();
  w.set_winch_speed(0.2);
  for (int i = 0; i < 500; ++i) w.step(0.01);  // 5 s, including the 0.2 s ramp
  CHECK(w.payout() - s.component_depth == Approx(0.98).margin(0.03));
  CHECK(w.component_position().z() - z0 == Approx(0.98).margin(0.03));
  CHECK(w.line_pull() == Approx(60.0).margin(1.0));
  w.set_winch_speed(-5.0);  // clamped to the drum's 1 m/s
  for (int i = 0; i < 100; ++i) w.step(0.01);
  CHECK(w.winch_line_speed() == Approx(-1.0).margin(0.02));
  CHECK(w.winch_line_speed() >= -1.0);
}

TEST_CASE("the drum drive follows a speed command with its lag and slew limit", "[sim][world][winch]") {
  World w(calm());
  const DockPlantParams& dp = w.dock_params();
  w.set_winch_speed(0.1);  // small: the first-order lag, not the slew limit (0.1 / 0.1 s = 1 m/s^2 < 2)
  for (int i = 0; i < 1000; ++i) w.step(0.0001);  // one time constant
  CHECK(w.winch_line_speed() == Approx(0.1 * (1 - std::exp(-1.0))).margin(0.002));
  w.set_winch_speed(1.0);  // large: slew-limited at 2 m/s^2
  const double v0 = w.winch_line_speed();
  for (int i = 0; i < 10; ++i) w.step(0.01);
  CHECK(w.winch_line_speed() - v0 == Approx(dp.drive_max_accel * 0.1).margin(0.01));
}

TEST_CASE("the brake engages after its delay and stops the drum at its deceleration", "[sim][world][winch]") {
  World w(calm());
  const DockPlantParams& dp = w.dock_params();
  w.set_winch_speed(0.8);
  for (int i = 0; i < 200; ++i) w.step(0.01);
  REQUIRE(w.winch_line_speed() > 0.75);
  w.set_winch_brake(true);
  w.set_winch_speed(0.0);
  double t_engaged = -1, t_stopped = -1;
  const double t0 = w.time();
  for (int i = 0; i < 300 && t_stopped < 0; ++i) {
    w.step(0.001);
    if (t_engaged < 0 && w.winch_brake_engaged()) t_engaged = w.time() - t0;
    if (w.winch_line_speed() == 0.0) t_stopped = w.time() - t0;
  }
  CHECK(t_engaged == Approx(dp.brake_delay).margin(0.0015));
  // During the delay the drive slows the drum at most at its slew limit, then the brake.
  CHECK(t_stopped > dp.brake_delay);
  CHECK(t_stopped < dp.brake_delay + 0.8 / dp.brake_decel + 0.002);
}

TEST_CASE("the cable is a spring: stretched by the weight, ringing at its natural frequency", "[sim][world][winch]") {
  World w(calm());
  const DockPlantParams& dp = w.dock_params();
  for (int i = 0; i < 300; ++i) w.step(0.01);
  const double k = dp.cable_ea / w.payout();
  CHECK(w.cable_stretch() == Approx(dp.component_weight / k).margin(1e-5));
  CHECK(w.line_pull() == Approx(dp.component_weight).margin(0.1));
  // A brake stop from 0.1 m/s (not enough to slacken it): the pull rings at sqrt(k / m).
  w.set_winch_speed(-0.1);
  for (int i = 0; i < 100; ++i) w.step(0.01);
  w.set_winch_brake(true);
  w.set_winch_speed(0.0);
  std::vector<double> t_up;  // upward crossings of the weight
  double prev = w.line_pull();
  for (int i = 0; i < 1000; ++i) {
    w.step(0.0005);
    const double p = w.line_pull();
    if (prev < dp.component_weight && p >= dp.component_weight) t_up.push_back(w.time());
    prev = p;
  }
  REQUIRE(t_up.size() >= 3);
  const double m = dp.component_mass + dp.component_added_mass;
  const double period = 2 * M_PI / std::sqrt(dp.cable_ea / w.payout() / m);
  CHECK((t_up[2] - t_up[1]) == Approx(period).epsilon(0.05));
}

TEST_CASE("the Bar02 reads at 10 Hz, late by its conversions, quantised, with its noise", "[sim][world][winch]") {
  World w(calm());
  const DockPlantParams& dp = w.dock_params();
  std::vector<DepthReading> r;
  for (int i = 0; i < 60000; ++i) {  // 60 s at 1 kHz, the component still
    w.step(0.001);
    const auto& x = w.component_pressure();
    if (x && (r.empty() || x->seq != r.back().seq)) r.push_back(*x);
  }
  CHECK(r.size() == Approx(600).margin(1));                                   // rate
  CHECK(r[10].stamp - r[9].stamp == Approx(1.0 / dp.bar02_rate).margin(1e-6));
  CHECK(r[10].ready - r[10].stamp == Approx(1.5 * dp.bar02_conversion + 0.001).margin(1e-6));  // D1 half, D2, read
  const double step = dp.bar02_lsb / (1025 * 9.81);                           // 0.1 mm per 1 Pa
  double n = 0, s = 0, s2 = 0;
  for (auto& x : r) {
    const double q = x.depth / step;
    CHECK(std::abs(q - std::round(q)) < 1e-6);                                // on the output grid
    const double e = x.depth - w.component_position().z();
    n += 1, s += e, s2 += e * e;
  }
  const double sd = std::sqrt(s2 / n - (s / n) * (s / n));
  CHECK(sd == Approx(dp.bar02_noise).epsilon(0.1));                          // 600 samples: +-6 % at 2 sigma
  CHECK(std::abs(s / n) < 3 * dp.bar02_noise / std::sqrt(n) + step);          // unbiased
}

TEST_CASE("the platform motion sensor reports the heave rate late, noisy and with a drifting bias", "[sim][world][winch]") {
  Scenario s = calm();
  s.wave_hs = 1.25, s.wave_tp = 6.0;
  DockPlantParams dp;
  World none(s);
  none.step(0.01);
  CHECK_FALSE(none.platform_motion());  // the paper's dock: no motion sensor
  dp.motion_sensor = true;
  World w(s, {}, {}, dp);
  std::vector<double> err;
  World truth(s);  // the same sea, to read the true rate back in time
  double e_now = 0, e_late = 0, n = 0;
  std::vector<double> rates;
  for (int i = 0; i < 30000; ++i) {
    w.step(0.01);
    truth.step(0.01);
    if (i < 2) continue;
    rates.push_back(truth.platform_heave_rate());
    const auto& m = w.platform_motion();
    REQUIRE(m);
    const double at_latency = rates.size() > 2 ? rates[rates.size() - 3] : rates.back();
    e_late += std::pow(m->heave_rate - at_latency, 2);
    e_now += std::pow(m->heave_rate - truth.platform_heave_rate(), 2);
    err.push_back(m->heave_rate - at_latency);
    n += 1;
  }
  CHECK(e_late < e_now);  // it matches the motion 20 ms ago better than now
  // Bias: the error's mean over a minute is not zero, and it drifts between minutes.
  auto mean = [&](size_t a, size_t b) {
    double x = 0;
    for (size_t i = a; i < b; ++i) x += err[i];
    return x / static_cast<double>(b - a);
  };
  const double m1 = mean(0, 6000), m4 = mean(18000, 24000);
  INFO("bias over minute 1 " << m1 << " m/s, minute 4 " << m4 << " m/s");
  CHECK(std::abs(m1 - m4) > 1e-4);
  CHECK(std::abs(m1) < 5 * dp.motion_rate_bias);
}

TEST_CASE("the magnetometer sees the beacon's dipole at its frequency on top of the earth field", "[sim][world]") {
  Scenario s = calm();
  s.vehicle_start = {-1.3, 0, s.component_depth + 0.5};  // sensor 1 m from the beacon, 0.5 m below
  s.beacon_hz = 10;
  World w(s);
  Setpoint hold;
  hold.value = {-1.3, 0, s.component_depth + 0.5, 0};
  std::vector<double> bz;
  for (int i = 0; i < 2000; ++i) {
    if (i % 50 == 0) w.set_setpoint(hold);
    w.step(0.001);
    bz.push_back(w.magnetometer().z());
  }
  // Demodulate at 10 Hz: the amplitude of the AC part is the dipole's field, far above the noise.
  double c = 0, q = 0;
  for (std::size_t k = 0; k < bz.size(); ++k) {
    double t = (k + 1) * 0.001;
    c += bz[k] * std::cos(2 * M_PI * 10 * t);
    q += bz[k] * std::sin(2 * M_PI * 10 * t);
  }
  double amp = 2 * std::hypot(c, q) / bz.size();
  // Dipole (vertical moment 2 A m^2) at ~1.1 m: of the order of 1e-7 * 2 / 1.1^3 = 1.5e-7 T.
  CHECK(amp > 5e-8);
  CHECK(amp < 1e-6);
  double mean = 0;
  for (double b : bz) mean += b;
  CHECK(mean / bz.size() == Approx(3.5e-5).margin(2e-6));  // earth field's vertical component
}
