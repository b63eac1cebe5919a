# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Every log line of every component also goes out on the DDS log topic.

uint8 LEVEL_TRACE=0
uint8 LEVEL_DEBUG=1
uint8 LEVEL_INFO=2
uint8 LEVEL_WARN=3
uint8 LEVEL_ERROR=4
uint8 LEVEL_CRITICAL=5

dockline_msgs/Header header
string node  # [-] fully qualified component name (or process name)
string host  # [-] host name
int32 pid  # [-] process id
uint8 level  # [-] LogRecord__LEVEL_*
string message  # [-] the log line
