# Generated from idl/dockline_msgs/sim.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# True state of the vehicle, the docking component and the platform. Topic: sim/ground_truth.

dockline_msgs/Header header  # [-] stamp: simulation time; frame_id: world frame (NED)
float64[3] vehicle_position  # [m] vehicle body origin north, east, down
float64[3] vehicle_rpy  # [rad] vehicle roll, pitch, yaw (ZYX Euler, NED to body)
float64[3] vehicle_velocity  # [m/s] vehicle body velocity u, v, w
float64[3] vehicle_angular_velocity  # [rad/s] vehicle body rates p, q, r
float64[3] dock_position  # [m] docking component (magnet face) north, east, down
float64[3] dock_velocity  # [m/s] docking component velocity north, east, down
float64[3] platform_position  # [m] surface platform north, east, down
float64 platform_heave  # [m] platform heave from its mean, positive down
float64 platform_roll  # [rad] platform roll
float64 platform_pitch  # [rad] platform pitch
float64 platform_yaw  # [rad] platform heading
bool contact  # [-] the vehicle touches the docking component
float64 contact_speed  # [m/s] relative speed at the last contact
bool latched  # [-] the magnet holds the vehicle
