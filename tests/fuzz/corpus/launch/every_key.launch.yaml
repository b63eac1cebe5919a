# Fuzz seed: every action and process key once (a hand-written launch file).
launch:
  - arg: {name: ns, default: fz, description: "a namespace", choices: [fz, other]}
  - arg: {name: depth, default: "2.5"}
  - let: {name: where, value: "[0.0, 0.0, $(var depth)]"}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - include: {file: "$(find dockline)/tests/data/talker_listener.launch.yaml"}
  - container:
      name: main
      namespace: $(var ns)
      sim_time: true
      respawn: true
      respawn_delay: 0.5
      respawn_max_delay: 4.0
      respawn_max: 3
      required: false
      shutdown_timeout: 2.0
      domain_id: 7
      env: {A: "1", B: "$(env HOME /tmp)"}
      ready: active
      components:
        - type: test::Talker
          name: talker
          params_file: ["$(find dockline)/config/vehicle.yaml"]
          params: {rate: 5.0, nested: {x: $(var where)}}
          remap: {chatter: /$(var ns)/chat}
        - {type: test::Listener, name: listener, namespace: elsewhere}
  - executable:
      name: tool
      cmd: [sleep, "1"]
      ready: {topic: /fz/chat}
      depends_on: [main, {process: main, ready: started, timeout: 5.0}]
