# Generated from idl/dockline_msgs/safety.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One rule that is active now.

string rule  # [-] e.g. "navigation", "component", "water_leak"
uint8 level  # [-] SafetyStatus__LEVEL_* of this rule
string detail  # [-] e.g. "nav/state 2.4 s old (limit 2.0 s)"
