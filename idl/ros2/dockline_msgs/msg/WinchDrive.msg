# Generated from idl/dockline_msgs/dock.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Winch controller -> winch hardware (the simulator's winch plant in SIL), at the controller's loop rate. Topic: <dock>/winch/drive.

dockline_msgs/Header header
float64 line_speed  # [m/s] commanded payout rate, positive lowers the component
bool brake  # [-] true: brake engaged, drum held
bool magnet_on  # [-] lifting electromagnet energised
bool beacon_on  # [-] EM beacon transmitting
