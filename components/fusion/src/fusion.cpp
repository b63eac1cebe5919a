#include "dockline/fusion/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace dockline::fusion {

CameraAngles angles_from_pixel(double u, double v, const Intrinsics& k) { return k.angles(u, v); }  // eq. (6)

Eigen::Vector2d pixel_from_angles(const CameraAngles& a, const Intrinsics& k) { return k.pixel(a); }

Eigen::Vector2d project(const Eigen::Vector3d& p_c, const Intrinsics& k) {  // eq. (5)
  Eigen::Vector2d px;
  k.project(p_c, px);
  return px;
}

Eigen::Vector3d ray_from_pixel(double u, double v, const Intrinsics& k) { return k.ray(u, v); }

Eigen::Matrix3d eq7_as_printed(double psi, double theta, double phi) {
  const double cps = std::cos(psi), sps = std::sin(psi);
  const double cth = std::cos(theta), sth = std::sin(theta);
  const double cph = std::cos(phi), sph = std::sin(phi);
  Eigen::Matrix3d R;
  R << cps * cph, sth * sps * cph - cth * sph, cth * sps * cph + sth * sph,  //
      cps * sph, sth * sps * sph + cth * cph, cth * sps * sph - sth * cph,   //
      -sps, sth * cps, sth * sps;
  return R;
}

Extrinsics Extrinsics::from_angles(double psi, double theta, double phi, Eigen::Vector3d t) {
  // eq. (7), (3,3) corrected; identical to Rz(phi) * Ry(psi) * Rx(theta).
  Eigen::Matrix3d R = eq7_as_printed(psi, theta, phi);
  R(2, 2) = std::cos(theta) * std::cos(psi);
  return {R, t};
}

Extrinsics Extrinsics::alice(Eigen::Vector3d t) {
  Eigen::Matrix3d R;  // eq. (11)
  R << 0, 1, 0,  //
      0, 0, 1,   //
      1, 0, 0;
  return {R, t};
}

Eigen::Vector3d Extrinsics::to_sonar(const Eigen::Vector3d& p_c) const {
  return R_s_c.transpose() * (p_c - t_s_c);
}

Eigen::Vector3d fuse_eq13(const SonarReturn& s, double u, double v, const Intrinsics& k,
                          double x_s_c) {
  const double z_c = s.range * std::cos(s.azimuth) + x_s_c;  // eq. (12)
  const Eigen::Vector3d ray = k.ray(u, v);
  return {ray.x() * z_c, ray.y() * z_c, z_c};  // eq. (13)
}

std::optional<Eigen::Vector3d> fuse_general(const SonarReturn& s, double u, double v,
                                            const Intrinsics& k, const Extrinsics& e) {
  // |lambda d - t|^2 = r^2 (R is orthonormal): a lambda^2 - 2 b lambda + c = 0.
  const Eigen::Vector3d d = ray_from_pixel(u, v, k);
  const double a = d.squaredNorm();
  const double b = d.dot(e.t_s_c);
  const double c = e.t_s_c.squaredNorm() - s.range * s.range;
  const double disc = b * b - a * c;
  if (!(disc >= 0.0) || s.range <= 0.0) return std::nullopt;
  const double lambda = (b + std::sqrt(disc)) / a;  // the far root: in front of the camera
  if (!(lambda > 0.0)) return std::nullopt;
  return Eigen::Vector3d(lambda * d);
}

bool registered(double theta_c, double theta_s, double tol) {
  return std::abs(std::remainder(theta_c - theta_s, 2.0 * std::numbers::pi)) <= tol;
}

double sonar_azimuth_of(const Eigen::Vector3d& p_c, const Extrinsics& e) {
  const Eigen::Vector3d p_s = e.to_sonar(p_c);
  return std::atan2(p_s.y(), p_s.x());
}

Roi compute_roi(double r, double theta_s, double auv_depth, double d_min, double d_max,
                double w, double theta_s_max, const Intrinsics& k, const Extrinsics& e,
                int image_w, int image_h) {
  Roi roi;
  // The sonar point with phi_s = 0 (eq. 10) in the camera frame.
  const Eigen::Vector3d p_c =
      e.to_camera(Eigen::Vector3d(r * std::cos(theta_s), r * std::sin(theta_s), 0.0));
  roi.x_c = p_c.x();
  roi.z_c = p_c.z();
  if (!(roi.z_c > 0.0) || image_w <= 0 || image_h <= 0) return roi;
  // eq. (14); as printed u_min uses x_c + w, which is the larger for z_c > 0: ordered here.
  // The window's edges go through the camera model (distortion included; eq. 14-15 are
  // its pinhole case).
  const double ua = project({roi.x_c + w, 0.0, roi.z_c}, k).x();
  const double ub = project({roi.x_c - w, 0.0, roi.z_c}, k).x();
  roi.u_lo = std::min(ua, ub);
  roi.u_hi = std::max(ua, ub);
  // eq. (16), camera y down; d_min - Z >= -Z for d_min >= 0, so d_min = 0 is as printed.
  const double reach = r * std::sin(theta_s_max);
  roi.y_c_min = std::max({-auv_depth, d_min - auv_depth, -reach});
  roi.y_c_max = std::min(std::max(0.0, d_max - auv_depth), reach);
  // eq. (15)
  roi.v_lo = project({roi.x_c, roi.y_c_min, roi.z_c}, k).y();
  roi.v_hi = project({roi.x_c, roi.y_c_max, roi.z_c}, k).y();
  if (roi.y_c_min > roi.y_c_max) return roi;
  const double u0 = std::max(0.0, std::floor(roi.u_lo));
  const double u1 = std::min(double(image_w - 1), std::ceil(roi.u_hi));
  const double v0 = std::max(0.0, std::floor(roi.v_lo));
  const double v1 = std::min(double(image_h - 1), std::ceil(roi.v_hi));
  if (u0 > u1 || v0 > v1) return roi;
  roi.u_min = int(u0);
  roi.u_max = int(u1);
  roi.v_min = int(v0);
  roi.v_max = int(v1);
  roi.valid = true;
  return roi;
}

std::optional<Eigen::Matrix3d> fused_covariance(const SonarReturn& s, double u, double v,
                                                const Intrinsics& k, const Extrinsics& e,
                                                const SensorNoise& n, FusionMethod m) {
  auto fuse = [&](const Eigen::Vector4d& x) -> std::optional<Eigen::Vector3d> {
    const SonarReturn sr{x(0), x(1)};
    if (m == FusionMethod::Eq13) return fuse_eq13(sr, x(2), x(3), k, e.t_s_c.z());
    return fuse_general(sr, x(2), x(3), k, e);
  };
  const Eigen::Vector4d x0(s.range, s.azimuth, u, v);
  const Eigen::Vector4d h(1e-6 * std::max(1.0, s.range), 1e-7, 1e-4, 1e-4);
  Eigen::Matrix<double, 3, 4> J;
  for (int i = 0; i < 4; ++i) {  // central differences
    Eigen::Vector4d xp = x0, xm = x0;
    xp(i) += h(i);
    xm(i) -= h(i);
    const auto fp = fuse(xp), fm = fuse(xm);
    if (!fp || !fm) return std::nullopt;
    J.col(i) = (*fp - *fm) / (2.0 * h(i));
  }
  const Eigen::Vector4d var(n.range * n.range, n.azimuth * n.azimuth, n.u * n.u, n.v * n.v);
  return Eigen::Matrix3d(J * var.asDiagonal() * J.transpose());
}

Mount Mount::forward_camera(Eigen::Vector3d t_b_c) {
  Eigen::Matrix3d R;  // columns: optical x, y, z in body axes
  R << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return {R, t_b_c};
}

Eigen::Matrix3d body_to_ned_rotation(const NavPose& nav) {
  return dockline::body_to_ned_rotation(nav.roll, nav.pitch, nav.yaw);
}

Eigen::Vector3d camera_to_body(const Eigen::Vector3d& p_c, const Mount& m) {
  return m.R_b_c * p_c + m.t_b_c;
}

Eigen::Vector3d body_to_ned(const Eigen::Vector3d& p_b, const NavPose& nav) {
  return Eigen::Vector3d(nav.north, nav.east, nav.depth) + body_to_ned_rotation(nav) * p_b;
}

Eigen::Vector3d camera_to_ned(const Eigen::Vector3d& p_c, const Mount& m, const NavPose& nav) {
  return body_to_ned(camera_to_body(p_c, m), nav);
}

Eigen::Matrix3d camera_cov_to_ned(const Eigen::Matrix3d& cov_c, const Mount& m,
                                  const NavPose& nav) {
  const Eigen::Matrix3d R = body_to_ned_rotation(nav) * m.R_b_c;
  return R * cov_c * R.transpose();
}

}  // namespace dockline::fusion
