# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Published (transient-local) whenever a parameter changes at runtime.

dockline_msgs/Header header
string node  # [-] component whose parameter changed
string name  # [-] parameter name
string old_value  # [-] previous value as YAML
string new_value  # [-] new value as YAML
string client  # [-] who asked for the change
