# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Request to one component; answered by ParamReply_ with the same request_id.

uint8 OP_LIST=0
uint8 OP_GET=1
uint8 OP_SET=2

uint64 request_id  # [-] chosen by the client, echoed in the reply
string client  # [-] name of the requester (for logs)
string node  # [-] fully qualified target component name
uint8 op  # [-] ParamRequest__OP_*
string name  # [-] parameter name (GET, SET)
string value  # [-] new value as YAML (SET)
