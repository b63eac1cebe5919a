# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Every data message starts with this.

int64 stamp_ns  # [ns] time of validity (wall or simulation time)
string frame_id  # [-] coordinate frame of the data
