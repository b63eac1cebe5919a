# The whole vehicle sensor chain in SIL: the simulator and the sonar driver
# (sim_sensors.launch.yaml), a GigE Vision camera on 127.0.0.1 serving rendered
# frames, and the real camera driver reading it through Aravis. All processes
# talk over DDS only.
#   dockline launch bringup/sim.launch.yaml [scenario:=...] [speed:=5.0] [camera_fps:=20.0]
# camera_fps is the camera's wall-clock frame rate: 4 Hz of simulated time at speed 5.
launch:
  - arg: {name: scenario, default: "$(find dockline)/config/scenarios/default.yaml"}
  - arg: {name: speed, default: "5.0"}
  - arg: {name: camera_fps, default: "20.0"}
  - arg: {name: vehicle_ns, default: vehicle}
  - arg: {name: sonar_range, default: "60.0"}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - include:
      file: sim_sensors.launch.yaml
      args: {scenario: $(var scenario), speed: $(var speed), vehicle_ns: $(var vehicle_ns), sonar_range: $(var sonar_range)}
  - container:
      name: sim_camera
      namespace: sim
      sim_time: true
      depends_on: [sim]
      components:
        - type: sim_camera::SimCamera
          name: camera
          params:
            scenario: $(var scenario)
            calibration_file: $(find dockline)/config/calibration/manta_g917.yaml
            render_rate: 4.0
  - container:
      name: camera
      namespace: $(var vehicle_ns)
      sim_time: true
      respawn: true
      # Aravis needs up to ~10 s to give up on a camera that vanished mid-stream
      # (the simulated camera stops at the same moment).
      shutdown_timeout: 15
      depends_on: [{process: sim_camera, ready: active, timeout: 30}]
      components:
        - type: camera_driver::CameraDriver
          name: camera_driver
          params_file: ../config/camera_driver.yaml
          params:
            camera: 127.0.0.1
            frame_rate: $(var camera_fps)
            calibration_file: $(find dockline)/config/calibration/manta_g917.yaml
