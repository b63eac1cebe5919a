# Generated from idl/dockline_msgs/guidance.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Body-frame velocity request. Topic: guidance/body_velocity.

dockline_msgs/Header header  # [-] stamp: time of the request; frame_id: vehicle body frame (FRD)
dockline_msgs/GoalDescriptor goal  # [-] requester and priority
float64 u  # [m/s] surge
float64 v  # [m/s] sway
float64 w  # [m/s] heave, positive down
float64 yaw_rate  # [rad/s] rate of turn
bool disable_u  # [-] leave surge uncontrolled
bool disable_v  # [-] leave sway uncontrolled
bool disable_w  # [-] leave heave uncontrolled
bool disable_yaw_rate  # [-] leave yaw uncontrolled
