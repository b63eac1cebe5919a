# The world and the sonar process in lockstep, with a short deadline: for the test that a
# process which stops answering is named and the world goes on without it.
launch:
  - arg: {name: vehicle_ns, default: vehicle}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - env: {name: DOCKLINE_LOCKSTEP, value: "1"}
  - container:
      name: sim
      namespace: sim
      sim_time: true
      required: true
      components:
        - type: sim::World
          name: world
          params:
            scenario: $(find dockline)/config/scenarios/default.yaml
            speed: 0.0
            vehicle_ns: $(var vehicle_ns)
            lockstep_processes: [sim, sonar]
            lockstep_deadline: 2.0
  - container:
      name: sonar
      namespace: $(var vehicle_ns)
      sim_time: true
      depends_on: [sim]
      components:
        - type: sonar_driver::SonarDriver
          name: sonar_driver
          params_file: $(find dockline)/config/vehicle.yaml
          params: {backend: sim, sim.scenario: $(find dockline)/config/scenarios/default.yaml, range: 60.0, ping_rate: 10.0}
