# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Per-topic counters of one component.

string topic  # [-] resolved topic name (without the rt/ prefix)
uint64 count  # [-] samples received or published
uint64 dropped  # [-] samples lost or rejected
uint64 queued  # [-] subscriptions: samples waiting in the in-process queue (0 for publications)
