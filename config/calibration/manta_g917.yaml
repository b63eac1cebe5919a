%YAML:1.0
---
# Intrinsic calibration of the forward-looking camera (FLC): Allied Vision Manta G-917
# (Sony ICX814, 3384 x 2710 px, 3.69 um pixels, 8-bit) with a ~6 mm lens behind a
# 4-inch dome port (paper §2.2, §3.2 eq. 5-6). A dome centred on the lens' entrance
# pupil keeps the in-air focal length under water: f = 6 mm / 3.69 um ~ 1626 px,
# i.e. about 92 x 79 deg field of view. These are nominal values standing in for a real
# checkerboard calibration in water; the simulator's camera model renders with them and
# the camera detector undistorts with them, so SIL stays consistent.
# Layout: OpenCV FileStorage, the keys of ROS camera_calibration (camera_info).
camera_name: manta_g917_flc
image_width: 3384
image_height: 2710
# [fx 0 cx; 0 fy cy; 0 0 1] in pixels (principal point a few pixels off the centre).
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1630.0, 0., 1694.2, 0., 1630.0, 1352.6, 0., 0., 1. ]
# plumb_bob: k1 k2 p1 p2 k3 (small barrel distortion left by lens and dome).
distortion_model: plumb_bob
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.05, 0.012, 0.0002, -0.0001, 0. ]
