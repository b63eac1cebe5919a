# Generated from idl/dockline_msgs/sensors.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One camera frame as sensor_msgs/Image plus the acquisition settings that produced it. Pixel (u, v) of the image is sensor pixel (roi_offset_x + u*binning_x, roi_offset_y + v*binning_y). Topic: camera/image.

dockline_msgs/Header header  # [-] stamp: middle of the exposure; frame_id: camera optical frame (x right, y down, z forward)
uint64 frame_count  # [-] frame counter of the camera, gaps mean lost frames
uint32 width  # [px] image width
uint32 height  # [px] image height
string encoding  # [-] pixel encoding as in sensor_msgs: "mono8", "mono16", "bayer_rggb8", "rgb8", "bgr8"
bool is_bigendian  # [-] byte order of multi-byte pixel values
uint32 step  # [bytes] length of one row including padding
byte[] data  # [-] pixel data, height*step bytes, row-major
float64 exposure  # [s] exposure time
float64 gain  # [dB] analogue gain
uint32 roi_offset_x  # [px] applied hardware ROI: left edge on the sensor
uint32 roi_offset_y  # [px] applied hardware ROI: top edge on the sensor
uint32 roi_width  # [px] applied hardware ROI: width on the sensor (before binning)
uint32 roi_height  # [px] applied hardware ROI: height on the sensor (before binning)
uint32 binning_x  # [-] horizontal binning factor (1 = none)
uint32 binning_y  # [-] vertical binning factor (1 = none)
