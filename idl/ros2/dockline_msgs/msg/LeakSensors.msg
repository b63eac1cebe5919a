# Generated from idl/dockline_msgs/sensors.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# The vehicle's water-leak sensors, at 1 Hz. Topic: <vehicle>/hull/leaks. The safety supervisor surfaces on any wet compartment and reports sensors that fall silent.

dockline_msgs/Header header  # [-] stamp: time of the readings; frame_id: vehicle
bool[] wet  # [-] per sensor: true = water detected
string[] names  # [-] compartment of each element of wet, e.g. "battery"
