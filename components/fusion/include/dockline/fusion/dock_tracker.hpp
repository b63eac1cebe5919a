// Kalman filter on the docking component's NED position: constant velocity, heave-aware
// process noise, chi-square gating of fixes, re-initialisation after repeated rejections.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace dockline::fusion {

enum class FixSource { None, FlsOnly, FlsFlc, Aruco, Em };

// A position fix of the docking component in NED (m), with its covariance (m^2).
struct Fix {
  double t{0.0};  // s
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d covariance{Eigen::Matrix3d::Identity()};
  FixSource source{FixSource::FlsFlc};
};

struct DockTrackerConfig {
  double accel_psd_horizontal{0.01};  // white-acceleration PSD, north/east, m^2/s^3
  double accel_psd_vertical{0.2};     // down: larger, the component heaves with the platform
  double initial_velocity_sigma{0.5};  // m/s
  double gate_chi2{11.34};             // Mahalanobis^2 threshold, 3 DoF 99%
  int max_consecutive_rejections{5};   // then re-initialise from the next rejected fix...
  double reset_quiet_s{5.0};           // ...if no fix was accepted for this long [s]
  double fls_only_vertical_sigma{2.0};  // m; floor on the depth sigma of FLS_ONLY fixes
  double max_age{5.0};                  // s without an accepted fix before invalid
  double max_lag{2.0};                  // s: an out-of-sequence fix older than the filter by more is stale
};

struct DockEstimate {
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  // NED, m
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};  // NED, m/s
  Eigen::Matrix<double, 6, 6> covariance{Eigen::Matrix<double, 6, 6>::Identity()};
  FixSource last_source{FixSource::None};
  double t{0.0};    // time of the estimate, s
  double age{0.0};  // s since the last accepted fix
  std::uint64_t fixes_used{0};
  std::uint64_t fixes_rejected{0};  // gated out (outliers) and stale
  std::uint64_t resets{0};
  bool valid{false};
  Eigen::Matrix3d position_covariance() const { return covariance.topLeftCorner<3, 3>(); }
};

class DockTracker {
 public:
  explicit DockTracker(DockTrackerConfig cfg = {});

  // Propagates the state to time t (s); no-op before the first fix or for t <= now.
  void predict(double t);
  // Predicts to fix.t, gates, updates. Returns true when the fix was used. A fix older
  // than the filter time is rejected as stale.
  bool update(const Fix& fix);
  DockEstimate estimate() const;
  // Last Mahalanobis^2 computed by update() (0 before any gated update).
  double last_nis() const { return last_nis_; }
  void reset();

 private:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  void initialise(const Fix& fix, const Eigen::Matrix3d& R);
  bool update_at(const Fix& fix, const Eigen::Matrix3d& R);  // fix.t >= filter time

  DockTrackerConfig cfg_;
  Vec6 x_{Vec6::Zero()};
  Mat6 P_{Mat6::Identity()};
  double t_{0.0};
  double last_accept_t_{0.0};  // [s] time of the last accepted (or initialising) fix
  double t_last_fix_{0.0};
  bool initialised_{false};
  int consecutive_rejections_{0};
  double last_nis_{0.0};
  FixSource last_source_{FixSource::None};
  std::uint64_t used_{0}, rejected_{0}, resets_{0};
};

}  // namespace dockline::fusion
