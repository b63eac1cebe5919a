# Two example components composed in one container process, plus a DDS tool
# that starts once both are active. Run from the repository root:
#   DOCKLINE_PLUGIN_PATH=build/lib/dockline-test build/bin/dockline launch tests/data/talker_listener.launch.yaml
launch:
  - arg: {name: ns, default: demo, description: namespace of both components}
  - arg: {name: rate, default: "5.0"}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - container:
      name: pair
      namespace: $(var ns)
      respawn: true
      respawn_delay: 1.0
      components:
        - type: test::Talker
          name: talker
          params: {rate: $(var rate), payload_size: 32}
        - type: test::Listener
          name: listener
  - executable:
      name: hz
      cmd: [dockline, topic, hz, /$(var ns)/heard, -n, "3"]
      depends_on: [{process: pair, ready: active, timeout: 20}]
