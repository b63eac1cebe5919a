# The SIL world and the vehicle computer (sensors, perception, fusion, guidance idle),
# without the dock computer; for tests of the perception chain.
# In lockstep by default (as sim.launch.yaml): each step waits for every process, so a
# loaded machine slows the run down but never lets the camera's fixes fall behind the
# pings (open loop under load, LED detections came too late to fuse: issue 16's flaky
# test). lockstep:=false paces the world at `speed` with a free-running camera.
launch:
  - arg: {name: scenario, default: "$(dirname)/near_dock.yaml"}
  - arg: {name: speed, default: "2.0"}
  - arg: {name: lockstep, default: "true", choices: ["true", "false"]}
  - arg: {name: camera_trigger, default: "On", choices: ["On", "Off"]}
  - arg: {name: camera_rate, default: "4.0"}
  - arg: {name: camera_fps, default: "8.0"}
  - arg: {name: vehicle_ns, default: vehicle}
  - arg: {name: use_roi, default: "false"}
  # The operator's briefing the vehicle gets (no defaults: each test says what it believes).
  - arg: {name: dock_depth}
  - arg: {name: last_known_dock}
  - env: {name: DOCKLINE_LOCKSTEP, value: $(var lockstep)}
  - include:
      file: ../../bringup/sim_world.launch.yaml
      args:
        scenario: $(var scenario)
        speed: $(var speed)
        vehicle_ns: $(var vehicle_ns)
        camera_render_rate: $(var camera_rate)
        lockstep_processes: "[sim, sim_camera, sonar, camera, navigation, safety]"
  - include:
      file: ../../bringup/vehicle.launch.yaml
      args: {sim_time: "true", scenario: $(var scenario), camera_fps: $(var camera_fps), camera_trigger: $(var camera_trigger), camera_trigger_rate: $(var camera_rate), camera_packet_size: "16384", vehicle_ns: $(var vehicle_ns), use_roi: $(var use_roi), dock_depth: $(var dock_depth), last_known_dock: $(var last_known_dock)}
