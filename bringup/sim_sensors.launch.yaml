# The SIL world and the vehicle's simulated sensors: simulator (clock, physics,
# navigation, pressure, magnetometer, ground truth) and the sonar driver with its
# sim backend. The camera joins in sim.launch.yaml.
#   dockline launch bringup/sim_sensors.launch.yaml scenario:=config/scenarios/sea.yaml speed:=5
launch:
  - arg: {name: scenario, default: "$(find dockline)/config/scenarios/default.yaml"}
  - arg: {name: speed, default: "5.0"}
  - arg: {name: vehicle_ns, default: vehicle}
  - arg: {name: sonar_range, default: "60.0", description: "sonar range setting [m] (the paper used 6-8 m in the pool)"}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - container:
      name: sim
      enclave: /world
      namespace: sim
      sim_time: true
      required: true
      components:
        - type: sim::World
          name: world
          params: {scenario: $(var scenario), speed: $(var speed), vehicle_ns: $(var vehicle_ns)}
  - container:
      name: sonar
      enclave: /world
      namespace: $(var vehicle_ns)
      sim_time: true
      respawn: true
      depends_on: [sim]
      components:
        - type: sonar_driver::SonarDriver
          name: sonar_driver
          params_file: $(find dockline)/config/vehicle.yaml
          params: {backend: sim, sim.scenario: $(var scenario), range: $(var sonar_range), ping_rate: 10.0}
