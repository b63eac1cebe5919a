# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Opaque payload for transport benchmarks and tests.

dockline_msgs/Header header
uint64 seq  # [-] sequence number set by the sender
int64 send_time_ns  # [ns] steady-clock time at the sender
byte[] data  # [-] payload bytes
