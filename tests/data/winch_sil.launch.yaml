# The dock's winch in SIL: the simulator and the dock computer's launch file, each its
# own process over DDS. For tests/integration/test_winch_sil.cpp.
launch:
  - arg: {name: scenario, default: "$(find dockline)/config/scenarios/default.yaml"}
  - arg: {name: speed, default: "4.0"}
  - arg: {name: start_mode, default: standby}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - container:
      name: sim
      namespace: sim
      sim_time: true
      required: true
      components:
        - type: sim::World
          name: world
          params: {scenario: $(var scenario), speed: $(var speed)}
  - include:
      file: ../../bringup/dock.launch.yaml
      args: {sim_time: "true", start_mode: $(var start_mode), target_depth: "2.5"}
