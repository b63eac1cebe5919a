# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.


string name  # [-] parameter name
uint8 type  # [-] ParamType__*
string value  # [-] current value as YAML
string unit  # [-] SI unit of the value
string description  # [-] what it does
string min  # [-] lower bound as YAML (empty: none)
string max  # [-] upper bound as YAML (empty: none)
bool read_only  # [-] true when only settable at start
