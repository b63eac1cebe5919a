# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One object found in an FLS image after denoising, thresholding and clustering (§3.1).

float64 range  # [m] range r of the object's centroid
float64 azimuth  # [rad] azimuth theta_s of the object's centroid
float64 range_extent  # [m] size of the object along range
float64 azimuth_extent  # [rad] size of the object in azimuth
float64 area  # [m^2] area of the object in the image plane
float64 mean_intensity  # [-] mean echo intensity over the object, in SonarImage_.data units
float64 score  # [-] match of the object to the dock's dimensions, 0..1
uint32 n_pixels  # [-] image cells in the object
uint32 track_id  # [-] id of the track the object is associated with (0: none)
bool is_tracked  # [-] the object is the tracked, most probable dock entity
