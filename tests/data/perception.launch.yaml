# SIL sensors plus the perception chain (sonar detector, camera detector, fusion)
# composed in one process; for tests of the perception chain.
launch:
  - arg: {name: scenario, default: "$(dirname)/near_dock.yaml"}
  - arg: {name: speed, default: "2.0"}
  - arg: {name: camera_fps, default: "8.0"}
  - arg: {name: vehicle_ns, default: vehicle}
  - arg: {name: use_roi, default: "false"}
  - arg: {name: dock_depth, default: "2.5"}
  - include:
      file: ../../bringup/sim.launch.yaml
      args: {scenario: $(var scenario), speed: $(var speed), camera_fps: $(var camera_fps), vehicle_ns: $(var vehicle_ns)}
  - container:
      name: perception
      namespace: $(var vehicle_ns)
      sim_time: true
      depends_on: [camera]
      components:
        - {type: sonar_detector::SonarDetector, name: sonar_detector}
        - {type: camera_detector::CameraDetector, name: camera_detector, params: {use_roi: $(var use_roi)}}
        - {type: fusion::Fusion, name: fusion, params: {dock_depth: $(var dock_depth)}}
