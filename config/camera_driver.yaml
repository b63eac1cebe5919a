# Camera driver of the forward-looking camera (Allied Vision Manta G-917, GigE Vision).
# Only the deployment's choices are here; every other parameter keeps the default of its
# declaration (`dockline component list -v`, components/camera_driver/README.md).
# The camera's address and the calibration file come from the launch file.
camera_driver:
  ros__parameters:
    # A fixed exposure (ExposureAuto off) so LED brightness is comparable between
    # frames; 8 ms is a starting value, to be tuned in the water.
    exposure_us: 8000.0
    # The colour mosaic, so the camera detector's HSV test of the LEDs runs (paper
    # §3.2); the driver publishes it as bayer_rggb8. The simulated camera serves it; a
    # camera that does not offer it refuses the start with the formats it has.
    pixel_format: BayerRG8
