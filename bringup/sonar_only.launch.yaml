# The forward-looking sonar's driver alone, in its own container, on an Oculus M-series
# sonar opened by address (Blueprint's protocol over TCP 52100; its UDP status on 52102
# is only listened to):
#   dockline launch bringup/sonar_only.launch.yaml sonar:=192.168.2.3 [range:=40] [mode:=high]
# Pings on /<ns>/sonar/image, with the sonar's own beams, bearing table and ranges.
# Against the simulator's Oculus server (SIL, or a capture replayed by sim::OculusServer
# source:=replay) the address is 127.0.0.1.
launch:
  - arg: {name: sonar, description: "IPv4 address of the Oculus sonar (e.g. 127.0.0.1)"}
  - arg: {name: ns, default: vehicle, description: namespace of the sonar topics}
  - arg: {name: range, default: "40.0", description: "range demand [m] (at most the part's limit in the mode)"}
  - arg: {name: mode, default: high, choices: [low, high], description: "frequency mode: low (wide, far) or high (narrow, near)"}
  - arg: {name: ping_rate, default: "10.0", description: "pings per second (the sonar's nearest PingRate setting at or above)"}
  - arg: {name: port, default: "52100", description: "TCP data port"}
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - container:
      name: sonar
      enclave: /vehicle
      namespace: $(var ns)
      required: true      # a configuration error ends the launch (the driver itself rides out sonar losses)
      components:
        - type: sonar_driver::SonarDriver
          name: sonar_driver
          params_file: $(find dockline)/config/vehicle.yaml
          params: {backend: oculus, oculus.address: $(var sonar), oculus.port: $(var port), oculus.mode: $(var mode),
                   range: $(var range), ping_rate: $(var ping_rate)}
