# The dock's microcontroller in SIL: the firmware simulator (dock_bridge::FirmwareSim), a
# process of the world. Its wires are the simulator's winch plant topics (/sim/<dock_ns>/...:
# encoder, load cell, Bar02, kill relay, leak sensors in; the drive out); its WiFi is the
# dock link's UDP protocol on <listen>:<mcu_port> (127.0.0.1), which the dock computer's
# dock_bridge::DockBridge (bringup/dock.launch.yaml) talks to. It brakes the drum itself
# on the kill relay and when the computer's commands stop for `watchdog` (0.5 s).
#   included by sim_world.launch.yaml and tests/data/winch_sil.launch.yaml
launch:
  - arg: {name: dock_ns, default: dock, description: "the dock's namespace (the plant's wires are /sim/<dock_ns>/...)"}
  - arg: {name: listen, default: "127.0.0.1", description: "IPv4 address the firmware listens on (the dock computer's cable across hosts)"}
  - arg: {name: mcu_port, default: "0", description: "UDP port of the firmware (0: 47100 + the DDS domain id)"}
  - container:
      name: dock_mcu
      enclave: /world
      namespace: sim
      sim_time: true
      # A crashed or killed firmware comes back as an ESP32's watchdog reboots it; meanwhile
      # the drum's drive, without its signal, stops and sets its brake (sim::World's
      # winch_drive_timeout), and the dock computer sees the link down.
      respawn: true
      respawn_delay: 1.0
      components:
        - type: dock_bridge::FirmwareSim
          name: dock_mcu
          params: {listen_address: $(var listen), port: $(var mcu_port), hw_ns: "sim/$(var dock_ns)", watchdog: 0.5}
