// Magnetic dipole model of the EM beacon and its inversion: field, Jacobian, the closed
// form for a known axis, and Levenberg-Marquardt from a prior. World frame (NED), SI units.
#pragma once

#include <array>

#include <Eigen/Core>

namespace dockline::em_locator {

constexpr double kMu0Over4Pi = 1e-7;  // [T m/A]

// A point dipole of known axis and moment amplitude (the beacon's AC moment at its peak).
struct Dipole {
  Eigen::Vector3d axis{0, 0, 1};  // unit vector, world frame (vertical)
  double moment = 2.0;            // [A m^2]
};

// B(p) = mu0/(4 pi) (3 (m.p) p / d^5 - m / d^3), d = |p|. p is the sensor seen from the
// dipole or the reverse: B(p) = B(-p).
Eigen::Vector3d dipole_field(const Eigen::Vector3d& p, const Dipole& dp);
// dB/dp = mu0 M/(4 pi) (3 (p u^T + u p^T + (u.p) I) / d^5 - 15 (u.p) p p^T / d^7), symmetric.
Eigen::Matrix3d dipole_jacobian(const Eigen::Vector3d& p, const Dipole& dp);

// Every p with dipole_field(p) = B, closed form: the direction of B fixes the polar angle
// theta of p about the axis (B_h^2/|B|^2 = 9 c^2 (1 - c^2) / (1 + 3 c^2), c = cos theta, the
// root chosen by the sign of B_z = K (3 c^2 - 1)) and its azimuth (along B_h); |B| = K
// sqrt(1 + 3 c^2), K = mu0 M/(4 pi d^3), fixes d. Two answers, p and -p. When B has no
// horizontal part the azimuth is undetermined and is taken from `azimuth_hint` (e.g. the prior).
std::array<Eigen::Vector3d, 2> dipole_closed_form(const Eigen::Vector3d& B, const Dipole& dp,
                                                  const Eigen::Vector3d& azimuth_hint);

struct SolverConfig {
  int max_iterations = 30;
  double step_tolerance = 1e-7;  // [m] converged when a step is shorter
  double min_range = 0.05;       // [m] the model is not trusted closer (the sim clamps at 0.05 m)
  double max_range = 10.0;       // [m] no solution beyond
};

struct DipoleFit {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();           // [m] solution
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // [m^2] (J^T S^-1 J)^-1
  double cost = 0;                                       // [-] chi^2 of the fit, (B - A)^T S^-1 (B - A)
  double residual_rms = 0;                               // [T] RMS over axes of B(p) - A
  int iterations = 0;
  bool converged = false;
};

// Levenberg-Marquardt on A = B(p), weighted by the amplitude covariance S (world frame),
// started at p0. Steps are limited to half the current range so the 1/d^3 model cannot
// throw the iterate through the dipole.
DipoleFit fit_dipole(const Eigen::Vector3d& A, const Eigen::Matrix3d& S, const Eigen::Vector3d& p0, const Dipole& dp,
                     const SolverConfig& cfg = {});

}  // namespace dockline::em_locator
