# Generated from idl/dockline_msgs/sensors.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Calibration of the camera as sensor_msgs/CameraInfo (lower-case field names as in ROS 2), plus the acquisition settings of the frames it describes. k, p refer to the full calibrated resolution width x height. Topic: camera/info (one per frame, same stamp).

dockline_msgs/Header header  # [-] stamp: that of the matching Image_; frame_id: camera optical frame
uint32 width  # [px] calibrated image width (full sensor, no binning, no ROI)
uint32 height  # [px] calibrated image height
string distortion_model  # [-] "plumb_bob", "rational_polynomial" or "equidistant"
float64[] d  # [-] distortion coefficients of distortion_model (plumb_bob: k1 k2 t1 t2 k3)
float64[9] k  # [px] intrinsic matrix, row-major: fx 0 cx; 0 fy cy; 0 0 1 (eq. 5)
float64[9] r  # [-] rectification rotation, row-major (identity for a monocular camera)
float64[12] p  # [px] projection matrix, row-major 3x4
uint32 binning_x  # [-] horizontal binning applied to the frames
uint32 binning_y  # [-] vertical binning applied to the frames
uint32 roi_offset_x  # [px] applied ROI: left edge on the sensor
uint32 roi_offset_y  # [px] applied ROI: top edge on the sensor
uint32 roi_width  # [px] applied ROI: width on the sensor (0 = full)
uint32 roi_height  # [px] applied ROI: height on the sensor (0 = full)
float64 exposure  # [s] exposure time of the frames
float64 gain  # [dB] analogue gain of the frames
