#pragma once
// What the operator tells the vehicle before a mission: where the dock is believed to be.
// At sea that is a GPS fix of the platform and the depth the dock was asked to hold, off
// by metres and decimetres; in SIL the errors are drawn from the scenario's seed
// (`operator.dock_sigma_h`, `operator.depth_sigma`), so nothing the vehicle starts from is
// the scenario's true dock. `dockline mission run` and the evaluations brief with this.
#include <Eigen/Core>

#include "dockline/sim/scenario.hpp"

namespace dockline::sim {

struct OperatorBriefing {
  Eigen::Vector2d dock_ne{0, 0};  // [m] believed platform position north, east
  double dock_depth = 0;          // [m] believed docking component depth (>= 0)
};

// Deterministic in the scenario's seed: the same scenario always gives the same briefing.
OperatorBriefing operator_briefing(const Scenario& sc);

}  // namespace dockline::sim
