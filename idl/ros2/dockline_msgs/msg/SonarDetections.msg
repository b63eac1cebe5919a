# Generated from idl/dockline_msgs/perception.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# All objects of one ping. Topic: sonar/detections.

dockline_msgs/Header header  # [-] stamp: that of the SonarImage_; frame_id: FLS frame
uint64 ping_number  # [-] SonarImage_.ping_number of the processed ping
float64 threshold  # [-] adaptive intensity threshold of this ping, in SonarImage_.data units
dockline_msgs/SonarDetection[] detections  # [-] objects, the tracked one (if any) flagged is_tracked
