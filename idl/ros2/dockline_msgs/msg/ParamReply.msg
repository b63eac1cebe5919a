# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.


uint64 request_id  # [-] echoed from the request
string node  # [-] component that answers
bool ok  # [-] request succeeded
string error  # [-] why it failed
dockline_msgs/ParamDescriptor[] params  # [-] LIST: all; GET/SET: the one parameter
