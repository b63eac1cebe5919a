# Generated from idl/dockline_msgs/navigation.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# The vehicle's navigation state. Topic: nav/state.

# Bits of NavState_.status.
uint32 STATUS_NAV_VALID=1  # solution usable for guidance
uint32 STATUS_DVL_VALID=2  # DVL bottom lock, velocity measured
uint32 STATUS_DEPTH_VALID=4  # pressure sensor healthy
uint32 STATUS_GPS_FIX=8  # GPS fix in the last update (at the surface)
uint32 STATUS_ALTITUDE_VALID=16  # altitude above the seabed measured
uint32 STATUS_IMU_VALID=32  # attitude from the IMU healthy

dockline_msgs/Header header  # [-] stamp: time of validity; frame_id: world frame (NED)
float64 north  # [m] position of the body origin, north of the NED origin
float64 east  # [m] position of the body origin, east of the NED origin
float64 down  # [m] position of the body origin, below the NED origin
float64 depth  # [m] depth below the surface from the pressure sensor, positive down
float64 altitude  # [m] height above the seabed from the DVL (NaN when unknown)
float64 u  # [m/s] body velocity, surge (x forward)
float64 v  # [m/s] body velocity, sway (y right)
float64 w  # [m/s] body velocity, heave (z down)
float64 roll  # [rad] roll, ZYX Euler angles NED to body
float64 pitch  # [rad] pitch, ZYX Euler angles NED to body
float64 yaw  # [rad] yaw (heading from north, clockwise), ZYX Euler angles NED to body
float64 p  # [rad/s] body angular rate about x
float64 q  # [rad/s] body angular rate about y
float64 r  # [rad/s] body angular rate about z
float64[3] position_variance  # [m^2] variance of north, east, down
float64[3] orientation_variance  # [rad^2] variance of roll, pitch, yaw
float64[3] velocity_variance  # [m^2/s^2] variance of u, v, w
uint32 status  # [-] bitmask of NavState__STATUS_*
