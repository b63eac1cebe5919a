# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Region of the camera image where the dock can be, from the FLS range and azimuth, the vehicle depth and the dock's deployment depth limits (eq. 14-16). Pixel coordinates of the full calibrated image (CameraInfo_.width x height). Topic: fusion/roi.

dockline_msgs/Header header  # [-] stamp: that of the sonar detection it came from; frame_id: camera optical frame
bool valid  # [-] false: no sonar track, search the whole image
uint32 x  # [px] left edge, u_c_min (the ROI is clipped to the image)
uint32 y  # [px] top edge, v_c_min
uint32 width  # [px] u_c_max - u_c_min
uint32 height  # [px] v_c_max - v_c_min
uint64 ping_number  # [-] ping of the sonar detection used
float64 sonar_range  # [m] range r of the tracked sonar detection
float64 sonar_azimuth  # [rad] azimuth theta_s of the tracked sonar detection
float64 z_c  # [m] distance along the camera axis, eq. (12)
float64 min_elevation  # [rad] upper bound of the ROI as elevation phi_c (from y_c_min, eq. 16)
float64 max_elevation  # [rad] lower bound of the ROI as elevation phi_c (from y_c_max, eq. 16)
