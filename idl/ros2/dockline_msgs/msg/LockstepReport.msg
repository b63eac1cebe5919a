# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# A process's answer to one probe.

string process  # [-] process name (the launch file's container name)
int32 pid  # [-] process id
uint64 world  # [-] echoed from the probe
uint64 seq  # [-] the probe answered
int64 time_ns  # [ns] echoed from the probe
uint32 round  # [-] echoed from the probe
bool worked  # [-] anything ran or was written in this round
uint64 samples  # [-] samples handled in this round
uint64 timers  # [-] timer callbacks run in this round
uint64 written  # [-] samples written in this round
float64 busy_s  # [s] wall time from the probe's arrival to the answer
