# Generated from idl/dockline_msgs/dock.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Request to the winch controller. Topic: dock/winch/command.

uint8 MODE_STANDBY=0  # hold target_depth, compensating the platform's heave
uint8 MODE_LOWER=1  # pay out to target_depth, then STANDBY
uint8 MODE_RAISE=2  # haul the docking component up to the platform
uint8 MODE_RETRIEVE=3  # lift the latched vehicle to the protected position between the floaters
uint8 MODE_STOP=4  # stop the drum and set the brake

dockline_msgs/Header header  # [-] stamp: time of the command
uint8 mode  # [-] WinchCommand__MODE_*
float64 target_depth  # [m] depth of the docking component, positive down
bool magnet_on  # [-] energise the lifting electromagnet
bool beacon_on  # [-] drive the EM beacon
bool leds_on  # [-] light the guiding LEDs and marker backlight
float64 led_intensity  # [-] LED drive level, 0..1
string client  # [-] name of the requester (for logs)
