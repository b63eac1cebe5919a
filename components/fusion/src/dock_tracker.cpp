#include "dockline/fusion/dock_tracker.hpp"

#include <Eigen/Cholesky>

namespace dockline::fusion {

DockTracker::DockTracker(DockTrackerConfig cfg) : cfg_(cfg) {}

void DockTracker::reset() {
  initialised_ = false;
  consecutive_rejections_ = 0;
  last_source_ = FixSource::None;
}

void DockTracker::initialise(const Fix& fix, const Eigen::Matrix3d& R) {
  x_.setZero();
  x_.head<3>() = fix.position;
  last_accept_t_ = fix.t;
  P_.setZero();
  P_.topLeftCorner<3, 3>() = R;
  P_.bottomRightCorner<3, 3>() =
      Eigen::Matrix3d::Identity() * cfg_.initial_velocity_sigma * cfg_.initial_velocity_sigma;
  t_ = fix.t;
  t_last_fix_ = fix.t;
  initialised_ = true;
  consecutive_rejections_ = 0;
  last_source_ = fix.source;
  ++used_;
}

void DockTracker::predict(double t) {
  if (!initialised_ || t <= t_) return;
  const double dt = t - t_;
  Mat6 F = Mat6::Identity();
  F.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * dt;
  // Continuous white-acceleration model, per axis q [dt^3/3 dt^2/2; dt^2/2 dt].
  const Eigen::Vector3d q(cfg_.accel_psd_horizontal, cfg_.accel_psd_horizontal,
                          cfg_.accel_psd_vertical);
  Mat6 Q = Mat6::Zero();
  Q.topLeftCorner<3, 3>() = (q * dt * dt * dt / 3.0).asDiagonal();
  Q.topRightCorner<3, 3>() = (q * dt * dt / 2.0).asDiagonal();
  Q.bottomLeftCorner<3, 3>() = (q * dt * dt / 2.0).asDiagonal();
  Q.bottomRightCorner<3, 3>() = (q * dt).asDiagonal();
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  t_ = t;
}

bool DockTracker::update(const Fix& fix) {
  Eigen::Matrix3d R = 0.5 * (fix.covariance + fix.covariance.transpose());
  if (fix.source == FixSource::FlsOnly) {  // depth assumed, not measured
    const double floor = cfg_.fls_only_vertical_sigma * cfg_.fls_only_vertical_sigma;
    if (R(2, 2) < floor) R(2, 2) = floor;
  }
  if (!initialised_) {
    initialise(fix, R);
    return true;
  }
  Fix late = fix;
  if (fix.t < t_) {
    // Out of sequence (the camera's fixes come later than the sonar's, and the estimate
    // is published ahead): within max_lag, use it now with its covariance grown by what
    // the filter's velocity uncertainty allows over the lag; older ones are stale.
    const double lag = t_ - fix.t;
    if (lag > cfg_.max_lag) {
      ++rejected_;
      return false;
    }
    R += lag * lag * P_.bottomRightCorner<3, 3>();
    late.t = t_;
  }
  return update_at(late, R);
}

bool DockTracker::update_at(const Fix& fix, const Eigen::Matrix3d& R) {
  predict(fix.t);
  const Eigen::Vector3d y = fix.position - x_.head<3>();
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + R;
  const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
  last_nis_ = y.dot(S_ldlt.solve(y));
  if (!(last_nis_ <= cfg_.gate_chi2)) {
    ++rejected_;
    // Start again only after a burst of rejections AND a quiet spell without any accepted fix:
    // a persistent distractor (a float the sonar latched on to) must not take over a good track.
    if (++consecutive_rejections_ > cfg_.max_consecutive_rejections && fix.t - last_accept_t_ >= cfg_.reset_quiet_s) {
      // The target moved or the track was wrong: start again from this fix.
      ++resets_;
      --rejected_;  // counted above; it is used after all
      initialise(fix, R);
      return true;
    }
    return false;
  }
  consecutive_rejections_ = 0;
  last_accept_t_ = fix.t;
  // K = P H^T S^-1 with H = [I 0]
  const Eigen::Matrix<double, 6, 3> PHt = P_.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = S_ldlt.solve(PHt.transpose()).transpose();
  x_ += K * y;
  // Joseph form keeps P symmetric positive definite.
  Mat6 IKH = Mat6::Identity();
  IKH.leftCols<3>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  t_last_fix_ = fix.t;
  last_source_ = fix.source;
  ++used_;
  return true;
}

DockEstimate DockTracker::estimate() const {
  DockEstimate e;
  e.fixes_used = used_;
  e.fixes_rejected = rejected_;
  e.resets = resets_;
  if (!initialised_) return e;
  e.position = x_.head<3>();
  e.velocity = x_.tail<3>();
  e.covariance = P_;
  e.last_source = last_source_;
  e.t = t_;
  e.age = t_ - t_last_fix_;
  e.valid = e.age <= cfg_.max_age;
  return e;
}

}  // namespace dockline::fusion
