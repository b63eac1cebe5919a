# Generated from idl/dockline_msgs/dock.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Health of the dock's hardware at 1 Hz. Topic: dock/health.

dockline_msgs/Header header  # [-] stamp: time of the readings
bool[] leaks  # [-] per compartment: true = water detected
string[] leak_names  # [-] compartment of each element of leaks, e.g. "floater_port"
float64 battery_voltage  # [V] battery voltage
float64 battery_current  # [A] battery current, positive discharging
bool kill_switch_engaged  # [-] the 433 MHz kill switch cut the power
bool latch_engaged  # [-] the magnet holds a vehicle
float64 magnet_current  # [A] current through the lifting electromagnet
float64 beacon_current  # [A] current through the EM beacon coil
float64 temperature  # [degC] temperature in the electronics enclosure
string status_text  # [-] human-readable summary
