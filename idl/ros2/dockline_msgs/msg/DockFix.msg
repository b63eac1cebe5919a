# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One measurement of the docking component's position, input to the dock tracker. Topic: fusion/fix.

# How a DockFix_ was obtained.
uint8 SOURCE_FLS_ONLY=0  # sonar range and azimuth, depth assumed (far field)
uint8 SOURCE_FLS_FLC=1  # sonar range + camera direction, eq. (13) (near field)
uint8 SOURCE_ARUCO=2  # ArUco marker pose (near field)
uint8 SOURCE_EM=3  # EM beacon (terminal phase)

dockline_msgs/Header header  # [-] stamp: time of the measurement; frame_id: world frame (NED)
uint8 source  # [-] DockFix__SOURCE_*
float64[3] position_camera  # [m] docking component in the camera optical frame (zero for FLS_ONLY and EM)
float64[3] position_body  # [m] docking component in the vehicle body frame (FRD)
float64[3] position_ned  # [m] docking component in the world frame (NED)
float64[9] covariance_ned  # [m^2] row-major covariance of position_ned
bool depth_assumed  # [-] down is the configured deployment depth, not measured (FLS_ONLY)
float64 range  # [m] range from the sensor that measured it
float64 azimuth  # [rad] azimuth in that sensor's frame
float64 elevation  # [rad] elevation in that sensor's frame (0 when unknown)
