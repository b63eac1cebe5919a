#pragma once
// The simulated world: vehicle dynamics with a holonomic pilot, waves and the
// surface platform, the winch cable and docking component, contact and latch,
// navigation and sensor errors. Pure C++ (no DDS), stepped at a fixed rate.
#include <array>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "dockline/base/dock_geometry.hpp"
#include "dockline/sim/scenario.hpp"

namespace dockline::sim {

// AUV (SPARUS II-class: 60 kg, 2 m, 3 knots; paper Table 2).
struct VehicleParams {
  double mass = 60;                 // [kg]
  double added_mass_surge = 6, added_mass_sway = 45, added_mass_heave = 45;  // [kg]
  double inertia_yaw = 20;          // [kg m^2] incl. added inertia
  double lin_damp[4] = {8, 40, 40, 10};     // surge, sway, heave [N s/m], yaw [N m s]
  double quad_damp[4] = {25, 150, 150, 15}; // [N s^2/m^2], [N m s^2]
  double max_thrust[4] = {60, 30, 30, 12};  // [N] surge, sway, heave; yaw [N m]
  double max_speed = 1.54;          // [m/s] 3 knots
  double buoyancy = 1.5;            // [N] net upward force (slightly positive)
  double length = 2.0, diameter = 0.23;     // [m] hull
  // Latch plate on top of the hull at the centre of gravity.
  Eigen::Vector3d latch_plate{0, 0, -0.115};
};

struct Setpoint {
  // World waypoint (position NED + yaw) or body velocity; axes may be disabled.
  bool is_velocity = false;
  Eigen::Vector4d value = Eigen::Vector4d::Zero();   // x/y/z [m or m/s], yaw [rad or rad/s]
  std::array<bool, 4> disable{false, false, false, false};
  double max_speed = 0;             // [m/s] 0: the vehicle's maximum
  int priority = 0;
  double stamp = -1e9;              // [s] sim time received
};

struct VehicleState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();     // NED [m]
  double yaw = 0, roll = 0, pitch = 0;             // [rad]
  Eigen::Vector3d v = Eigen::Vector3d::Zero();     // body velocity over ground (u, v, w) [m/s]
  double r = 0;                                    // yaw rate [rad/s]
  Eigen::Vector3d v_ned() const;                   // velocity over ground in NED
};

struct NavEstimate {
  Eigen::Vector3d p;         // NED [m] with INS/DVL drift
  double depth, altitude;    // [m]
  Eigen::Vector3d v;         // body velocity [m/s] (DVL)
  double roll, pitch, yaw;   // [rad]
  double r;                  // [rad/s]
};

class World {
 public:
  World(const Scenario& sc, const DockGeometry& geom = {}, const VehicleParams& vp = {});

  void step(double dt);               // advance physics by dt [s]
  double time() const { return t_; }

  // Commands in.
  void set_setpoint(const Setpoint& sp);        // arbitration by priority, then newest
  void set_winch_speed(double line_speed);      // [m/s] payout rate (+ = lower); clamped by the plant
  void set_winch_brake(bool on) { winch_brake_ = on; }  // drum brake: stops the drum at 20 m/s^2, overrides the speed
  void set_magnet(bool on) { magnet_on_ = on; }
  void set_beacon(bool on) { beacon_on_ = on; }

  // Truth.
  const VehicleState& vehicle() const { return veh_; }
  Eigen::Vector3d component_position() const { return comp_p_; }
  Eigen::Vector3d component_velocity() const { return comp_v_; }
  double component_yaw() const { return sc_.dock_yaw; }
  Eigen::Vector3d platform_position() const;    // NED of the platform reference point (z = heave, down positive)
  double platform_heave() const { return -wave_elevation(sc_.dock_ne) ; }
  double platform_roll() const { return plat_roll_; }
  double platform_pitch() const { return plat_pitch_; }
  double payout() const { return payout_; }
  double winch_line_speed() const { return winch_speed_; }
  double line_pull() const;                     // [N] cable tension at the drum
  double platform_heave_rate() const;           // [m/s] up positive
  bool contact() const { return contact_; }
  double contact_speed() const { return contact_speed_; }
  double max_contact_speed() const { return max_contact_speed_; }
  bool latched() const { return latched_; }
  bool magnet_on() const { return magnet_on_; }
  double wave_elevation(const Eigen::Vector2d& ne) const;  // surface elevation [m], up positive

  // Sensors (with their errors; seeded).
  NavEstimate nav();
  double vehicle_pressure_depth();              // [m], Keller-like resolution and noise
  double component_pressure_depth();            // [m], Bar02-like
  Eigen::Vector3d magnetometer();               // [T] body frame: beacon dipole (AC) + earth + bias + noise
  double beacon_frequency() const { return beacon_hz_; }

  const Scenario& scenario() const { return sc_; }
  const DockGeometry& geometry() const { return geom_; }
  const VehicleParams& vehicle_params() const { return vp_; }

 private:
  void step_vehicle(double dt);
  void step_dock(double dt);
  void check_contact();
  Eigen::Vector4d pilot_force(const Setpoint& sp, double dt);

  Scenario sc_;
  DockGeometry geom_;
  VehicleParams vp_;
  double t_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  VehicleState veh_;
  std::optional<Setpoint> sp_;
  Eigen::Vector3d pilot_i_ = Eigen::Vector3d::Zero(), pilot_goal_ = Eigen::Vector3d::Zero();  // pilot integral [m s]
  // Waves: sum of components sampled from a JONSWAP spectrum.
  struct WaveComp { double a, w, k, phase; };
  std::vector<WaveComp> waves_;
  double plat_roll_ = 0, plat_pitch_ = 0;
  // Winch and component.
  double payout_ = 0, winch_speed_cmd_ = 0, winch_speed_ = 0;
  bool winch_brake_ = false;
  Eigen::Vector3d comp_p_, comp_v_ = Eigen::Vector3d::Zero();
  double comp_acc_z_ = 0;
  bool magnet_on_ = true, beacon_on_ = true, latched_ = false;
  bool contact_ = false;
  double contact_speed_ = 0, max_contact_speed_ = 0;
  // Current fluctuation (Ornstein-Uhlenbeck).
  Eigen::Vector2d current_fluct_ = Eigen::Vector2d::Zero();
  // Navigation drift.
  Eigen::Vector3d nav_err_ = Eigen::Vector3d::Zero(), nav_drift_vel_ = Eigen::Vector3d::Zero();
  double yaw_bias_ = 0;
  Eigen::Vector3d mag_bias_;
  double beacon_hz_;        // [Hz] EM beacon frequency (scenario)
  double beacon_moment_;    // [A m^2] dipole moment amplitude (scenario)
};

}  // namespace dockline::sim
