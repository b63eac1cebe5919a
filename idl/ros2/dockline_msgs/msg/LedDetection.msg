# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One guiding-LED blob found by the HSV threshold (§3.2).

float64 u  # [px] centroid column in the full calibrated image
float64 v  # [px] centroid row in the full calibrated image
float64 area  # [px^2] blob area
float64 azimuth  # [rad] theta_c of the centroid, eq. (6)
float64 elevation  # [rad] phi_c of the centroid, eq. (6)
float64 score  # [-] confidence that the blob is the dock's light, 0..1
