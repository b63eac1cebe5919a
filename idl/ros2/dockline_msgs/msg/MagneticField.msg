# Generated from idl/dockline_msgs/sensors.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Magnetometer sample in the vehicle body frame (FRD); the EM locator fits the beacon's dipole field to it (terminal phase, §3). Topic: nav/magnetic_field.

dockline_msgs/Header header  # [-] stamp: time of the measurement; frame_id: body frame of the sensor
float64[3] field  # [T] magnetic flux density x, y, z
float64[9] covariance  # [T^2] row-major covariance of field (all zero: unknown)
