# Generated from idl/dockline_msgs (constants ParamType__*) by idl/gen_ros2_package.py: do not edit; change the IDL.

# Constants ParamType__* of the IDL; no message carries this type (as rcl_interfaces/ParameterType).

# A parameter value travels as its YAML text; its type is the declared one.
uint8 BOOL=0
uint8 INT=1
uint8 DOUBLE=2
uint8 STRING=3
uint8 DOUBLE_ARRAY=4
uint8 INT_ARRAY=5
uint8 STRING_ARRAY=6
