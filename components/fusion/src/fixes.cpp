#include "dockline/fusion/fixes.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace dockline::fusion {

FixBuilder::FixBuilder(const FixConfig& c) : c_(c) {
  const Eigen::Matrix3d R_b_s = c.mounts.sonar.R_body_sensor();
  cam_.R_b_c = c.mounts.camera.R_body_optical();
  cam_.t_b_c = c.mounts.camera.t_body;
  // eq. (9): P_c = R_s^c P_s + t_s^c, from the two mounts (any rotation).
  ext_.R_s_c = cam_.R_b_c.transpose() * R_b_s;
  ext_.t_s_c = cam_.R_b_c.transpose() * (c.mounts.sonar.t_body - c.mounts.camera.t_body);
}

Roi FixBuilder::roi(const SonarReturn& s, double auv_depth, const Intrinsics& k, int w, int h,
                    std::optional<double> half_aperture) const {
  return compute_roi(s.range, s.azimuth, auv_depth, c_.depth_min, c_.depth_max, c_.roi_half_width,
                     half_aperture.value_or(c_.fls_half_aperture), k, ext_, w, h);
}

Fix FixBuilder::fls_only(const SonarReturn& s, const NavPose& nav, double t) const {
  const Eigen::Vector3d sonar = body_to_ned(c_.mounts.sonar.t_body, nav);
  const double dz = c_.dock_depth - sonar.z();
  const double horiz = std::sqrt(std::max(0.0, s.range * s.range - dz * dz));
  const double bearing = nav.yaw + s.azimuth;
  Fix f;
  f.t = t;
  f.source = FixSource::FlsOnly;
  f.position = {sonar.x() + horiz * std::cos(bearing), sonar.y() + horiz * std::sin(bearing), c_.dock_depth};
  const double sa = c_.noise.azimuth * horiz;
  const Eigen::Matrix3d R = yaw_rotation(bearing);
  // The depth is the briefing's, not a measurement: σ 10 m, so that many sonar-only fixes
  // never outweigh one camera fix in depth.
  f.covariance = R * Eigen::Vector3d(c_.noise.range * c_.noise.range, sa * sa, 100.0).asDiagonal() * R.transpose();
  return f;
}

std::optional<Fix> FixBuilder::fls_flc(const SonarReturn& s, double u, double v, const Intrinsics& k, const NavPose& nav,
                                       double t, Eigen::Vector3d* p_cam) const {
  auto pc = fuse_general(s, u, v, k, ext_);
  if (!pc || !registered(sonar_azimuth_of(*pc, ext_), s.azimuth, c_.registration_tol)) return std::nullopt;
  return fls_flc_at(s, u, v, k, nav, t, *pc, p_cam);
}

Fix FixBuilder::fls_flc_at(const SonarReturn& s, double u, double v, const Intrinsics& k, const NavPose& nav, double t,
                           const Eigen::Vector3d& pc, Eigen::Vector3d* p_cam) const {
  if (p_cam) *p_cam = pc;
  auto cov_c = fused_covariance(s, u, v, k, ext_, c_.noise, FusionMethod::General);
  Fix f;
  f.t = t;
  f.source = FixSource::FlsFlc;
  f.position = camera_to_ned(pc, cam_, nav);
  f.covariance = cov_c ? camera_cov_to_ned(*cov_c, cam_, nav) : Eigen::Matrix3d::Identity() * 0.01;
  return f;
}

std::optional<Fix> FixBuilder::fls_flc_best(const SonarReturn& s, const std::vector<Eigen::Vector2d>& pixels,
                                            const Intrinsics& k, const NavPose& nav, double t, int* chosen,
                                            Eigen::Vector3d* p_cam) const {
  if (chosen) *chosen = -1;
  if (!(s.range <= c_.fuse_max_range)) return std::nullopt;
  int best = -1;
  double best_res = 0;
  Eigen::Vector3d best_pc;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    auto pc = fuse_general(s, pixels[i].x(), pixels[i].y(), k, ext_);
    if (!pc) continue;
    const double res = std::abs(std::remainder(sonar_azimuth_of(*pc, ext_) - s.azimuth, 2 * M_PI));
    if (res > c_.registration_tol || (best >= 0 && res >= best_res)) continue;
    best = static_cast<int>(i), best_res = res, best_pc = *pc;
  }
  if (chosen) *chosen = best;
  if (best < 0) return std::nullopt;
  const Eigen::Vector2d& px = pixels[static_cast<std::size_t>(best)];
  return fls_flc_at(s, px.x(), px.y(), k, nav, t, best_pc, p_cam);
}

SonarReturn FixBuilder::sonar_return_of(const Eigen::Vector3d& p_ned, const NavPose& nav) const {
  const Eigen::Vector3d sonar = body_to_ned(c_.mounts.sonar.t_body, nav);
  const Eigen::Matrix3d R_ned_s = body_to_ned_rotation(nav) * c_.mounts.sonar.R_body_sensor();
  const Eigen::Vector3d p_s = R_ned_s.transpose() * (p_ned - sonar);
  return SonarReturn{p_s.norm(), std::atan2(p_s.y(), p_s.x())};
}

Fix FixBuilder::aruco(const Eigen::Vector3d& p_cam, const Eigen::Matrix3d& cov_cam, const NavPose& nav, double t) const {
  Fix f;
  f.t = t;
  f.source = FixSource::Aruco;
  f.position = camera_to_ned(p_cam, cam_, nav);
  // 1 cm floor: the marker layout and the calibration are never exact.
  f.covariance = camera_cov_to_ned(cov_cam + Eigen::Matrix3d::Identity() * 1e-4, cam_, nav);
  return f;
}

Fix FixBuilder::em(const Eigen::Vector3d& p_body, const Eigen::Matrix3d& cov_body, const NavPose& nav, double t) const {
  Fix f;
  f.t = t;
  f.source = FixSource::Em;
  const Eigen::Matrix3d R = body_to_ned_rotation(nav);
  f.position = body_to_ned(p_body, nav);
  f.covariance = R * (cov_body + Eigen::Matrix3d::Identity() * 1e-4) * R.transpose();
  return f;
}

}  // namespace dockline::fusion
