// bench sim: how fast the SIL world runs on this machine: physics at 100 Hz, the
// sonar rendered at 10 Hz (512 x 500) and the camera at 4 Hz at full resolution,
// all on one thread, as fast as possible.
#include <cstdio>

#include "cli.hpp"
#include "dockline/core/clock.hpp"
#include "dockline/base/error.hpp"
#include "dockline/base/frames.hpp"
#include "dockline/sim/camera_model.hpp"
#include "dockline/sim/fls_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/sim/world.hpp"

namespace dockline::cli {

int bench_sim(Args& a) {
  std::string scenario = a.option("--scenario").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/scenarios/default.yaml");
  std::string calib = a.option("--calibration").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/calibration/manta_g917.yaml");
  double duration = a.number("--duration", 20, 1, 3600);
  double sonar_hz = a.number("--sonar-rate", 10, 0, 100);
  double camera_hz = a.number("--camera-rate", 4, 0, 60);
  a.no_more_options();
  auto sc = sim::load_scenario(scenario);
  sim::World world(sc);
  DockGeometry geom;
  sim::FlsConfig fc;
  fc.beams = 512;
  fc.bins = 500;
  sim::FlsModel fls(fc);
  sim::FlsSceneBuilder builder(sc, geom);
  sim::CameraModel cam(sim::CameraIntrinsics::load(calib), geom, sc.seed);
  const VehicleMounts mounts = load_vehicle_mounts(std::string(DOCKLINE_SOURCE_DIR) + "/config/vehicle.yaml");
  const SensorMount sonar_mount = mounts.sonar, cam_mount = mounts.camera;
  // A straight approach, so the dock fills more of the sensors as the run goes on.
  sim::Setpoint sp;
  sp.value = {sc.dock_ne.x() - 3, sc.dock_ne.y(), sc.component_depth, 0};
  sp.max_speed = 1.0;
  world.set_setpoint(sp);
  sim::FlsScene scene;
  cv::Mat ping, frame;
  const double dt = 0.01;
  const int steps = static_cast<int>(duration / dt);
  const int sonar_every = sonar_hz > 0 ? static_cast<int>(1.0 / (sonar_hz * dt) + 0.5) : 0;
  const int cam_every = camera_hz > 0 ? static_cast<int>(1.0 / (camera_hz * dt) + 0.5) : 0;
  double sonar_ns = 0, cam_ns = 0;
  int pings = 0, frames = 0;
  int64_t t0 = Clock::steady_ns();
  for (int k = 0; k < steps; ++k) {
    world.step(dt);
    if ((sonar_every && k % sonar_every == 0) || (cam_every && k % cam_every == 0)) {
      sim::WorldPoses w;
      const auto& v = world.vehicle();
      w.vehicle_p = v.p;
      w.vehicle_rpy = {v.roll, v.pitch, v.yaw};
      w.component_p = world.component_position();
      w.component_yaw = world.component_yaw();
      w.platform_p = world.platform_position();
      w.platform_rpy = {world.platform_roll(), world.platform_pitch(), world.component_yaw()};
      if (sonar_every && k % sonar_every == 0) {
        int64_t s = Clock::steady_ns();
        builder.build(w, sonar_mount, scene);
        fls.render(scene, static_cast<uint64_t>(pings++), ping);
        sonar_ns += static_cast<double>(Clock::steady_ns() - s);
      }
      if (cam_every && k % cam_every == 0) {
        int64_t s = Clock::steady_ns();
        cam.render(sim::build_camera_scene(sc, geom, w, cam_mount), static_cast<uint64_t>(frames++), frame);
        cam_ns += static_cast<double>(Clock::steady_ns() - s);
      }
    }
  }
  double wall = static_cast<double>(Clock::steady_ns() - t0) * 1e-9;
  std::printf("simulated %.1f s in %.2f s wall: %d pings (%dx%d), %d camera frames (%dx%d), one thread\n", duration,
              wall, pings, fc.beams, fc.bins, frames, cam.intrinsics().width, cam.intrinsics().height);
  std::printf("bench-sim realtime_factor=%.2f camera_render_ms=%.2f sonar_render_ms=%.2f\n", duration / wall,
              frames ? cam_ns / frames * 1e-6 : 0.0, pings ? sonar_ns / pings * 1e-6 : 0.0);
  return 0;
}

}  // namespace dockline::cli
