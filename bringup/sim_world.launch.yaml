# The SIL world alone: the simulator (clock, physics, navigation, pressure,
# magnetometer, winch plant, ground truth), a GigE Vision camera on 127.0.0.1
# (camera_interface:=) serving its rendered frames, and the dock's microcontroller (the firmware simulator,
# sim_dock_mcu.launch.yaml: the winch plant's wires are /sim/<dock_ns>/..., the dock
# computer reaches it over the dock link's UDP protocol on 127.0.0.1). The vehicle and the dock join from their own launch
# files (bringup/sim.launch.yaml puts them together).
#   dockline launch bringup/sim_world.launch.yaml [scenario:=...] [speed:=5.0]
launch:
  - arg: {name: scenario, default: "$(find dockline)/config/scenarios/default.yaml"}
  - arg: {name: speed, default: "5.0"}
  - arg: {name: vehicle_ns, default: vehicle}
  - arg: {name: dock_ns, default: dock}
  - arg: {name: camera_render_rate, default: "4.0", description: "simulated camera frames per simulated second"}
  # The paper's dock has the component's Bar02 only ("pressure"). dockline's adds a motion
  # sensor on the platform: with pressure only, the default mission's latch contact was
  # 0.165 m/s (hard, > 0.15), with it 0.028 m/s (README "Performance").
  - arg: {name: lockstep_processes, default: "[]", description: "lockstep ($DOCKLINE_LOCKSTEP=1): the processes that answer each round ([]: whoever answers the roll call)"}
  - arg: {name: oculus_listen, default: "", description: "IPv4 address the world's Oculus sonar (sim::OculusServer) serves on; empty: none"}
  - arg: {name: dock_sensors, default: "pressure+imu", description: "the dock's sensors: pressure | pressure+imu"}
  # Across hosts (docker/compose.yaml) the world's cables are networks of their own: the
  # camera serves on the vehicle's cable, the firmware listens on the dock's.
  - arg: {name: camera_interface, default: lo, description: "network interface the simulated GigE camera serves on (lo: this host only)"}
  - arg: {name: mcu_listen, default: "127.0.0.1", description: "IPv4 address the dock's firmware simulator listens on"}
  - arg: {name: dds, default: "file://$(find dockline)/config/dds/loopback.xml", description: "Cyclone DDS configuration"}
  - env: {name: CYCLONEDDS_URI, value: $(var dds)}
  - container:
      name: sim
      enclave: /world
      namespace: sim
      sim_time: true
      required: true
      components:
        - type: sim::World
          name: world
          params: {scenario: $(var scenario), speed: $(var speed), vehicle_ns: $(var vehicle_ns), dock_ns: "sim/$(var dock_ns)", dock_computer_ns: $(var dock_ns), dock_sensors: $(var dock_sensors), lockstep_processes: $(var lockstep_processes)}
  - container:
      name: sim_camera
      enclave: /world
      namespace: sim
      sim_time: true
      depends_on: [sim]
      components:
        - type: sim::SimCamera
          name: camera
          params_file: $(find dockline)/config/vehicle.yaml
          params:
            scenario: $(var scenario)
            calibration_file: $(find dockline)/config/calibration/manta_g917.yaml
            render_rate: $(var camera_render_rate)
            interface: $(var camera_interface)
        # An Oculus M-series sonar serving pings of the same world over Blueprint's protocol
        # (the vehicle's sonar_backend:=oculus reads it), one ping per SimpleFire in lockstep.
        - type: sim::OculusServer
          name: oculus
          params_file: $(find dockline)/config/vehicle.yaml
          params: {scenario: $(var scenario), listen: $(var oculus_listen), status_port: 52102}
  - include:
      file: sim_dock_mcu.launch.yaml
      args: {dock_ns: $(var dock_ns), listen: $(var mcu_listen)}
