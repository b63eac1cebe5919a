/**:
  ros__parameters:
    sonar_mount: {xyz: [0.9, 0.0, 0.1], tilt_deg: 10.0}
/vehicle/camera_driver:
  ros__parameters:
    frame_rate: 4.0
    hardware_roi: true
