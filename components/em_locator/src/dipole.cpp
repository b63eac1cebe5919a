#include "dockline/em_locator/dipole.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace dockline::em_locator {

Eigen::Vector3d dipole_field(const Eigen::Vector3d& p, const Dipole& dp) {
  const double d = p.norm();
  const Eigen::Vector3d m = dp.moment * dp.axis;
  return kMu0Over4Pi * (3.0 * m.dot(p) * p / std::pow(d, 5) - m / std::pow(d, 3));
}

Eigen::Matrix3d dipole_jacobian(const Eigen::Vector3d& p, const Dipole& dp) {
  const double d = p.norm(), d5 = std::pow(d, 5), d7 = std::pow(d, 7);
  const Eigen::Vector3d& u = dp.axis;
  const double up = u.dot(p);
  const Eigen::Matrix3d J = 3.0 * (p * u.transpose() + u * p.transpose() + up * Eigen::Matrix3d::Identity()) / d5 -
                            15.0 * up * p * p.transpose() / d7;
  return kMu0Over4Pi * dp.moment * J;
}

std::array<Eigen::Vector3d, 2> dipole_closed_form(const Eigen::Vector3d& B, const Dipole& dp,
                                                  const Eigen::Vector3d& azimuth_hint) {
  const Eigen::Vector3d& u = dp.axis;
  const double nb = B.norm();
  if (!(nb > 0)) return {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const double bz = B.dot(u);
  const Eigen::Vector3d bh_vec = B - bz * u;
  const double bh = bh_vec.norm();
  const double rho = std::min(1.0, bh * bh / (nb * nb));
  // 9 x^2 + (3 rho - 9) x + rho = 0, x = c^2; discriminant 9 (1 - rho)(9 - rho) >= 0 and the
  // roots straddle 1/3, so the sign of B_z = K (3 x - 1) picks one.
  const double disc = 3.0 * std::sqrt(std::max(0.0, (1.0 - rho) * (9.0 - rho)));
  const double x = std::clamp(((9.0 - 3.0 * rho) + (bz >= 0 ? disc : -disc)) / 18.0, 0.0, 1.0);
  const double c = std::sqrt(x), s = std::sqrt(1.0 - x);
  // Taking c >= 0: B_h = 3 K c s h, so the horizontal direction h is along B_h.
  Eigen::Vector3d h;
  if (bh > 1e-9 * nb) {
    h = bh_vec / bh;
  } else {
    h = azimuth_hint - azimuth_hint.dot(u) * u;
    if (h.norm() < 1e-12) h = u.unitOrthogonal();
    h.normalize();
  }
  const double K = nb / std::sqrt(1.0 + 3.0 * x);
  const double d = std::cbrt(kMu0Over4Pi * dp.moment / K);
  const Eigen::Vector3d p = d * (c * u + s * h);
  return {p, -p};
}

DipoleFit fit_dipole(const Eigen::Vector3d& A, const Eigen::Matrix3d& S, const Eigen::Vector3d& p0, const Dipole& dp,
                     const SolverConfig& cfg) {
  DipoleFit f;
  f.p = p0;
  Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success || p0.norm() < cfg.min_range) return f;
  const Eigen::Matrix3d Linv = llt.matrixL().solve(Eigen::Matrix3d::Identity());  // whitening S^-1/2
  auto cost_at = [&](const Eigen::Vector3d& p) { return (Linv * (dipole_field(p, dp) - A)).squaredNorm(); };
  double cost = cost_at(f.p), lambda = 1e-3;
  for (f.iterations = 0; f.iterations < cfg.max_iterations; ++f.iterations) {
    const Eigen::Matrix3d Jw = Linv * dipole_jacobian(f.p, dp);
    const Eigen::Vector3d rw = Linv * (dipole_field(f.p, dp) - A);
    const Eigen::Matrix3d H = Jw.transpose() * Jw;
    const Eigen::Vector3d g = Jw.transpose() * rw;
    bool accepted = false;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Eigen::Matrix3d Hd = H;
      Hd.diagonal() += lambda * H.diagonal().cwiseMax(1e-30);
      step = -Hd.ldlt().solve(g);
      if (!step.allFinite()) {
        lambda *= 10;
        continue;
      }
      const double limit = 0.5 * f.p.norm();
      if (step.norm() > limit) step *= limit / step.norm();
      const Eigen::Vector3d pn = f.p + step;
      const double cn = pn.norm() >= cfg.min_range ? cost_at(pn) : INFINITY;
      if (cn < cost) {
        f.p = pn, cost = cn, lambda = std::max(lambda / 3.0, 1e-9), accepted = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted || step.norm() < cfg.step_tolerance) {
      // No descent left: a minimum (exact or not; the caller judges the residual).
      f.converged = true;
      break;
    }
  }
  if (f.p.norm() > cfg.max_range) f.converged = false;
  const Eigen::Matrix3d Jw = Linv * dipole_jacobian(f.p, dp);
  f.covariance = (Jw.transpose() * Jw).inverse();
  f.cost = cost;
  f.residual_rms = std::sqrt((dipole_field(f.p, dp) - A).squaredNorm() / 3.0);
  return f;
}

}  // namespace dockline::em_locator
