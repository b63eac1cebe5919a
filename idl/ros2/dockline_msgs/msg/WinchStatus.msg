# Generated from idl/dockline_msgs/dock.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# State of the winch controller at its control rate. Topic: dock/winch/status.

# Bits of WinchStatus_.faults.
uint32 FAULT_OVER_DEPTH=1  # component deeper than the configured limit
uint32 FAULT_OVER_PAYOUT=2  # more line out than the cable allows
uint32 FAULT_OVERLOAD=4  # line pull above the limit
uint32 FAULT_SLACK=8  # line pull below the weight of the component
uint32 FAULT_STALE_PRESSURE=16  # no fresh depth from the component's pressure sensor
uint32 FAULT_KILL=32  # kill switch engaged
uint32 FAULT_LEAK=64  # a leak sensor is wet

dockline_msgs/Header header  # [-] stamp: time of the control step
uint8 mode  # [-] WinchCommand__MODE_* being executed
float64 component_depth  # [m] depth of the docking component from its pressure sensor, positive down
float64 target_depth  # [m] depth being held, positive down
float64 payout  # [m] line paid out from the drum
float64 line_speed  # [m/s] line speed, positive paying out
float64 line_pull  # [N] tension in the line
float64 platform_heave  # [m] heave of the surface platform from its mean, positive down
float64 pressure_age  # [s] age of the last depth sample used
bool magnet_on  # [-] lifting electromagnet energised
bool latched  # [-] a vehicle is held by the magnet
bool beacon_on  # [-] EM beacon driven
bool leds_on  # [-] guiding LEDs lit
float64 led_intensity  # [-] LED drive level, 0..1
bool brake_on  # [-] drum brake set
uint32 faults  # [-] bitmask of WinchStatus__FAULT_*
string fault_text  # [-] description of the active faults
