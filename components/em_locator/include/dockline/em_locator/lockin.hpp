// Lock-in demodulation of a 3-axis magnetometer stream at the EM beacon's known
// frequency, over a sliding window. Plain types, SI units (s, T); no DDS.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include <Eigen/Core>

namespace dockline::em_locator {

struct LockInConfig {
  double frequency = 17.0;  // [Hz] beacon frequency f
  double window = 1.0;      // [s] length T of the sliding window
  int detrend_order = 2;    // polynomial removed with the sinusoid: 0 constant (earth field + bias), 1, 2 (yawing)
  int min_samples = 20;     // fewer samples in the window: no result
  double max_field = 1e-3;  // [T] larger |B| is not a magnetometer reading (malformed sample)
};

// Why a sample was refused.
enum class SampleStatus { Ok, NonFinite, OutOfRange, OutOfOrder };

// One demodulated window. Per axis k the fit is
//   b_k(t) = poly_k(t) + I_k sin(w (t - t0)) + Q_k cos(w (t - t0)),  w = 2 pi f.
// A single dipole gives a linearly polarised field: the points (I_k, Q_k) lie on one line
// through the origin, along the unit phasor u = (cos phi, sin phi); the amplitude vector
// is A_k = u . (I_k, Q_k) and its sign follows u, kept continuous from window to window.
struct Demodulated {
  double t_center = 0;                                   // [s] middle of the window (time of validity)
  double t_end = 0;                                      // [s] last sample used
  int n = 0;                                             // samples used
  Eigen::Vector3d in_phase = Eigen::Vector3d::Zero();    // [T] I_k
  Eigen::Vector3d quadrature = Eigen::Vector3d::Zero();  // [T] Q_k
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();   // [T] A_k, signed
  Eigen::Vector3d amplitude_sigma = Eigen::Vector3d::Zero();  // [T] one-sigma noise of A_k
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      // [T] static part at t_center (earth field + bias)
  Eigen::Vector3d noise_rms = Eigen::Vector3d::Zero();   // [T] per-sample RMS of the fit residual
  double phase = 0;                                      // [rad] phi, angle of u in the (I, Q) plane
  double orthogonal_rms = 0;  // [T] RMS over axes of the part of (I, Q) off the line u: not a single dipole
};

class LockIn {
 public:
  explicit LockIn(LockInConfig cfg = {});
  const LockInConfig& config() const { return cfg_; }
  // Appends one sample (body frame). Refused samples are counted and change nothing.
  SampleStatus push(double t, const Eigen::Vector3d& b);
  // Fits the samples of (t_end - T, t_end]; empty when there are too few of them or the
  // stream is sampled below 2.2 f (aliasing) over the window.
  std::optional<Demodulated> demodulate(double t_end);
  // Forgets the samples and the sign reference.
  void reset();
  // Flips the sign reference (the dipole solver found the other sign fits the prior).
  void flip_sign_reference() { phase_ref_ = -phase_ref_; }

  std::uint64_t refused(SampleStatus s) const { return refused_[static_cast<int>(s)]; }
  std::size_t buffered() const { return buf_.size(); }

 private:
  struct Sample {
    double t;
    Eigen::Vector3d b;
  };
  LockInConfig cfg_;
  std::deque<Sample> buf_;
  std::optional<double> t0_;  // phase origin: the first sample ever (keeps w (t - t0) small)
  Eigen::Vector2d phase_ref_{0, 0};  // unit phasor of the last window (0: none yet)
  std::uint64_t refused_[4] = {0, 0, 0, 0};
};

}  // namespace dockline::em_locator
