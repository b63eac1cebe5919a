# Generated from idl/dockline_msgs/guidance.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Go to (or hold) a position in the world frame. Topic: guidance/waypoint.

dockline_msgs/Header header  # [-] stamp: time of the request; frame_id: world frame (NED)
dockline_msgs/GoalDescriptor goal  # [-] requester and priority
float64[3] position  # [m] north, east, down (down: altitude above the seabed when altitude_mode)
float64 yaw  # [rad] heading
bool disable_x  # [-] leave north uncontrolled
bool disable_y  # [-] leave east uncontrolled
bool disable_z  # [-] leave depth uncontrolled (e.g. vertical thruster off in MISSION_COMPLETE)
bool disable_yaw  # [-] leave heading uncontrolled
bool altitude_mode  # [-] position[2] is an altitude above the seabed, not a down coordinate
float64 position_tolerance  # [m] distance at which the waypoint counts as reached
float64 yaw_tolerance  # [rad] heading error at which the waypoint counts as reached
float64 max_speed  # [m/s] speed limit on the way (0.1 m/s in close-field guidance, §6)
