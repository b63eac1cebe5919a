// FLS-FLC fusion (paper eq. 5-16), frames, and the docking-component tracker.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "dockline/fusion/dock_tracker.hpp"
#include "dockline/fusion/fusion.hpp"

using namespace dockline::fusion;

namespace {

constexpr double kPi = std::numbers::pi;

Intrinsics hd() { return {1000.0, 1000.0, 960.0, 600.0}; }  // 1920 x 1200

Eigen::Matrix3d eq11() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return R;
}

}  // namespace

TEST_CASE("eq. (6) azimuth and elevation invert back to the pixel", "[fusion]") {
  // u = 1060: (1060 - 960) / 1000 = 0.1 -> atan 0.0996687; v = 550: -0.05 -> -0.0499584
  const CameraAngles a = angles_from_pixel(1060.0, 550.0, hd());
  CHECK(a.azimuth == Approx(0.0996686525).epsilon(1e-9));
  CHECK(a.elevation == Approx(-0.0499583957).epsilon(1e-9));
  const Eigen::Vector2d px = pixel_from_angles(a, hd());
  CHECK(px.x() == Approx(1060.0));
  CHECK(px.y() == Approx(550.0));
}

TEST_CASE("eq. (7) as printed is not a rotation, and its (3,3) typo does not affect eq. (11)", "[fusion]") {
  // All angles zero: printed row 3 is [-s(psi), s(theta)c(psi), s(theta)s(psi)] = 0.
  CHECK(eq7_as_printed(0, 0, 0).determinant() == Approx(0.0).margin(1e-12));
  // phi = -pi/2, theta = 0, psi = -pi/2: both the printed and the corrected (3,3) are 0.
  CHECK((eq7_as_printed(-kPi / 2, 0, -kPi / 2) - eq11()).norm() < 1e-12);
  const Extrinsics e = Extrinsics::from_angles(-kPi / 2, 0, -kPi / 2, Eigen::Vector3d::Zero());
  CHECK((e.R_s_c - eq11()).norm() < 1e-12);
  CHECK((Extrinsics::alice(Eigen::Vector3d::Zero()).R_s_c - eq11()).norm() == 0.0);
}

TEST_CASE("corrected eq. (7) is Rz(phi) Ry(psi) Rx(theta), a proper rotation", "[fusion]") {
  const double psi = 0.3, theta = -0.7, phi = 1.1;
  const Eigen::Matrix3d R = Extrinsics::from_angles(psi, theta, phi, Eigen::Vector3d::Zero()).R_s_c;
  const Eigen::Matrix3d ref = (Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  CHECK((R - ref).norm() < 1e-12);
  CHECK((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  CHECK(R.determinant() == Approx(1.0));
}

TEST_CASE("eq. (11) maps FLS forward/right/down to camera z/x/y", "[fusion]") {
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d::Zero());
  CHECK((e.to_camera(Eigen::Vector3d::UnitX()) - Eigen::Vector3d::UnitZ()).norm() == 0.0);
  CHECK((e.to_camera(Eigen::Vector3d::UnitY()) - Eigen::Vector3d::UnitX()).norm() == 0.0);
  CHECK((e.to_camera(Eigen::Vector3d::UnitZ()) - Eigen::Vector3d::UnitY()).norm() == 0.0);
}

TEST_CASE("eq. (13) gives the hand-computed fused point", "[fusion]") {
  // r = 5, theta_s = 0.1, x_s^c = 0.1: z_c = 5 cos 0.1 + 0.1 = 4.9750208 + 0.1 = 5.0750208
  // u = 1060: x_c = 0.1 z_c = 0.5075021; v = 650: y_c = 0.05 z_c = 0.2537510
  const Eigen::Vector3d p = fuse_eq13({5.0, 0.1}, 1060.0, 650.0, hd(), 0.1);
  CHECK(p.z() == Approx(5.0750208264).epsilon(1e-9));
  CHECK(p.x() == Approx(0.5075020826).epsilon(1e-9));
  CHECK(p.y() == Approx(0.2537510413).epsilon(1e-9));
}

TEST_CASE("fuse_general agrees with eq. (13) in the eq. (11) mount within the small-angle error", "[fusion]") {
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.0, 0.0, 0.1));
  const Intrinsics k = hd();
  for (double phi_s : {0.0, 0.05, -0.1, 0.2}) {
    const double r = 6.0, theta_s = 0.15;
    const Eigen::Vector3d p_s(r * std::cos(theta_s) * std::cos(phi_s),
                              r * std::sin(theta_s) * std::cos(phi_s), r * std::sin(phi_s));
    const Eigen::Vector3d p_c = e.to_camera(p_s);
    const Eigen::Vector2d px = project(p_c, k);
    const auto g = fuse_general({r, theta_s}, px.x(), px.y(), k, e);
    REQUIRE(g);
    CHECK((*g - p_c).norm() < 1e-9);  // exact
    const Eigen::Vector3d q = fuse_eq13({r, theta_s}, px.x(), px.y(), k, 0.1);
    // eq. (12) drops cos(phi_s): z error r cos(theta_s) (1 - cos(phi_s)) ~ r phi_s^2 / 2.
    const double dz = r * std::cos(theta_s) * (1.0 - std::cos(phi_s));
    CHECK(q.z() - g->z() == Approx(dz).margin(1e-6));
    CHECK((q - *g).norm() <= 1.2 * dz + 1e-9);
  }
}

TEST_CASE("fuse_general recovers a point seen by a tilted, offset camera", "[fusion]") {
  // Camera pitched down 20 deg and yawed 10 deg relative to the eq. (11) mount, offset.
  Extrinsics e;
  e.R_s_c = Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()).toRotationMatrix() *
            Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitY()).toRotationMatrix() * eq11();
  e.t_s_c = Eigen::Vector3d(0.12, -0.3, 0.25);
  const Intrinsics k{1630.0, 1625.0, 1691.5, 1354.5};
  const Eigen::Vector3d p_s(7.0, -1.2, 1.9);  // well off the sonar's zero-elevation plane
  const Eigen::Vector3d p_c = e.to_camera(p_s);
  const Eigen::Vector2d px = project(p_c, k);
  const double r = p_s.norm(), theta_s = std::atan2(p_s.y(), p_s.x());
  const auto g = fuse_general({r, theta_s}, px.x(), px.y(), k, e);
  REQUIRE(g);
  CHECK((*g - p_c).norm() < 1e-9);
  CHECK(registered(sonar_azimuth_of(*g, e), theta_s, 1e-9));
}

TEST_CASE("fuse_general has no solution when the ray never reaches the range", "[fusion]") {
  // FLS origin 2 m ahead of the camera, range 0.5: every point at range 0.5 is ahead of
  // the camera, but the ray through a corner pixel misses the sphere.
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.0, 0.0, 2.0));
  CHECK_FALSE(fuse_general({0.5, 0.0}, 0.0, 0.0, hd(), e));
  CHECK(fuse_general({0.5, 0.0}, 960.0, 600.0, hd(), e));  // centre ray: z = 2.5
}

TEST_CASE("registration compares azimuths within tolerance, wrapping at pi", "[fusion]") {
  CHECK(registered(0.10, 0.105, 0.01));
  CHECK_FALSE(registered(0.10, 0.13, 0.01));
  CHECK(registered(kPi - 0.001, -kPi + 0.001, 0.01));
}

TEST_CASE("eq. (14)-(16) ROI matches the hand-computed bounds", "[fusion]") {
  // r = 5, theta_s = 0.1, eq. (11) mount, t = (0, 0, 0.1):
  // x_c = 5 sin 0.1 = 0.4991671, z_c = 5 cos 0.1 + 0.1 = 5.0750208
  // eq. (14) printed: u_min = 1000 (0.4991671 + 0.5) / 5.0750208 + 960 = 1156.879 (larger)
  //                   u_max = 1000 (0.4991671 - 0.5) / 5.0750208 + 960 =  959.836
  // eq. (16): y_min = max{-3, -5 sin 65 deg = -4.5315} = -3
  //           y_max = min{max{0, 5 - 3}, 4.5315} = 2
  // eq. (15): v_min = 1000 (-3) / 5.0750208 + 600 = 8.869, v_max = 2000 / 5.0750208 + 600 = 994.087
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.0, 0.0, 0.1));
  const Roi roi = compute_roi(5.0, 0.1, 3.0, 0.0, 5.0, 0.5, 65.0 * kPi / 180.0, hd(), e, 1920, 1200);
  REQUIRE(roi.valid);
  CHECK(roi.u_lo == Approx(959.8358791).epsilon(1e-9));
  CHECK(roi.u_hi == Approx(1156.8794055).epsilon(1e-9));
  CHECK(roi.y_c_min == Approx(-3.0));
  CHECK(roi.y_c_max == Approx(2.0));
  CHECK(roi.v_lo == Approx(8.8694209096).epsilon(1e-9));
  CHECK(roi.v_hi == Approx(994.0870527).epsilon(1e-9));
  CHECK(roi.u_min == 959);
  CHECK(roi.u_max == 1157);
  CHECK(roi.v_min == 8);
  CHECK(roi.v_max == 995);
}

TEST_CASE("ROI is clipped to the image and limited by the FLS aperture at short range", "[fusion]") {
  // r = 1, theta_s = 0: y limits min{..., 1 sin 10 deg} = +-0.17365; z_c = 1.1
  // v = +-1000 * 0.17365 / 1.1 + 600 = 442.13 .. 757.87; u = +-1000 * 2 / 1.1 -> clipped
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.0, 0.0, 0.1));
  const Roi roi = compute_roi(1.0, 0.0, 3.0, 0.0, 5.0, 2.0, 10.0 * kPi / 180.0, hd(), e, 1920, 1200);
  REQUIRE(roi.valid);
  CHECK(roi.u_min == 0);
  CHECK(roi.u_max == 1919);
  CHECK(roi.v_lo == Approx(600.0 - 1000.0 * std::sin(10.0 * kPi / 180.0) / 1.1));
  CHECK(roi.v_hi == Approx(600.0 + 1000.0 * std::sin(10.0 * kPi / 180.0) / 1.1));
}

TEST_CASE("ROI is invalid for a return behind the camera", "[fusion]") {
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.0, 0.0, -3.0));
  CHECK_FALSE(compute_roi(2.0, 0.0, 3.0, 0.0, 5.0, 0.5, 0.2, hd(), e, 1920, 1200).valid);
}

TEST_CASE("fused covariance of eq. (13) matches the analytic propagation", "[fusion]") {
  // z = r cos(theta) + x: dz/dr = cos(theta), dz/dtheta = -r sin(theta); with u = cx
  // and v = cy the x and y rows carry only the pixel terms: dx/du = z / fx.
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.0, 0.0, 0.1));
  const SensorNoise n{0.05, 0.01, 2.0, 3.0};
  const double r = 5.0, th = 0.1;
  const auto C = fused_covariance({r, th}, 960.0, 600.0, hd(), e, n, FusionMethod::Eq13);
  REQUIRE(C);
  const double z = r * std::cos(th) + 0.1;
  const double var_z = std::pow(std::cos(th) * 0.05, 2) + std::pow(r * std::sin(th) * 0.01, 2);
  CHECK((*C)(2, 2) == Approx(var_z).epsilon(1e-5));
  CHECK((*C)(0, 0) == Approx(std::pow(z / 1000.0 * 2.0, 2)).epsilon(1e-5));
  CHECK((*C)(1, 1) == Approx(std::pow(z / 1000.0 * 3.0, 2)).epsilon(1e-5));
  // General fusion: theta_s does not enter; on the centre ray z = r + 0.1 so var_z = sigma_r^2.
  const auto G = fused_covariance({r, th}, 960.0, 600.0, hd(), e, n, FusionMethod::General);
  REQUIRE(G);
  CHECK((*G)(2, 2) == Approx(0.05 * 0.05).epsilon(1e-5));
}

TEST_CASE("camera point goes to body and NED through the mount and nav pose", "[fusion]") {
  const Mount m = Mount::forward_camera(Eigen::Vector3d(1.0, 0.0, 0.2));
  // optical (x right 0.5, y down 0.3, z fwd 4) -> body (4, 0.5, 0.3) + (1, 0, 0.2)
  const Eigen::Vector3d p_b = camera_to_body({0.5, 0.3, 4.0}, m);
  CHECK((p_b - Eigen::Vector3d(5.0, 0.5, 0.5)).norm() < 1e-12);
  // Heading east (yaw 90 deg): body x -> east, body y -> south.
  NavPose nav{100.0, 200.0, 3.0, 0.0, 0.0, kPi / 2};
  const Eigen::Vector3d p_n = camera_to_ned({0.5, 0.3, 4.0}, m, nav);
  CHECK((p_n - Eigen::Vector3d(100.0 - 0.5, 205.0, 3.5)).norm() < 1e-12);
  // Pitch up 90 deg: body x -> up (-down).
  nav = {0.0, 0.0, 10.0, 0.0, kPi / 2, 0.0};
  CHECK((body_to_ned(Eigen::Vector3d::UnitX(), nav) - Eigen::Vector3d(0, 0, 9.0)).norm() < 1e-12);
  // Covariance along optical z (range) becomes north variance at yaw 0.
  Eigen::Matrix3d C = Eigen::Vector3d(0.0, 0.0, 1.0).asDiagonal();
  const Eigen::Matrix3d Cn = camera_cov_to_ned(C, m, NavPose{});
  CHECK(Cn(0, 0) == Approx(1.0));
  CHECK(Cn(2, 2) == Approx(0.0).margin(1e-12));
}

TEST_CASE("tracker initialises from the first fix", "[fusion]") {
  DockTracker tr;
  CHECK_FALSE(tr.estimate().valid);
  Fix f{10.0, {5.0, 1.0, 4.0}, Eigen::Matrix3d::Identity() * 0.01, FixSource::Aruco};
  CHECK(tr.update(f));
  const DockEstimate e = tr.estimate();
  CHECK(e.valid);
  CHECK((e.position - f.position).norm() == 0.0);
  CHECK(e.velocity.norm() == 0.0);
  CHECK(e.last_source == FixSource::Aruco);
  CHECK(e.fixes_used == 1);
}

TEST_CASE("tracker floors the depth variance of FLS-only fixes", "[fusion]") {
  DockTrackerConfig cfg;
  cfg.fls_only_vertical_sigma = 2.0;
  DockTracker tr(cfg);
  tr.update({0.0, {5.0, 1.0, 4.0}, Eigen::Matrix3d::Identity() * 0.01, FixSource::FlsOnly});
  const Eigen::Matrix3d P = tr.estimate().position_covariance();
  CHECK(P(0, 0) == Approx(0.01));
  CHECK(P(2, 2) == Approx(4.0));
}

TEST_CASE("tracker rejects a stale fix and an outlier, and resets after repeated rejections", "[fusion]") {
  DockTrackerConfig cfg;
  cfg.max_consecutive_rejections = 3;
  cfg.reset_quiet_s = 0.3;  // the 4th rejection comes 0.4 s after the last accepted fix
  cfg.max_lag = 0.4;
  DockTracker tr(cfg);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.01;
  tr.update({0.0, {0, 0, 4}, R, FixSource::FlsFlc});
  tr.update({1.0, {0, 0, 4}, R, FixSource::FlsFlc});
  CHECK_FALSE(tr.update({0.5, {0, 0, 4}, R, FixSource::FlsFlc}));  // stale: 0.5 s behind, more than max_lag
  CHECK_FALSE(tr.update({1.1, {3, 0, 4}, R, FixSource::FlsFlc}));  // 3 m jump
  CHECK(tr.last_nis() > cfg.gate_chi2);
  CHECK_FALSE(tr.update({1.2, {3, 0, 4}, R, FixSource::FlsFlc}));
  CHECK_FALSE(tr.update({1.3, {3, 0, 4}, R, FixSource::FlsFlc}));
  CHECK(tr.update({1.4, {3, 0, 4}, R, FixSource::Em}));  // 4th in a row: reset
  const DockEstimate e = tr.estimate();
  CHECK(e.resets == 1);
  CHECK(e.fixes_rejected == 4);
  CHECK((e.position - Eigen::Vector3d(3, 0, 4)).norm() == 0.0);
  CHECK(e.last_source == FixSource::Em);
}

TEST_CASE("a fix a little out of sequence (camera latency) is used, with its covariance grown by the lag", "[fusion]") {
  DockTracker tr;  // max_lag 2 s
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.01;
  tr.update({0.0, {0, 0, 2.5}, R, FixSource::FlsOnly});
  tr.update({1.0, {0, 0, 2.5}, R, FixSource::FlsOnly});
  CHECK(tr.update({0.7, {0.05, 0, 2.5}, R, FixSource::Aruco}));  // stamped 0.3 s before the filter time
  CHECK(tr.estimate().last_source == FixSource::Aruco);
  CHECK(tr.estimate().t == 1.0);                                 // the filter does not go back in time
  CHECK_FALSE(tr.update({-1.5, {0, 0, 2.5}, R, FixSource::Aruco})); // 2.5 s behind: stale
}

TEST_CASE("a persistent distractor does not take over a track while good fixes keep coming", "[fusion]") {
  DockTrackerConfig cfg;  // 5 rejections and 5 s without an accepted fix before a reset
  DockTracker tr(cfg);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.01;
  for (int i = 0; i < 40; ++i) {
    double t = 0.1 * i;
    // The sonar latches on to a float 25 m away on most pings; the dock is seen every 5th.
    if (i % 5 == 0) CHECK(tr.update({t, {0, 0, 2.5}, R, FixSource::FlsOnly}));
    else tr.update({t + 0.01, {20, -15, 2.5}, R, FixSource::FlsOnly});
  }
  CHECK(tr.estimate().resets == 0);
  CHECK(tr.estimate().position.head<2>().norm() < 0.1);
}

TEST_CASE("tracker is consistent on a heaving component with outliers", "[fusion]") {
  // The component holds north/east and heaves +-0.3 m at 0.16 Hz (peak acceleration
  // 0.3 (2 pi 0.16)^2 = 0.30 m/s^2); fixes at 5 Hz, sigma 0.03 m, 5% outliers 1-3 m off.
  std::mt19937 rng(20240611);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double sigma = 0.03, dt = 0.2;
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * sigma * sigma;
  DockTracker tr;
  int outliers = 0, outliers_used = 0, steps = 0;
  double nees_sum = 0.0, err2_sum = 0.0, err_max = 0.0;
  for (int i = 0; i < 520; ++i) {
    const double t = i * dt;
    const Eigen::Vector3d truth(25.0, -4.0, 6.0 + 0.3 * std::sin(2.0 * kPi * 0.16 * t));
    Eigen::Vector3d z = truth + sigma * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const bool outlier = i > 0 && unit(rng) < 0.05;
    if (outlier) {
      const Eigen::Vector3d dir = Eigen::Vector3d(noise(rng), noise(rng), noise(rng)).normalized();
      z += (1.0 + 2.0 * unit(rng)) * dir;
      ++outliers;
    }
    const bool used = tr.update({t, z, R, FixSource::FlsFlc});
    if (outlier && used) ++outliers_used;
    if (i < 20) continue;  // settle
    const DockEstimate e = tr.estimate();
    const Eigen::Vector3d err = e.position - truth;
    nees_sum += err.dot(e.position_covariance().ldlt().solve(err));
    err2_sum += err.squaredNorm();
    err_max = std::max(err_max, err.norm());
    ++steps;
  }
  const DockEstimate e = tr.estimate();
  const double nees = nees_sum / steps;
  INFO("mean NEES " << nees << ", rms " << std::sqrt(err2_sum / steps) << ", max " << err_max
                    << ", outliers " << outliers << ", rejected " << e.fixes_rejected);
  CHECK(steps == 500);
  CHECK(nees > 1.5);  // chi-square 3 DoF: mean 3
  CHECK(nees < 5.0);
  CHECK(outliers > 10);
  CHECK(outliers_used == 0);
  CHECK(e.fixes_rejected <= std::uint64_t(outliers + 10));  // ~1% of inliers at the 99% gate
  CHECK(e.resets == 0);
  CHECK(std::sqrt(err2_sum / steps) < 0.05);
  CHECK(err_max < 0.1);
}

TEST_CASE("fused covariance of the general fusion matches a Monte-Carlo spread", "[fusion]") {
  const Extrinsics e = Extrinsics::alice(Eigen::Vector3d(0.05, 0.1, 0.15));
  const Intrinsics k = hd();
  const SensorNoise n{0.05, 0.01, 2.0, 2.0};
  const SonarReturn s{8.0, 0.2};
  const double u = 1150.0, v = 700.0;
  const auto C = fused_covariance(s, u, v, k, e, n, FusionMethod::General);
  REQUIRE(C);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const int N = 20000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < N; ++i) {
    const auto p = fuse_general({s.range + n.range * g(rng), s.azimuth + n.azimuth * g(rng)},
                                u + n.u * g(rng), v + n.v * g(rng), k, e);
    if (!p) continue;  // not reached at 8 m; counted below
    pts.push_back(*p);
    mean += *p / N;
  }
  REQUIRE(pts.size() == std::size_t(N));
  for (const auto& p : pts) M += (p - mean) * (p - mean).transpose() / (N - 1);
  for (int i = 0; i < 3; ++i) CHECK(M(i, i) == Approx((*C)(i, i)).epsilon(0.05));
}
