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

Roi FixBuilder::roi(const SonarReturn& s, double auv_depth, const Intrinsics& k, int w, int h) const {
  return compute_roi(s.range, s.azimuth, auv_depth, c_.depth_min, c_.depth_max, c_.roi_half_width,
                     c_.fls_half_aperture, k, ext_, w, h);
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
  f.covariance = R * Eigen::Vector3d(c_.noise.range * c_.noise.range, sa * sa, 4.0).asDiagonal() * R.transpose();
  return f;
}

std::optional<Fix> FixBuilder::fls_flc(const SonarReturn& s, double u, double v, const Intrinsics& k, const NavPose& nav,
                                       double t, Eigen::Vector3d* p_cam) const {
  auto pc = fuse_general(s, u, v, k, ext_);
  if (!pc || !registered(sonar_azimuth_of(*pc, ext_), s.azimuth, c_.registration_tol)) return std::nullopt;
  if (p_cam) *p_cam = *pc;
  auto cov_c = fused_covariance(s, u, v, k, ext_, c_.noise, FusionMethod::General);
  Fix f;
  f.t = t;
  f.source = FixSource::FlsFlc;
  f.position = camera_to_ned(*pc, cam_, nav);
  f.covariance = cov_c ? camera_cov_to_ned(*cov_c, cam_, nav) : Eigen::Matrix3d::Identity() * 0.01;
  return f;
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
