# Camera driver of the forward-looking camera (Allied Vision Manta G-917, GigE Vision).
# Only the deployment's choices are here; every other parameter keeps the default of its
# declaration (`dockline component list -v`, components/camera_driver/README.md).
# The camera's address and the calibration file come from the launch file.
camera_driver:
  ros__parameters:
    # A fixed exposure (ExposureAuto off) so LED brightness is comparable between
    # frames; 8 ms is a starting value, to be tuned in the water.
    exposure_us: 8000.0
