# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# ArUco markers of one camera frame and the dock pose computed from them (§3.2). Topic: camera/markers.

dockline_msgs/Header header  # [-] stamp: that of the Image_; frame_id: camera optical frame
uint64 frame_count  # [-] Image_.frame_count of the processed frame
dockline_msgs/MarkerDetection[] markers  # [-] all markers found
bool pose_valid  # [-] the pose below was computed
float64[3] position  # [m] origin of the docking component frame in the camera frame
float64[4] orientation  # [-] unit quaternion x y z w, docking component frame to camera frame
float64[36] covariance  # [m^2, m rad, rad^2] 6x6 row-major covariance of x y z and rotation vector
uint32 markers_used  # [-] markers used for the pose
float64 reprojection_error  # [px] RMS reprojection error of the pose over all markers used
