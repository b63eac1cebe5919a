// FLS-FLC fusion (paper §3.2-3.3): camera model (eq. 5-6), FLS->FLC extrinsics (eq. 7-11),
// fused 3-D fix (eq. 12-13 and an exact general form), ROI (eq. 14-16), registration,
// first-order covariance of a fix, camera -> body -> NED frames. Plain types, SI units,
// angles in radians; no DDS, no OpenCV.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "dockline/base/camera_model.hpp"
#include "dockline/base/frames.hpp"

namespace dockline::fusion {

// The camera model is base's (eq. 5-6 with plumb_bob distortion): the same one the
// camera detector and the simulator use. Pixels are those of the full calibrated image.
using Intrinsics = PinholeCamera;
using dockline::CameraAngles;

// eq. (6): azimuth and elevation of the ray through pixel (u, v).
CameraAngles angles_from_pixel(double u, double v, const Intrinsics& k);
// Inverse of eq. (6).
Eigen::Vector2d pixel_from_angles(const CameraAngles& a, const Intrinsics& k);
// eq. (5). Requires p_c.z() > 0.
Eigen::Vector2d project(const Eigen::Vector3d& p_c, const Intrinsics& k);
// Ray through (u, v), distortion removed, scaled so that its z component is 1.
Eigen::Vector3d ray_from_pixel(double u, double v, const Intrinsics& k);

// FLS -> FLC transform, eq. (9): P_c = R_s_c * P_s + t_s_c, so t_s_c is the FLS origin
// expressed in the camera frame (metres).
struct Extrinsics {
  Eigen::Matrix3d R_s_c{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d t_s_c{Eigen::Vector3d::Zero()};

  // eq. (7) with its (3,3) entry corrected to c(theta)c(psi) (printed: s(theta)s(psi),
  // which is not a rotation). Structurally eq. (7) is Rz(phi) * Ry(psi) * Rx(theta): phi
  // turns about z_s, psi about y_s and theta about x_s (the text names psi for x_s and
  // theta for y_s; the matrix, which is what reproduces eq. (11), is followed here).
  static Extrinsics from_angles(double psi, double theta, double phi, Eigen::Vector3d t);
  // eq. (11): FLS x fwd / y right / z down -> camera x right (= y_s), y down (= z_s),
  // z forward (= x_s). Equals from_angles(-pi/2, 0, -pi/2, t).
  static Extrinsics alice(Eigen::Vector3d t);
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_s) const { return R_s_c * p_s + t_s_c; }
  Eigen::Vector3d to_sonar(const Eigen::Vector3d& p_c) const;
};

// eq. (7) exactly as printed, typo included; kept so the tests can show the discrepancy.
Eigen::Matrix3d eq7_as_printed(double psi, double theta, double phi);

// A sonar return: range r (m), azimuth theta_s (rad, positive towards +y_s).
struct SonarReturn {
  double range{0.0};
  double azimuth{0.0};
};

// eq. (12)-(13), the paper's closed form for the eq. (11) configuration under cos(phi_s)~1:
// z_c = r cos(theta_s) + x_s^c, x_c and y_c from the camera ray. x_s^c is the forward
// offset of the FLS origin seen from the camera, i.e. t_s_c.z() in the eq. (11) mount.
Eigen::Vector3d fuse_eq13(const SonarReturn& s, double u, double v, const Intrinsics& k,
                          double x_s_c);

// Exact for any extrinsics: the point P_c = lambda * ray(u, v), lambda > 0, whose distance
// from the FLS origin is r, |R^T (P_c - t)| = r (a quadratic in lambda; the far root).
// theta_s does not enter the position (range + ray fix it); check it with registered().
// nullopt when the ray does not reach range r in front of the camera.
std::optional<Eigen::Vector3d> fuse_general(const SonarReturn& s, double u, double v,
                                            const Intrinsics& k, const Extrinsics& e);

// Registration: theta_c and theta_s match within tol (rad). The paper's condition
// theta_c = theta_s holds for the eq. (11) mount with co-located sensors.
bool registered(double theta_c, double theta_s, double tol);
// Azimuth of a camera-frame point as seen by the FLS: atan2(y_s, x_s). Use with registered()
// for a general mount.
double sonar_azimuth_of(const Eigen::Vector3d& p_c, const Extrinsics& e);

// Region of interest in the image, pixels, inclusive, clipped to the image.
struct Roi {
  int u_min{0};
  int u_max{-1};
  int v_min{0};
  int v_max{-1};
  bool valid{false};
  // Unclipped values of eq. (14)-(16), for inspection.
  double u_lo{0.0}, u_hi{0.0}, v_lo{0.0}, v_hi{0.0}, x_c{0.0}, z_c{0.0}, y_c_min{0.0},
      y_c_max{0.0};
};

// eq. (14)-(16). r, theta_s: the FLS return; auv_depth Z (m, down positive); d_min, d_max:
// deployment depth limits of the docking component (m); w: half width of the window (m);
// theta_s_max: the FLS vertical half aperture (rad). The sonar point (phi_s = 0) is taken
// through the extrinsics to get x_c, z_c. u bounds are ordered (eq. 14 as printed gives
// u_min > u_max for z_c > 0). y_c^min also honours d_min: max{-Z, d_min - Z, -r sin};
// with d_min = 0 this is eq. (16) as printed.
Roi compute_roi(double r, double theta_s, double auv_depth, double d_min, double d_max,
                double w, double theta_s_max, const Intrinsics& k, const Extrinsics& e,
                int image_w, int image_h);

// One-sigma sensor noise for a fused fix.
struct SensorNoise {
  double range{0.05};    // m
  double azimuth{0.01};  // rad
  double u{2.0};         // px
  double v{2.0};         // px
};

enum class FusionMethod { Eq13, General };

// First-order covariance of the fused camera-frame point, J diag(sigma^2) J^T, with J the
// numeric Jacobian of the fusion w.r.t. (r, theta_s, u, v). nullopt if fusion fails.
std::optional<Eigen::Matrix3d> fused_covariance(const SonarReturn& s, double u, double v,
                                                const Intrinsics& k, const Extrinsics& e,
                                                const SensorNoise& n, FusionMethod m);

// Camera optical frame -> vehicle body (x fwd, y right, z down): p_b = R_b_c p_c + t_b_c.
struct Mount {
  Eigen::Matrix3d R_b_c{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d t_b_c{Eigen::Vector3d::Zero()};  // camera origin in body frame, m
  // Forward-looking camera: optical z = body x, optical x = body y, optical y = body z.
  static Mount forward_camera(Eigen::Vector3d t_b_c);
};

// Navigation pose of the vehicle body in NED: position (m), Euler angles (rad).
struct NavPose {
  double north{0.0}, east{0.0}, depth{0.0};
  double roll{0.0}, pitch{0.0}, yaw{0.0};
};

// R_n_b = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d body_to_ned_rotation(const NavPose& nav);
Eigen::Vector3d camera_to_body(const Eigen::Vector3d& p_c, const Mount& m);
Eigen::Vector3d body_to_ned(const Eigen::Vector3d& p_b, const NavPose& nav);
Eigen::Vector3d camera_to_ned(const Eigen::Vector3d& p_c, const Mount& m, const NavPose& nav);
// Rotates a camera-frame covariance into NED (navigation uncertainty not included).
Eigen::Matrix3d camera_cov_to_ned(const Eigen::Matrix3d& cov_c, const Mount& m,
                                  const NavPose& nav);

}  // namespace dockline::fusion
