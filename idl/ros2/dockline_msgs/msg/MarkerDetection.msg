# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One ArUco marker found in a camera frame.

int32 id  # [-] ArUco marker id
float64[8] corners  # [px] u0 v0 u1 v1 u2 v2 u3 v3, clockwise from the top-left corner
float64 reprojection_error  # [px] RMS reprojection error of the corners
