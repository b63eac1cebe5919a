#include "dockline/winch_controller/heave_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace dockline::winch_controller {

void HeaveEstimator::predict(double dt, bool motion_sensor) {
  if (!init_ || dt <= 0) return;
  // x = F x; P = F P F' + Q (white jerk of spectral density jerk^2; bias random walk).
  const double t2 = dt * dt / 2;
  x_[0] += dt * x_[1] + t2 * x_[2];
  x_[1] += dt * x_[2];
  const double F[4][4] = {{1, dt, t2, 0}, {0, 1, dt, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  double FP[4][4] = {};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) FP[i][j] += F[i][k] * P_[k][j];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += FP[i][k] * F[j][k];
      P_[i][j] = s;
    }
  const double q = c_.jerk * c_.jerk;
  const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  P_[0][0] += q * d5 / 20, P_[0][1] += q * d4 / 8, P_[0][2] += q * d3 / 6;
  P_[1][0] += q * d4 / 8, P_[1][1] += q * d3 / 3, P_[1][2] += q * d2 / 2;
  P_[2][0] += q * d3 / 6, P_[2][1] += q * d2 / 2, P_[2][2] += q * dt;
  if (motion_sensor) P_[3][3] += c_.bias_drift * c_.bias_drift * dt;
}

void HeaveEstimator::update(const std::array<double, 4>& h, double z, double r) {
  std::array<double, 4> ph{};  // P h'
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) ph[i] += P_[i][k] * h[k];
  double s = r, y = z;
  for (int k = 0; k < 4; ++k) s += h[k] * ph[k], y -= h[k] * x_[k];
  for (int i = 0; i < 4; ++i) x_[i] += ph[i] / s * y;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) P_[i][j] -= ph[i] * ph[j] / s;
}

void HeaveEstimator::update_depth(double platform_depth, double age) {
  const double r = c_.depth_noise * c_.depth_noise;
  if (!init_) {
    // Still platform, bias unknown: the first sample places it.
    x_ = {platform_depth, 0, 0, 0};
    P_ = {};
    P_[0][0] = r, P_[1][1] = 0.5 * 0.5, P_[2][2] = 1.0, P_[3][3] = 0.02 * 0.02;
    init_ = true;
    return;
  }
  update({1, -age, age * age / 2, 0}, platform_depth, r);
}

void HeaveEstimator::update_heave_rate(double rate_up, double age) {
  if (!init_) return;
  update({0, -1, age, 1}, rate_up, c_.rate_noise * c_.rate_noise);
}

double HeaveEstimator::depth_std() const { return std::sqrt(std::max(0.0, P_[0][0])); }

}  // namespace dockline::winch_controller
