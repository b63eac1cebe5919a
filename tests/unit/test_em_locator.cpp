// EM locator: lock-in demodulation, vertical-dipole inversion, prior-initialised tracking,
// and accuracy on magnetometer data from the simulator (dockline_sim).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "dockline/em_locator/dipole.hpp"
#include "dockline/em_locator/em_locator.hpp"
#include "dockline/em_locator/lockin.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/sim/world.hpp"

using namespace dockline::em_locator;

namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector3d kEarth(2.6e-5, 0.25e-5, 3.5e-5);  // [T] NED, as the simulator's

// Body-frame magnetometer reading at time t of a static vehicle near a vertical AC dipole
// of moment M sin(2 pi f t): earth field + dipole, rotated into the body frame.
Eigen::Vector3d reading(double t, const Eigen::Vector3d& sensor_ned, const Eigen::Vector3d& beacon_ned,
                        const Eigen::Matrix3d& R_nb, double M = 2.0, double f = 17.0) {
  const Dipole dp{{0, 0, 1}, M};
  const Eigen::Vector3d B = kEarth + dipole_field(sensor_ned - beacon_ned, dp) * std::sin(2 * kPi * f * t);
  return R_nb.transpose() * B;
}

}  // namespace

TEST_CASE("lock-in recovers amplitude, phase and static field of a synthetic signal", "[em_locator]") {
  // b(t) = earth + A sin(w t + 0.4), 100 Hz for 1 s; the fit has I = A cos 0.4 (sin term),
  // Q = A sin 0.4 (cos term). A = (3, -1, 2)e-7 T: I_x = 3e-7 * 0.921061 = 2.763183e-7.
  LockIn li({17.0, 1.0, 2, 20, 1e-3});
  const Eigen::Vector3d A(3e-7, -1e-7, 2e-7);
  for (int i = 0; i < 100; ++i) {
    const double t = 0.01 * i;
    REQUIRE(li.push(t, kEarth + A * std::sin(2 * kPi * 17.0 * t + 0.4)) == SampleStatus::Ok);
  }
  auto d = li.demodulate(0.99);
  REQUIRE(d);
  CHECK(d->n == 100);
  CHECK(d->in_phase.x() == Approx(2.763183e-7).epsilon(1e-6));
  CHECK(d->quadrature.x() == Approx(3e-7 * 0.389418).epsilon(1e-5));
  CHECK((d->amplitude - A).norm() < 1e-15);  // strongest axis (x) made positive
  CHECK(d->phase == Approx(0.4).epsilon(1e-9));
  CHECK((d->offset - kEarth).norm() < 1e-15);
  CHECK(d->t_center == Approx(0.495));
  CHECK(d->orthogonal_rms < 1e-18);
}

TEST_CASE("lock-in removes a turning earth field (detrend) and estimates the noise", "[em_locator]") {
  // A yaw rate of 0.2 rad/s sweeps the earth field's body x by ~5 uT over the window,
  // 80x the beacon's amplitude; the quadratic detrend removes it.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  LockIn li({17.0, 1.0, 2, 20, 1e-3});
  const Eigen::Vector3d A(-2e-7, 0.5e-7, 1e-7);
  for (int i = 0; i < 100; ++i) {
    const double t = 0.01 * i, yaw = 0.2 * t;
    const Eigen::Vector3d earth_b(2.6e-5 * std::cos(yaw), -2.6e-5 * std::sin(yaw), 3.5e-5);
    const Eigen::Vector3d noise(n01(rng), n01(rng), n01(rng));
    li.push(t, earth_b + A * std::sin(2 * kPi * 17.0 * t) + 5e-8 * noise);
  }
  auto d = li.demodulate(0.99);
  REQUIRE(d);
  // Per-axis amplitude sigma ~ 5e-8 sqrt(2/100) = 7.1e-9 T.
  for (int k = 0; k < 3; ++k) CHECK(d->amplitude_sigma[k] == Approx(7.1e-9).epsilon(0.2));
  for (int k = 0; k < 3; ++k) CHECK(d->noise_rms[k] == Approx(5e-8).epsilon(0.2));
  // Sign: strongest axis (x, -2e-7) positive.
  CHECK((d->amplitude + A).norm() < 4.0 * d->amplitude_sigma.norm());
}

TEST_CASE("lock-in keeps the amplitude's sign continuous across windows", "[em_locator]") {
  LockIn li({17.0, 1.0, 0, 20, 1e-3});
  const Eigen::Vector3d A1(3e-7, -1e-7, 2e-7), A2(-3e-7, 1e-7, 0.5e-7);
  for (int i = 0; i < 100; ++i) li.push(0.01 * i, kEarth + A1 * std::sin(2 * kPi * 17.0 * 0.01 * i));
  REQUIRE((li.demodulate(0.99)->amplitude - A1).norm() < 1e-15);
  // Same phase, new geometry whose strongest axis is negative: a fresh lock-in would flip
  // it; this one keeps the phasor and so the sign.
  for (int i = 100; i < 200; ++i) li.push(0.01 * i, kEarth + A2 * std::sin(2 * kPi * 17.0 * 0.01 * i));
  CHECK((li.demodulate(1.99)->amplitude - A2).norm() < 1e-15);
}

TEST_CASE("lock-in refuses malformed, out-of-order and undersampled input", "[em_locator]") {
  LockIn li({17.0, 1.0, 2, 20, 1e-3});
  CHECK(li.push(0.0, kEarth) == SampleStatus::Ok);
  CHECK(li.push(0.01, Eigen::Vector3d(NAN, 0, 0)) == SampleStatus::NonFinite);
  CHECK(li.push(NAN, kEarth) == SampleStatus::NonFinite);
  CHECK(li.push(0.02, Eigen::Vector3d(1.0, 0, 0)) == SampleStatus::OutOfRange);  // 1 T
  CHECK(li.push(0.0, kEarth) == SampleStatus::OutOfOrder);
  CHECK(li.push(-1.0, kEarth) == SampleStatus::OutOfOrder);
  CHECK(li.refused(SampleStatus::NonFinite) == 2);
  CHECK(li.refused(SampleStatus::OutOfRange) == 1);
  CHECK(li.refused(SampleStatus::OutOfOrder) == 2);
  CHECK(li.buffered() == 1);
  CHECK_FALSE(li.demodulate(0.5));  // one sample
  // 30 Hz sampling of a 17 Hz beacon aliases (30 < 2.2 * 17): no result.
  LockIn slow({17.0, 1.0, 2, 20, 1e-3});
  for (int i = 0; i < 60; ++i) slow.push(i / 30.0, kEarth);
  CHECK_FALSE(slow.demodulate(59 / 30.0));
}

TEST_CASE("dipole field and Jacobian match hand values and finite differences", "[em_locator]") {
  const Dipole dp{{0, 0, 1}, 2.0};
  // On the axis at 1 m: B = 1e-7 (3 * 2 - 2) = 4e-7 T along the axis.
  CHECK((dipole_field({0, 0, 1}, dp) - Eigen::Vector3d(0, 0, 4e-7)).norm() < 1e-20);
  CHECK((dipole_field({0, 0, -1}, dp) - Eigen::Vector3d(0, 0, 4e-7)).norm() < 1e-20);  // even in p
  // On the equator at 2 m: B = -1e-7 * 2 / 8 = -2.5e-8 T.
  CHECK((dipole_field({0, 2, 0}, dp) - Eigen::Vector3d(0, 0, -2.5e-8)).norm() < 1e-22);
  const Eigen::Vector3d p(0.4, -0.7, 0.5);
  const Eigen::Matrix3d J = dipole_jacobian(p, dp);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h[k] = 1e-6;
    const Eigen::Vector3d num = (dipole_field(p + h, dp) - dipole_field(p - h, dp)) / 2e-6;
    CHECK((J.col(k) - num).norm() < 1e-6 * J.norm());
  }
}

TEST_CASE("closed-form inversion returns p and -p exactly", "[em_locator]") {
  const Dipole dp{{0, 0, 1}, 2.0};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    if (p.norm() < 0.1) continue;
    const auto s = dipole_closed_form(dipole_field(p, dp), dp, Eigen::Vector3d::UnitX());
    const double e = std::min((s[0] - p).norm(), (s[1] - p).norm());
    CHECK(e < 1e-9);
    CHECK((s[0] + s[1]).norm() < 1e-12);
  }
  // Straight below the beacon (no horizontal field): the axis itself.
  const auto s = dipole_closed_form(dipole_field({0, 0, 0.8}, dp), dp, Eigen::Vector3d::UnitX());
  CHECK(std::min((s[0] - Eigen::Vector3d(0, 0, 0.8)).norm(), (s[1] - Eigen::Vector3d(0, 0, 0.8)).norm()) < 1e-9);
}

TEST_CASE("Levenberg-Marquardt from a prior 20 cm off converges exactly without noise", "[em_locator]") {
  const Dipole dp{{0, 0, 1}, 2.0};
  const Eigen::Vector3d p(0.6, -0.3, 0.7);
  const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() * 1e-16;  // (1e-8 T)^2
  DipoleFit f = fit_dipole(dipole_field(p, dp), S, p + Eigen::Vector3d(0.12, 0.1, -0.12), dp);
  REQUIRE(f.converged);
  CHECK((f.p - p).norm() < 1e-9);
  CHECK(f.residual_rms < 1e-18);
  // Covariance = J^-1 S J^-T.
  const Eigen::Matrix3d Ji = dipole_jacobian(p, dp).inverse();
  CHECK((f.covariance - Ji * S * Ji.transpose()).norm() < 1e-6 * f.covariance.norm());
}

namespace {

// Feeds the locator a static geometry for `seconds` at 100 Hz (nav at 10 Hz).
void feed(EmLocator& loc, double t0, double seconds, const NavSample& nav, const Eigen::Vector3d& beacon_ned) {
  const Eigen::Matrix3d R = body_to_ned_rotation(nav.roll, nav.pitch, nav.yaw);
  const Eigen::Vector3d sensor = nav.position + R * loc.config().sensor_body;
  const int n = static_cast<int>(std::lround(seconds * 100));
  for (int i = 1; i <= n; ++i) {
    const double t = t0 + 0.01 * i;
    loc.add_magnetometer(t, reading(t, sensor, beacon_ned, R));
    if (i % 10 == 0) {
      NavSample s = nav;
      s.t = t;
      loc.add_nav(s);
    }
  }
}

}  // namespace

TEST_CASE("locator inverts a tilted, yawed vehicle's noise-free field exactly", "[em_locator]") {
  EmLocator loc;
  const NavSample nav{0, {10.0, -4.0, 3.2}, 0.05, -0.08, 2.3};
  const Eigen::Vector3d beacon(10.4, -3.5, 2.5);
  const Eigen::Matrix3d R = body_to_ned_rotation(nav.roll, nav.pitch, nav.yaw);
  const Eigen::Vector3d truth_body = R.transpose() * (beacon - nav.position);
  loc.set_prior(0.0, beacon + Eigen::Vector3d(0.1, -0.1, 0.05));  // ArUco at the handshake
  feed(loc, 0.0, 1.2, nav, beacon);
  EmFixResult r = loc.update();
  REQUIRE(r.status == EmStatus::Ok);
  CHECK(r.valid);
  CHECK((r.position_body - truth_body).norm() < 1e-6);
  CHECK((r.beacon_ned - beacon).norm() < 1e-6);
  CHECK(r.tracking);
  CHECK(r.amplitude == Approx(dipole_field(beacon - (nav.position + R * loc.config().sensor_body), {}).norm()));
}

TEST_CASE("the prior picks one of the four exact solutions", "[em_locator]") {
  // A = +-B(p) has the solutions p, -p (same sign) and two more for the other sign. With
  // the prior beside the mirror image -p, the locator returns -p: the data alone cannot
  // tell, which is why the ArUco fix must start the track.
  const NavSample nav{0, {0, 0, 3.0}, 0, 0, 0.3};
  const Eigen::Matrix3d R = body_to_ned_rotation(0, 0, 0.3);
  const Eigen::Vector3d beacon(0.5, 0.2, 2.4);
  EmLocatorConfig cfg;
  const Eigen::Vector3d sensor = nav.position + R * cfg.sensor_body;
  const Eigen::Vector3d mirror = sensor - (beacon - sensor);
  for (auto [prior, expect] : {std::pair{beacon, beacon}, std::pair{mirror, mirror}}) {
    EmLocator loc(cfg);
    loc.set_prior(0.0, prior + Eigen::Vector3d(0.05, 0.05, -0.05));
    feed(loc, 0.0, 1.2, nav, beacon);
    EmFixResult r = loc.update();
    REQUIRE(r.valid);
    CHECK((r.beacon_ned - expect).norm() < 1e-6);
  }
  // The other sign's solutions are elsewhere: a prior there finds the -B branch.
  Dipole dp;
  const auto other = dipole_closed_form(-dipole_field(beacon - sensor, dp), dp, beacon - sensor);
  EmLocator loc(cfg);
  loc.set_prior(0.0, sensor + other[0]);
  feed(loc, 0.0, 1.2, nav, beacon);
  EmFixResult r = loc.update();
  REQUIRE(r.valid);
  CHECK((r.beacon_ned - (sensor + other[0])).norm() < 1e-6);
}

TEST_CASE("locator needs a prior, gates jumps and drops a lost track", "[em_locator]") {
  EmLocatorConfig cfg;
  cfg.prior_max_age = 2.0;
  const NavSample nav{0, {0, 0, 3.0}, 0, 0, 0};
  const Eigen::Vector3d a(0.6, 0.0, 2.5);
  {  // No prior: detected, not located.
    EmLocator loc(cfg);
    feed(loc, 0.0, 1.2, nav, a);
    CHECK(loc.update().status == EmStatus::NoPrior);
  }
  {  // A prior farther than init_gate from every solution: rejected.
    EmLocator loc(cfg);
    loc.set_prior(0.0, a + Eigen::Vector3d(0, 0.8, 0));
    feed(loc, 0.0, 1.2, nav, a);
    CHECK(loc.update().status == EmStatus::Rejected);
  }
  cfg.gate_speed = 0.1;
  EmLocator loc(cfg);
  loc.set_prior(0.0, a);
  feed(loc, 0.0, 1.2, nav, a);
  REQUIRE(loc.update().valid);
  // The field suddenly fits a beacon 0.8 m away (another source, a bad sample burst): each
  // solution is rejected, max_rejections of them drop the track, and with the prior stale
  // (prior_max_age 2 s) the locator waits for a new one instead of following.
  const Eigen::Vector3d b = a + Eigen::Vector3d(0, 0.8, 0);
  feed(loc, 1.2, 1.2, nav, b);
  double t = 2.4;
  for (int k = 0; k < cfg.max_rejections; ++k, t += 0.1) {
    EmFixResult r = loc.update();
    CHECK(r.status == EmStatus::Rejected);
    CHECK(r.tracking == (k + 1 < cfg.max_rejections));
    feed(loc, t, 0.1, nav, b);
  }
  EmFixResult r = loc.update();
  CHECK_FALSE(r.tracking);
  CHECK(r.status == EmStatus::NoPrior);
  // A fresh prior there starts a new track.
  loc.set_prior(t, b);
  CHECK(loc.update().valid);
}

TEST_CASE("locator counts bad nav and magnetometer input and never solves on it", "[em_locator]") {
  EmLocator loc;
  CHECK(loc.update().status == EmStatus::NoData);
  CHECK_FALSE(loc.add_nav({0.0, {NAN, 0, 0}, 0, 0, 0}));
  CHECK(loc.add_nav({1.0, {0, 0, 3}, 0, 0, 0}));
  CHECK_FALSE(loc.add_nav({0.5, {0, 0, 3}, 0, 0, 0}));  // out of order
  CHECK(loc.refused_nav() == 2);
  CHECK(loc.add_magnetometer(0.0, Eigen::Vector3d(0, NAN, 0)) == SampleStatus::NonFinite);
  CHECK(loc.refused_samples() == 1);
  // Magnetometer data but the nav is 10 s away from the window centre.
  EmLocator far;
  far.add_nav({-10.0, {0, 0, 3}, 0, 0, 0});
  for (int i = 0; i < 100; ++i) far.add_magnetometer(0.01 * i, kEarth);
  CHECK(far.update().status == EmStatus::NoNav);
  // Nav at the window centre, only the earth field: below the detection level.
  EmLocator quiet;
  quiet.add_nav({0.5, {0, 0, 3}, 0, 0, 0});
  for (int i = 0; i < 100; ++i) quiet.add_magnetometer(0.01 * i, kEarth);
  CHECK(quiet.update().status == EmStatus::BelowDetection);
}

namespace {

struct Stats {
  std::vector<double> err;
  int tried = 0;
  double mean() const {
    double s = 0;
    for (double e : err) s += e;
    return err.empty() ? NAN : s / static_cast<double>(err.size());
  }
  double pct(double q) const {
    if (err.empty()) return NAN;
    auto v = err;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  }
  double availability() const { return tried ? static_cast<double>(err.size()) / tried : 0.0; }
};

struct SimRun {
  std::vector<Stats> bins;  // sensor-beacon distance bins
  Stats all;
  double nees_sum = 0;  // sum of e^T P^-1 e: its mean is 3 when the covariance is right
  double nees_mean() const { return all.err.empty() ? NAN : nees_sum / static_cast<double>(all.err.size()); }
};

enum class Geometry {
  Sphere,   // any direction around the component
  Beneath,  // the terminal phase (paper sec. 4): 0.3-0.6 m below the component, any side
};

struct SimOptions {
  double moment = 10.0;  // [A m^2] the scenario default
  double window = 1.0;   // [s]
  int placements = 40;
  uint64_t seed = 1;
  Geometry geometry = Geometry::Sphere;
  double wave_hs = -1;   // [m] < 0: the scenario's (0.2 m: the component heaves with the platform)
};

const std::vector<double> kBinEdges{0.3, 0.75, 1.0, 1.25, 1.5};

// Places the vehicle (hovering, pilot holding a waypoint) with its magnetometer at random
// points 0.3-1.5 m from the docking component, for each placement starts the locator from
// an ArUco-like prior (truth + 2 cm noise) and compares em fixes at 10 Hz with the truth at
// each fix's time of validity: the beacon in the body frame of the true vehicle pose.
SimRun run_sim(const SimOptions& o) {
  using namespace dockline::sim;
  Scenario base = load_scenario(DOCKLINE_SOURCE_DIR "/config/scenarios/default.yaml");
  base.beacon_moment = o.moment;
  if (o.wave_hs >= 0) base.wave_hs = o.wave_hs;
  const double moment = o.moment, window = o.window;
  const int placements = o.placements;
  const uint64_t seed = o.seed;
  EmLocatorConfig cfg;
  cfg.lockin.frequency = base.beacon_hz;
  cfg.lockin.window = window;
  cfg.beacon.moment = moment;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N01;
  SimRun out;
  out.bins.resize(kBinEdges.size() - 1);
  const Eigen::Vector3d s_b = cfg.sensor_body;
  for (int k = 0; k < placements; ++k) {
    Scenario sc = base;
    sc.seed = seed * 1000 + static_cast<uint64_t>(k);
    Eigen::Vector3d offset;  // sensor from the component, NED
    if (o.geometry == Geometry::Sphere) {
      const double d = 0.3 + 1.2 * std::sqrt(U(rng));  // more samples far out, where it is hard
      const double z = 2 * U(rng) - 1, az = 2 * kPi * U(rng);
      offset = d * Eigen::Vector3d(std::sqrt(1 - z * z) * std::cos(az), std::sqrt(1 - z * z) * std::sin(az), z);
    } else {
      const double down = 0.3 + 0.3 * U(rng), az = 2 * kPi * U(rng);
      const double h = std::sqrt(U(rng)) * std::sqrt(1.45 * 1.45 - down * down);
      offset = Eigen::Vector3d(h * std::cos(az), h * std::sin(az), down);
    }
    const double yaw = 2 * kPi * U(rng) - kPi;
    const Eigen::Vector3d comp(sc.dock_ne.x(), sc.dock_ne.y(), sc.component_depth);
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    sc.vehicle_start = comp + offset - Ry * s_b;
    sc.vehicle_yaw = yaw;
    World w(sc);
    w.set_magnet(false);  // no latching: the vehicle stays where it is put
    Setpoint sp;
    sp.value << sc.vehicle_start, yaw;
    EmLocator loc(cfg);
    loc.set_prior(0.0, w.component_position() + 0.02 * Eigen::Vector3d(N01(rng), N01(rng), N01(rng)));
    struct Truth {
      double t;
      Eigen::Vector3d body;
      double range;
    };
    std::vector<Truth> truth;
    const int steps = static_cast<int>((window + 5.0) / 0.01);
    for (int i = 1; i <= steps; ++i) {
      w.set_setpoint(sp);
      w.step(0.01);
      const auto& v = w.vehicle();
      const Eigen::Matrix3d Rt = Eigen::AngleAxisd(v.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Vector3d sensor = v.p + Rt * s_b;
      truth.push_back({w.time(), Rt.transpose() * (w.component_position() - v.p), (w.component_position() - sensor).norm()});
      loc.add_magnetometer(w.time(), w.magnetometer());
      if (i % 10 == 0) {  // nav/state at 10 Hz, as in SIL
        const NavEstimate n = w.nav();
        loc.add_nav({w.time(), n.p, n.roll, n.pitch, n.yaw});
        if (w.time() < window + 0.05) continue;
        const EmFixResult r = loc.update();
        const auto it = std::min_element(truth.begin(), truth.end(), [&](const Truth& a, const Truth& b) {
          return std::abs(a.t - r.t) < std::abs(b.t - r.t);
        });
        for (std::size_t b = 0; b + 1 < kBinEdges.size(); ++b) {
          if (it->range < kBinEdges[b] || it->range >= kBinEdges[b + 1]) continue;
          ++out.bins[b].tried, ++out.all.tried;
          if (r.valid) {
            const Eigen::Vector3d e = r.position_body - it->body;
            out.bins[b].err.push_back(e.norm()), out.all.err.push_back(e.norm());
            out.nees_sum += e.dot(r.covariance_body.inverse() * e);
          }
        }
      }
    }
  }
  return out;
}

void report(const char* title, const SimRun& s) {
  std::string txt = std::string(title) + "\n  range [m]     fixes  valid  mean [cm]  p95 [cm]\n";
  char line[160];
  for (std::size_t b = 0; b < s.bins.size(); ++b) {
    std::snprintf(line, sizeof line, "  %.2f-%.2f  %8d  %4.0f%%  %9.1f  %8.1f\n", kBinEdges[b], kBinEdges[b + 1],
                  s.bins[b].tried, 100 * s.bins[b].availability(), 100 * s.bins[b].mean(), 100 * s.bins[b].pct(0.95));
    txt += line;
  }
  std::snprintf(line, sizeof line, "  all        %8d  %4.0f%%  %9.1f  %8.1f   (mean NEES %.1f, 3 if consistent)",
                s.all.tried, 100 * s.all.availability(), 100 * s.all.mean(), 100 * s.all.pct(0.95), s.nees_mean());
  txt += line;
  WARN(txt);
}

}  // namespace

TEST_CASE("accuracy on simulator field data within 1.5 m, any direction", "[em_locator][sim]") {
  const SimRun s = run_sim({});
  report("em_locator on dockline_sim default.yaml, sensor 0.3-1.5 m from the beacon in any direction\n"
         "(M = 10 A m^2, f = 17 Hz, 50 nT/sample, 100 Hz, 1 s window):", s);
  // The goal: < 5 cm error within 1.5 m.
  REQUIRE(s.bins[0].err.size() > 50);
  for (std::size_t b = 0; b < s.bins.size(); ++b) CHECK(s.bins[b].mean() < 0.05);
  CHECK(s.bins[0].pct(0.95) < 0.05);
  CHECK(s.all.availability() > 0.9);
  // The covariance tells the truth to within a factor ~3 (NEES 3 when exact; below that
  // when the 1 cm floor dominates, as it does with the 10 A m^2 beacon).
  CHECK(s.nees_mean() < 6.0);
  CHECK(s.nees_mean() > 0.3);
}

TEST_CASE("accuracy on simulator field data in the terminal phase (beneath the component)", "[em_locator][sim]") {
  SimOptions o;
  o.geometry = Geometry::Beneath;
  const SimRun s = run_sim(o);
  report("em_locator on dockline_sim default.yaml, sensor 0.3-0.6 m below the component, up to 1.45 m away:", s);
  REQUIRE(s.bins[0].err.size() > 50);
  for (std::size_t b = 0; b < s.bins.size(); ++b) CHECK(s.bins[b].mean() < 0.05);
  CHECK(s.all.availability() > 0.9);
  // The covariance tells the truth to within a factor ~3 (NEES 3 when exact; below that
  // when the 1 cm floor dominates, as it does with the 10 A m^2 beacon).
  CHECK(s.nees_mean() < 6.0);
  CHECK(s.nees_mean() > 0.3);
}

TEST_CASE("accuracy sweep over beacon moment, window and waves (run by hand)", "[.][em_locator][sweep]") {
  for (double hs : {0.2, 0.0})
    for (double M : {2.0, 5.0, 10.0, 20.0})
      for (double T : {1.0, 2.0}) {
        char title[120];
        std::snprintf(title, sizeof title, "M = %.0f A m^2, window %.0f s, Hs %.1f m:", M, T, hs);
        SimOptions o;
        o.moment = M, o.window = T, o.wave_hs = hs, o.seed = 2;
        report(title, run_sim(o));
      }
}
