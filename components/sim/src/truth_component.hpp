#pragma once
// Glue for the simulated sensors (their *_component.cpp): the poses of a ground-truth sample.
#include "dockline/sim/scene.hpp"
#include "dockline/topics.hpp"

namespace dockline::sim {

inline WorldPoses poses_from_truth(const topics::m::GroundTruth& g) {
  WorldPoses w;
  w.vehicle_p = {g.vehicle_position[0], g.vehicle_position[1], g.vehicle_position[2]};
  w.vehicle_rpy = {g.vehicle_rpy[0], g.vehicle_rpy[1], g.vehicle_rpy[2]};
  w.component_p = {g.dock_position[0], g.dock_position[1], g.dock_position[2]};
  w.component_yaw = g.platform_yaw;
  w.platform_p = {g.platform_position[0], g.platform_position[1], g.platform_position[2]};
  w.platform_rpy = {g.platform_roll, g.platform_pitch, g.platform_yaw};
  return w;
}

}  // namespace dockline::sim
