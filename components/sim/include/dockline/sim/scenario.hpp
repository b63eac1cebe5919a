#pragma once
// SIL world description (config/scenarios/*.yaml): where the vehicle starts, where
// the dock is, and how hard the sea is. Loaded and validated with the parameter
// machinery (nested keys become dotted names), so every mistake is reported as
// "file:line: scenario: key: what is wrong".
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dockline/base/params.hpp"

namespace dockline::sim {

struct Scenario {
  std::string file;
  std::string name;
  uint64_t seed = 1;
  double duration_s = 300;
  // Vehicle start (NED [m], yaw [rad]).
  Eigen::Vector3d vehicle_start{-50, 0, 3};
  double vehicle_yaw = 0;
  // Dock: surface platform position and heading, docking component depth.
  Eigen::Vector2d dock_ne{0, 0};
  double dock_yaw = 0;
  double component_depth = 2.5;
  double cable_length = 10;
  // Environment.
  Eigen::Vector2d current_ne{0, 0};       // mean current [m/s]
  double turbulence = 0;                  // [m/s] std of the current's fluctuation
  double wave_hs = 0, wave_tp = 6, wave_dir = 0;  // significant height [m], peak period [s], heading [rad]
  double attenuation = 0.1;               // water beam attenuation [1/m]
  double backscatter = 0;                 // [0..1]
  double ambient = 0.5;                   // daylight [0..1]
  int sun_glints = 0;
  double seabed_depth = 20;               // [m]
  double sound_speed = 1500;              // [m/s]
  // EM beacon in the docking component (Gutnik & Groper 2024): a vertical AC dipole.
  double beacon_hz = 17.0;                // [Hz]
  double beacon_moment = 10.0;            // [A m^2]
  // Sonar conditions (paper Table 3: the sea was "extremely noisy").
  double sonar_noise = 1.0;               // scale of additive noise and speckle [-]
  int sonar_stripes = 6;
  double sonar_spikes = 20;               // per ping
  double dvl_interference = 0.05;         // burst probability per ping
  // Distractors.
  bool vessel = false;
  Eigen::Vector3d vessel_position{15, 20, 0};  // NED of the hull centre at the surface
  double vessel_length = 12, vessel_beam = 4, vessel_draft = 1.5;
  bool pool = false;
  double pool_length = 9, pool_width = 3, pool_depth = 2.8;  // pool centred on pool_center
  Eigen::Vector2d pool_center{0, 0};
  std::vector<double> extra_floaters;     // [n, e, n, e, ...] small surface floats [m]
};

// The declarations (types, ranges, units, docs) of every scenario key.
const ParamSchema& scenario_schema();
// Loads and validates; throws Error with every problem, one "file:line: ..." per line.
Scenario load_scenario(const std::string& path);

}  // namespace dockline::sim
