# The SIL world and the vehicle computer (sensors, perception, fusion, guidance idle),
# without the dock computer; for tests of the perception chain.
launch:
  - arg: {name: scenario, default: "$(dirname)/near_dock.yaml"}
  - arg: {name: speed, default: "2.0"}
  - arg: {name: camera_fps, default: "8.0"}
  - arg: {name: vehicle_ns, default: vehicle}
  - arg: {name: use_roi, default: "false"}
  # The operator's briefing the vehicle gets (no defaults: each test says what it believes).
  - arg: {name: dock_depth}
  - arg: {name: last_known_dock}
  - include:
      file: ../../bringup/sim_world.launch.yaml
      args: {scenario: $(var scenario), speed: $(var speed), vehicle_ns: $(var vehicle_ns)}
  - include:
      file: ../../bringup/vehicle.launch.yaml
      args: {sim_time: "true", scenario: $(var scenario), camera_fps: $(var camera_fps), vehicle_ns: $(var vehicle_ns), use_roi: $(var use_roi), dock_depth: $(var dock_depth), last_known_dock: $(var last_known_dock)}
