#pragma once
// The platform's heave as the dock's own sensors see it (paper §2.1: the winch holds the
// component's depth from its pressure sensor). A Kalman filter on a constant-acceleration
// model of the platform's depth p (down positive) driven by white jerk, with the drifting
// bias b of a motion sensor's heave rate:
//   x = [p, p', p'', b],  p_k+1 = F p_k + w   (F: constant acceleration over dt)
// Measurements, each taken `age` seconds before "now" (sensor latency, transport, sampling):
//   component pressure:  d - L = p(t - age)          ~ p - age p' + age^2/2 p''    (d: depth, L: payout then)
//   motion sensor rate:  r_up = -p'(t - age) + b      ~ -p' + age p'' + b
// The component depth now is p + L(now): the payout is the drum's encoder, exact and
// current, so only the platform is estimated. Plain C++, no DDS.
#include <array>

namespace dockline::winch_controller {

struct HeaveEstimatorConfig {
  double depth_noise = 0.002;      // [m] rms of one pressure-derived depth
  double jerk = 1.0;               // [m/s^3/sqrt(Hz)] white jerk driving the platform model
  double rate_noise = 0.005;       // [m/s] rms of one motion-sensor heave-rate sample
  double bias_drift = 0.002;       // [m/s/sqrt(s)] random walk of the heave-rate bias
};

class HeaveEstimator {
 public:
  explicit HeaveEstimator(const HeaveEstimatorConfig& c) : c_(c) {}

  // Forget everything (the next depth starts the filter again).
  void reset() { init_ = false; }
  bool initialised() const { return init_; }

  // Advances the model by dt [s]; the bias drifts only while a motion sensor is in use.
  void predict(double dt, bool motion_sensor);
  // Platform depth [m] down positive (component depth minus payout), measured age [s] ago.
  void update_depth(double platform_depth, double age);
  // Motion sensor heave rate [m/s] up positive, measured age [s] ago. Ignored before the
  // first depth (the rate alone does not place the platform).
  void update_heave_rate(double rate_up, double age);

  double depth() const { return x_[0]; }   // [m] down positive, now
  double rate() const { return x_[1]; }    // [m/s] down positive
  double accel() const { return x_[2]; }   // [m/s^2] down positive
  double bias() const { return x_[3]; }    // [m/s] of the motion sensor's heave rate
  double depth_std() const;                // [m] the filter's own 1-sigma

 private:
  void update(const std::array<double, 4>& h, double z, double r);

  HeaveEstimatorConfig c_;
  bool init_ = false;
  std::array<double, 4> x_{};
  std::array<std::array<double, 4>, 4> P_{};
};

}  // namespace dockline::winch_controller
