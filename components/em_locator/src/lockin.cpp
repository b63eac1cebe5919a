#include "dockline/em_locator/lockin.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace dockline::em_locator {

LockIn::LockIn(LockInConfig cfg) : cfg_(cfg) {}

void LockIn::reset() {
  buf_.clear();
  t0_.reset();
  phase_ref_.setZero();
}

SampleStatus LockIn::push(double t, const Eigen::Vector3d& b) {
  auto refuse = [&](SampleStatus s) {
    ++refused_[static_cast<int>(s)];
    return s;
  };
  if (!std::isfinite(t) || !b.allFinite()) return refuse(SampleStatus::NonFinite);
  if (b.norm() > cfg_.max_field) return refuse(SampleStatus::OutOfRange);
  if (!buf_.empty() && t <= buf_.back().t) return refuse(SampleStatus::OutOfOrder);
  if (!t0_) t0_ = t;
  buf_.push_back({t, b});
  // Keep two windows: demodulate() may be asked for a slightly older end time.
  while (!buf_.empty() && buf_.front().t < t - 2.0 * cfg_.window) buf_.pop_front();
  return SampleStatus::Ok;
}

std::optional<Demodulated> LockIn::demodulate(double t_end) {
  const double t_start = t_end - cfg_.window;
  std::size_t first = 0, last = 0;  // [first, last)
  while (first < buf_.size() && buf_[first].t <= t_start) ++first;
  last = first;
  while (last < buf_.size() && buf_[last].t <= t_end) ++last;
  const int n = static_cast<int>(last - first);
  const int np = cfg_.detrend_order + 3;
  if (n < std::max(cfg_.min_samples, np + 2)) return std::nullopt;
  const double span = buf_[last - 1].t - buf_[first].t;
  // Mean rate over the window must stay above Nyquist with some margin.
  if (span <= 0 || (n - 1) / span < 2.2 * cfg_.frequency) return std::nullopt;

  // Least-squares lock-in: sinusoid at f plus a low-order polynomial, one design matrix for
  // the three axes. Unlike multiply-and-average it removes the static field exactly for
  // any window length and irregular sample times.
  const double tc = 0.5 * (buf_[first].t + buf_[last - 1].t);
  const double half = std::max(0.5 * span, 1e-6);
  const double w = 2.0 * M_PI * cfg_.frequency;
  Eigen::MatrixXd X(n, np);
  Eigen::MatrixXd Y(n, 3);
  for (int i = 0; i < n; ++i) {
    const auto& s = buf_[first + static_cast<std::size_t>(i)];
    const double tau = (s.t - tc) / half;
    double pw = 1.0;
    for (int k = 0; k <= cfg_.detrend_order; ++k, pw *= tau) X(i, k) = pw;
    const double ph = w * (s.t - *t0_);
    X(i, np - 2) = std::sin(ph);
    X(i, np - 1) = std::cos(ph);
    Y.row(i) = s.b.transpose();
  }
  const Eigen::MatrixXd XtX = X.transpose() * X;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(XtX);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXd C = ldlt.solve(Eigen::MatrixXd::Identity(np, np));  // (X^T X)^-1
  const Eigen::MatrixXd beta = C * (X.transpose() * Y);                       // np x 3
  const Eigen::MatrixXd res = Y - X * beta;

  Demodulated d;
  d.t_center = tc;
  d.t_end = buf_[last - 1].t;
  d.n = n;
  d.in_phase = beta.row(np - 2).transpose();
  d.quadrature = beta.row(np - 1).transpose();
  d.offset = beta.row(0).transpose();
  Eigen::Vector3d var;  // per-sample residual variance per axis
  for (int k = 0; k < 3; ++k) var[k] = res.col(k).squaredNorm() / std::max(1, n - np);
  d.noise_rms = var.cwiseSqrt();

  // Principal direction of the three (I_k, Q_k) points: angle of the major axis of their
  // 2x2 scatter matrix, phi = atan2(2 S_iq, S_ii - S_qq) / 2.
  const double sii = d.in_phase.squaredNorm(), sqq = d.quadrature.squaredNorm();
  const double siq = d.in_phase.dot(d.quadrature);
  double phi = 0.5 * std::atan2(2.0 * siq, sii - sqq);
  Eigen::Vector2d u(std::cos(phi), std::sin(phi));
  Eigen::Vector3d a = d.in_phase * u.x() + d.quadrature * u.y();
  // Consistent sign: keep the phasor on the side of the previous window's; with no history,
  // make the strongest axis positive.
  bool flip = false;
  if (phase_ref_.squaredNorm() > 0) {
    flip = u.dot(phase_ref_) < 0;
  } else {
    Eigen::Index kmax;
    a.cwiseAbs().maxCoeff(&kmax);
    flip = a[kmax] < 0;
  }
  if (flip) u = -u, a = -a;
  d.phase = std::atan2(u.y(), u.x());
  d.amplitude = a;
  const Eigen::Matrix2d Ciq = C.bottomRightCorner<2, 2>();
  const double g = u.dot(Ciq * u);
  for (int k = 0; k < 3; ++k) d.amplitude_sigma[k] = std::sqrt(var[k] * g);
  const Eigen::Vector3d orth = -d.in_phase * u.y() + d.quadrature * u.x();
  d.orthogonal_rms = std::sqrt(orth.squaredNorm() / 3.0);
  // Move the sign reference only on a clear signal, so noise does not randomise it.
  if (a.norm() > 5.0 * d.amplitude_sigma.norm()) phase_ref_ = u;
  return d;
}

}  // namespace dockline::em_locator
