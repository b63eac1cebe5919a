# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# LED blobs of one camera frame. Topic: camera/leds.

dockline_msgs/Header header  # [-] stamp: that of the Image_; frame_id: camera optical frame
uint64 frame_count  # [-] Image_.frame_count of the processed frame
bool roi_used  # [-] the search was confined to the ROI below
uint32 roi_x  # [px] ROI left edge used (full calibrated image)
uint32 roi_y  # [px] ROI top edge used
uint32 roi_width  # [px] ROI width used
uint32 roi_height  # [px] ROI height used
dockline_msgs/LedDetection[] detections  # [-] blobs, best score first
