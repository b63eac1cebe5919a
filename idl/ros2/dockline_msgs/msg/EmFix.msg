# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Position of the EM beacon on the docking component from the magnetometers (terminal phase, ref. [28]). Topic: em/fix.

dockline_msgs/Header header  # [-] stamp: time of the magnetometer sample; frame_id: vehicle body frame
bool valid  # [-] the fit converged and the field is above the detection level
float64[3] position  # [m] beacon relative to the vehicle, body frame (FRD)
float64[9] covariance  # [m^2] row-major covariance of position
float64 field_amplitude  # [T] amplitude of the beacon's field at the sensor
float64 residual  # [T] RMS residual of the dipole fit
