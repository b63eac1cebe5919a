# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# The tracker's estimate of the docking component that guidance follows. Topic: dock/estimate.

dockline_msgs/Header header  # [-] stamp: time of validity; frame_id: world frame (NED)
bool valid  # [-] the estimate may be used for guidance
float64[3] position  # [m] docking component north, east, down
float64[3] velocity  # [m/s] docking component velocity north, east, down
float64[9] covariance  # [m^2] row-major covariance of position
uint8 last_source  # [-] DockFix__SOURCE_* of the last fix used
float64 age  # [s] time since the last fix used
uint32 fixes_used  # [-] fixes fused since the track started
uint32 fixes_rejected  # [-] fixes rejected as outliers since the track started
uint32 track_id  # [-] id of the track, changes when the track is restarted
