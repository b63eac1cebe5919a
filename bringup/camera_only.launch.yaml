# The forward-looking camera's driver alone, in its own container:
#   dockline launch bringup/camera_only.launch.yaml camera:=127.0.0.1
# Frames on /<ns>/camera/image and /<ns>/camera/info. The calibration is the Manta
# G-917's (3384 x 2710, as the simulated camera); for Aravis's own fake camera
# (arv-fake-gv-camera-0.8, 2048 x 2048) give none: calibration:=
launch:
  - arg: {name: camera, description: "GigE Vision address of the camera (IPv4, e.g. 127.0.0.1)"}
  - arg: {name: ns, default: vehicle, description: namespace of the camera topics}
  - arg:
      name: calibration
      default: "$(find dockline)/config/calibration/manta_g917.yaml"
      description: "intrinsics of the full sensor (OpenCV YAML); empty: none"
  - env: {name: CYCLONEDDS_URI, value: "file://$(find dockline)/config/dds/loopback.xml"}
  - container:
      name: camera
      enclave: /vehicle
      namespace: $(var ns)
      required: true      # a configuration error ends the launch (the driver itself rides out camera losses)
      components:
        - type: camera_driver::CameraDriver
          name: camera_driver
          params_file: $(find dockline)/config/camera_driver.yaml
          params: {camera: $(var camera), calibration_file: $(var calibration)}
