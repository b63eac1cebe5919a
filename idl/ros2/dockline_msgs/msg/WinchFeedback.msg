# Generated from idl/dockline_msgs/dock.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Winch hardware -> winch controller: drum encoder, load cell and the platform's motion sensor. Topic: <dock>/winch/feedback.

dockline_msgs/Header header
float64 payout  # [m] cable paid out from the drum
float64 line_speed  # [m/s] measured payout rate
float64 line_pull  # [N] cable tension at the drum
float64 platform_heave  # [m] platform vertical displacement, up positive (motion sensor)
float64 platform_heave_rate  # [m/s] its rate, up positive
bool latch_switch  # [-] latch contact closed (vehicle on the magnet)
bool magnet_on  # [-] magnet current flowing
bool kill_switch  # [-] the 433 MHz kill switch is engaged (power cut request)
bool[] leaks  # [-] per compartment: true = water detected
string[] leak_names  # [-] compartment of each element of leaks
float64 battery_voltage  # [V] battery voltage
float64 temperature  # [degC] electronics enclosure temperature
