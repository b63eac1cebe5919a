#pragma once
// Turns the world (scenario + the poses of the moment) into what one sensor sees:
// acoustic scatterers and planes in the sonar frame. Object surfaces are sampled
// once, in their own frames, and moved with the world every ping.
#include <vector>

#include <Eigen/Geometry>

#include "dockline/sim/camera_model.hpp"
#include "dockline/base/dock_geometry.hpp"
#include "dockline/base/frames.hpp"
#include "dockline/sim/fls_model.hpp"
#include "dockline/sim/scenario.hpp"

namespace dockline::sim {

// The poses of one instant (from the simulator's ground truth).
struct WorldPoses {
  Eigen::Vector3d vehicle_p = Eigen::Vector3d::Zero();  // NED [m]
  Eigen::Vector3d vehicle_rpy = Eigen::Vector3d::Zero();  // [rad]
  Eigen::Vector3d component_p = Eigen::Vector3d::Zero();  // NED [m]
  double component_yaw = 0;                               // [rad]
  Eigen::Vector3d platform_p = Eigen::Vector3d::Zero();  // NED [m] (z = -heave)
  Eigen::Vector3d platform_rpy = Eigen::Vector3d::Zero();  // [rad]
};


// The sonar model's settings for a scenario's sea (noise, stripes, spikes, DVL, sound
// speed) on top of the sonar's own settings in `c`.
FlsConfig fls_config_for(const Scenario& sc, FlsConfig c);
// Noise seeds of the simulated sensors, derived from the scenario's seed so every
// consumer of one scenario (drivers, evaluation) renders the same sea.
uint64_t sonar_seed(const Scenario& sc);
uint64_t camera_seed(const Scenario& sc);

Eigen::Isometry3d body_to_world(const Eigen::Vector3d& p, const Eigen::Vector3d& rpy);
Eigen::Isometry3d sensor_to_world(const WorldPoses& w, const SensorMount& m);

class FlsSceneBuilder {
 public:
  FlsSceneBuilder(const Scenario& sc, const DockGeometry& geom);
  // The scene seen from the sonar (frame x forward, y right, z down) at the poses `w`.
  void build(const WorldPoses& w, const SensorMount& mount, FlsScene& out) const;
  std::size_t scatterer_count() const;

 private:
  struct Object {
    std::vector<Scatterer> local;  // in the object's own frame
    enum class Frame { World, Component, Platform } frame;
  };
  std::vector<Object> objects_;
  Scenario sc_;
};

// The camera optical frame (x right, y down, z forward) of a forward-looking camera
// mounted at `m`, in the world.
Eigen::Isometry3d camera_to_world(const WorldPoses& w, const SensorMount& m);
// What the camera sees: the component's pose, the surface above, the floaters, and
// the water and light of the scenario.
CameraScene build_camera_scene(const Scenario& sc, const DockGeometry& g, const WorldPoses& w, const SensorMount& m);

}  // namespace dockline::sim
