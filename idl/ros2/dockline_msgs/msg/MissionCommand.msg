# Generated from idl/dockline_msgs/guidance.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Operator or supervisor command to the docking mission. Topic: mission/command.

uint8 COMMAND_START=0
uint8 COMMAND_ABORT=1
uint8 COMMAND_RETRY=2
uint8 COMMAND_RESET=3

dockline_msgs/Header header  # [-] stamp: time of the command
uint64 request_id  # [-] chosen by the client, echoed in MissionStatus_.last_request_id
uint8 command  # [-] MissionCommand__COMMAND_*
string client  # [-] name of the requester (for logs)
string argument  # [-] optional argument as YAML (e.g. START: the last known dock position)
