# Generated from idl/dockline_msgs/safety.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# The supervisor's state, at 2 Hz and on every change. It is the supervisor's own heartbeat too: the vehicle's controller falls back to STOP_THRUSTERS when it stops. Topic: <vehicle>/safety/status.

uint8 LEVEL_OK=0  # no rule active
uint8 LEVEL_INFORMATIVE=1  # reported, nothing done
uint8 LEVEL_ABORT_MISSION=2  # guidance told to abort (it holds clear of the dock)
uint8 LEVEL_ABORT_AND_SURFACE=3  # abort; the supervisor steers to the surface (waypoint)
uint8 LEVEL_EMERGENCY_SURFACE=4  # abort; the supervisor asks for an upward body velocity
uint8 LEVEL_STOP_THRUSTERS=5  # abort; every thruster axis released (buoyancy lifts)

dockline_msgs/Header header  # [-] stamp: time of evaluation
uint8 level  # [-] SafetyStatus__LEVEL_* in force (latched)
string level_name  # [-] e.g. "abort_and_surface"
uint8 active_level  # [-] the highest level of the rules active now
string reason  # [-] the finding that raised the level in force (empty at OK)
dockline_msgs/SafetyFinding[] active  # [-] the rules active now
bool surfaced  # [-] believed at the surface (depth shallower than surface_depth)
float64 depth  # [m] the depth the supervisor believes (NaN: none)
uint64 seq  # [-] 1, 2, ... per publication
