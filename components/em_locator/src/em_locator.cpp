#include "dockline/em_locator/em_locator.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "dockline/base/frames.hpp"

namespace dockline::em_locator {


const char* em_status_name(EmStatus s) {
  switch (s) {
    case EmStatus::NoData: return "no_data";
    case EmStatus::NoNav: return "no_nav";
    case EmStatus::BelowDetection: return "below_detection";
    case EmStatus::NoPrior: return "no_prior";
    case EmStatus::NoSolution: return "no_solution";
    case EmStatus::HighResidual: return "high_residual";
    case EmStatus::Rejected: return "rejected";
    case EmStatus::Ok: return "ok";
  }
  return "?";
}

EmLocator::EmLocator(EmLocatorConfig cfg) : cfg_(cfg), lockin_(cfg.lockin) { cfg_.beacon.axis.normalize(); }

void EmLocator::set_thresholds(const EmLocatorConfig& c) {
  const LockInConfig keep = cfg_.lockin;
  cfg_ = c;
  cfg_.lockin = keep;
  cfg_.beacon.axis.normalize();
}

SampleStatus EmLocator::add_magnetometer(double t, const Eigen::Vector3d& b_body) {
  const SampleStatus s = lockin_.push(t, b_body);
  if (s == SampleStatus::Ok) t_last_sample_ = t;
  return s;
}

std::uint64_t EmLocator::refused_samples() const {
  return lockin_.refused(SampleStatus::NonFinite) + lockin_.refused(SampleStatus::OutOfRange) +
         lockin_.refused(SampleStatus::OutOfOrder);
}

bool EmLocator::add_nav(const NavSample& n) {
  if (!std::isfinite(n.t) || !n.position.allFinite() || !std::isfinite(n.roll) || !std::isfinite(n.pitch) ||
      !std::isfinite(n.yaw) || (!nav_.empty() && n.t <= nav_.back().t)) {
    ++refused_nav_;
    return false;
  }
  nav_.push_back(n);
  // Enough history to reach the centre of a window ending now, with margin.
  while (nav_.size() > 2 && nav_.front().t < n.t - 2.0 * cfg_.lockin.window - 2.0 * cfg_.nav_max_gap) nav_.pop_front();
  return true;
}

std::optional<NavSample> EmLocator::nav_at(double t) const {
  if (nav_.empty()) return std::nullopt;
  if (t <= nav_.front().t) {
    if (nav_.front().t - t > cfg_.nav_max_gap) return std::nullopt;
    return nav_.front();
  }
  if (t >= nav_.back().t) {
    if (t - nav_.back().t > cfg_.nav_max_gap) return std::nullopt;
    return nav_.back();
  }
  std::size_t i = 1;
  while (nav_[i].t < t) ++i;
  const NavSample& a = nav_[i - 1];
  const NavSample& b = nav_[i];
  if (b.t - a.t > 2.0 * cfg_.nav_max_gap) return std::nullopt;
  const double w = (t - a.t) / (b.t - a.t);
  auto lerp_angle = [w](double x, double y) { return x + w * std::remainder(y - x, 2.0 * M_PI); };
  NavSample n;
  n.t = t;
  n.position = a.position + w * (b.position - a.position);
  n.roll = lerp_angle(a.roll, b.roll), n.pitch = lerp_angle(a.pitch, b.pitch), n.yaw = lerp_angle(a.yaw, b.yaw);
  return n;
}

bool EmLocator::set_prior(double t, const Eigen::Vector3d& beacon_ned) {
  if (!std::isfinite(t) || !beacon_ned.allFinite()) return false;
  prior_ = {t, beacon_ned};
  return true;
}

EmFixResult EmLocator::update() {
  EmFixResult r;
  auto done = [&](EmStatus s) {
    r.status = s;
    r.valid = s == EmStatus::Ok;
    r.tracking = tracking_;
    ++counts_[static_cast<int>(s)];
    return r;
  };
  if (!t_last_sample_) return done(EmStatus::NoData);
  const auto d = lockin_.demodulate(*t_last_sample_);
  if (!d) return done(EmStatus::NoData);
  r.t = d->t_center;
  if (tracking_ && d->t_center - t_track_ > cfg_.track_timeout) tracking_ = false, rejections_ = 0;
  const auto nav = nav_at(d->t_center);
  if (!nav) return done(EmStatus::NoNav);

  // The dipole axis is vertical in the world: solve in NED with the attitude at the
  // window centre.
  const Eigen::Matrix3d R = body_to_ned_rotation(nav->roll, nav->pitch, nav->yaw);
  const Eigen::Vector3d A = R * d->amplitude;
  const Eigen::Vector3d sig = d->amplitude_sigma.cwiseMax(1e-15);
  const Eigen::Matrix3d S = R * sig.cwiseAbs2().asDiagonal() * R.transpose();
  r.amplitude_body = d->amplitude;
  r.amplitude = A.norm();
  r.snr = r.amplitude / sig.norm();
  if (r.amplitude < cfg_.detection_level || r.snr < cfg_.min_snr) return done(EmStatus::BelowDetection);

  const Eigen::Vector3d sensor_ned = nav->position + R * cfg_.sensor_body;
  Eigen::Vector3d prior_ned;
  if (tracking_) {
    prior_ned = track_ned_;
  } else if (prior_ && std::abs(d->t_center - prior_->first) <= cfg_.prior_max_age) {
    prior_ned = prior_->second;
  } else {
    return done(EmStatus::NoPrior);
  }
  const Eigen::Vector3d p0 = prior_ned - sensor_ned;

  // The field is even in p and the demodulated sign is unknown: four exact solutions for
  // A = +-B(p). Fit from the prior and from each closed-form solution, keep the good fit
  // nearest the prior.
  const double sigma_axis = sig.norm() / std::sqrt(3.0);
  struct Candidate {
    DipoleFit fit;
    double sign, residual, distance;
  };
  std::optional<Candidate> best, best_any;
  for (double sgn : {1.0, -1.0}) {
    const Eigen::Vector3d target = sgn * A;
    const auto cf = dipole_closed_form(target, cfg_.beacon, p0);
    for (const Eigen::Vector3d& start : {p0, cf[0], cf[1]}) {
      if (!start.allFinite() || start.norm() < cfg_.solver.min_range) continue;
      DipoleFit f = fit_dipole(target, S, start, cfg_.beacon, cfg_.solver);
      if (!f.converged || !f.p.allFinite()) continue;
      const double res = std::sqrt(f.residual_rms * f.residual_rms + d->orthogonal_rms * d->orthogonal_rms);
      Candidate c{f, sgn, res, (f.p - p0).norm()};
      if (!best_any || c.residual < best_any->residual) best_any = c;
      if (res <= cfg_.max_residual_ratio * sigma_axis && (!best || c.distance < best->distance)) best = c;
    }
  }
  if (!best_any) return done(EmStatus::NoSolution);
  const Candidate& c = best ? *best : *best_any;
  r.relative_ned = c.fit.p;
  r.beacon_ned = sensor_ned + c.fit.p;
  r.position_body = cfg_.sensor_body + R.transpose() * c.fit.p;
  // The fit's covariance is the noise's alone; the beacon's heave and the vehicle's motion
  // within the window (the fix is their window average) add roughly a fixed amount.
  r.covariance_body = R.transpose() * c.fit.covariance * R +
                      std::pow(cfg_.position_sigma_floor, 2) * Eigen::Matrix3d::Identity();
  r.residual = c.residual;
  r.amplitude_body = c.sign * d->amplitude;
  if (!best) return done(EmStatus::HighResidual);

  const double gate = tracking_ ? cfg_.gate_distance + cfg_.gate_speed * std::max(0.0, d->t_center - t_track_)
                                : cfg_.init_gate;
  if (c.distance > gate) {
    if (tracking_ && ++rejections_ >= cfg_.max_rejections) tracking_ = false, rejections_ = 0;
    return done(EmStatus::Rejected);
  }
  tracking_ = true;
  rejections_ = 0;
  track_ned_ = r.beacon_ned;
  t_track_ = d->t_center;
  // Keep the demodulator's sign on the branch that fits, so the reported amplitude keeps
  // one sign while the track lasts.
  if (c.sign < 0) lockin_.flip_sign_reference();
  return done(EmStatus::Ok);
}

}  // namespace dockline::em_locator
