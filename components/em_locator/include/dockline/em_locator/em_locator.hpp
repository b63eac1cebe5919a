// EM locator: lock-in demodulation of the magnetometer at the beacon frequency, dipole
// inversion in the world frame, prior-initialised tracking with jump rejection, and the
// fix in the vehicle body frame. Plain types, SI units, NED / FRD; no DDS.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "dockline/base/frames.hpp"
#include "dockline/em_locator/dipole.hpp"
#include "dockline/em_locator/lockin.hpp"

namespace dockline::em_locator {

// The vehicle's navigation at one time: body origin in NED [m], ZYX Euler angles [rad].
struct NavSample {
  double t = 0;  // [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0, pitch = 0, yaw = 0;
};

using dockline::body_to_ned_rotation;  // base/frames.hpp

struct EmLocatorConfig {
  LockInConfig lockin;
  SolverConfig solver;
  Dipole beacon;                                    // axis in NED (vertical), moment amplitude
  Eigen::Vector3d sensor_body{0.3, 0.0, -0.05};     // [m] magnetometer in the body frame
  double detection_level = 3e-8;                    // [T] |A| below: not detected
  double min_snr = 5.0;                             // [-] |A| / |sigma_A| below: not detected
  double max_residual_ratio = 4.0;                  // [-] residual / per-axis amplitude sigma above: bad fit
  double init_gate = 0.5;                           // [m] solution to prior distance at (re)initialisation
  double gate_distance = 0.15;                      // [m] accepted jump between consecutive solutions...
  double gate_speed = 0.5;                          // [m/s] ...plus this much per second since the last one
  int max_rejections = 10;                          // consecutive gate rejections: track lost
  double track_timeout = 3.0;                       // [s] without an accepted solution: track lost
  double prior_max_age = 30.0;                      // [s] older priors do not (re)initialise
  double nav_max_gap = 0.5;                         // [s] nav must bracket the window centre this closely
  double position_sigma_floor = 0.01;               // [m] added to the covariance: motion within the window, nav
};

enum class EmStatus {
  NoData,          // too few magnetometer samples in the window
  NoNav,           // no navigation at the window centre
  BelowDetection,  // amplitude under the detection level or the SNR
  NoPrior,         // detected but no track and no fresh prior to start one
  NoSolution,      // the dipole fit did not converge
  HighResidual,    // the field is not one vertical dipole (or too noisy)
  Rejected,        // the solution jumps away from the track (or the prior)
  Ok,
};
const char* em_status_name(EmStatus s);

struct EmFixResult {
  EmStatus status = EmStatus::NoData;
  bool valid = false;
  double t = 0;                                              // [s] window centre: time of validity
  Eigen::Vector3d position_body = Eigen::Vector3d::Zero();   // [m] beacon from the vehicle origin, FRD
  Eigen::Matrix3d covariance_body = Eigen::Matrix3d::Zero(); // [m^2]
  Eigen::Vector3d beacon_ned = Eigen::Vector3d::Zero();      // [m] beacon in NED
  Eigen::Vector3d relative_ned = Eigen::Vector3d::Zero();    // [m] beacon - sensor, NED
  Eigen::Vector3d amplitude_body = Eigen::Vector3d::Zero();  // [T] demodulated amplitude, sign fitted to the model
  double amplitude = 0;                                      // [T] |A|
  double snr = 0;                                            // [-] |A| / |sigma_A|
  double residual = 0;  // [T] RMS per axis of what one vertical dipole does not explain (fit + off-phase part)
  bool tracking = false;  // a track exists after this update
};

class EmLocator {
 public:
  explicit EmLocator(EmLocatorConfig cfg = {});
  const EmLocatorConfig& config() const { return cfg_; }
  // Runtime change of the detection, fit and gating settings; the demodulator's settings
  // (frequency, window, detrend) and the buffered samples are kept.
  void set_thresholds(const EmLocatorConfig& c);

  SampleStatus add_magnetometer(double t, const Eigen::Vector3d& b_body);
  // false (and counted) for non-finite or out-of-order samples.
  bool add_nav(const NavSample& n);
  // Beacon position in NED from another sensor (ArUco at the handshake, the dock tracker).
  // Used to start (or restart) a track; while tracking, the previous solution is the prior.
  bool set_prior(double t, const Eigen::Vector3d& beacon_ned);
  // Demodulates the window ending at the newest sample and solves.
  EmFixResult update();
  void reset_track() { tracking_ = false; rejections_ = 0; }

  std::optional<NavSample> nav_at(double t) const;
  std::uint64_t refused_nav() const { return refused_nav_; }
  std::uint64_t refused_samples() const;
  std::uint64_t status_count(EmStatus s) const { return counts_[static_cast<int>(s)]; }
  const LockIn& lockin() const { return lockin_; }

 private:
  EmLocatorConfig cfg_;
  LockIn lockin_;
  std::deque<NavSample> nav_;
  std::optional<double> t_last_sample_;
  std::optional<std::pair<double, Eigen::Vector3d>> prior_;
  bool tracking_ = false;
  Eigen::Vector3d track_ned_ = Eigen::Vector3d::Zero();
  double t_track_ = 0;
  int rejections_ = 0;
  std::uint64_t refused_nav_ = 0;
  std::uint64_t counts_[8] = {};
};

}  // namespace dockline::em_locator
