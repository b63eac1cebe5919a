# Generated from idl/dockline_msgs/guidance.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# The docking sequence's state, published on every transition and at 1 Hz. Topic: guidance/state.

# States of the docking sequence (Fig. 15), plus the ends that dockline handles itself.
uint8 STATE_IDLE=0
uint8 STATE_GOTO=1  # EXECUTE_GOTO_MISSION: to the last known dock position
uint8 STATE_FLS_DETECT=2  # far field, FLS only, depth predefined
uint8 STATE_BULB_DETECT=3  # near field, FLS-FLC fusion on the LEDs
uint8 STATE_ARUCO_DETECT=4  # near field, ArUco pose
uint8 STATE_HANDSHAKE=5  # hold the handshake position, initialise EM
uint8 STATE_DESCEND=6  # 0.5 m below the docking component
uint8 STATE_ADVANCE=7  # beneath the docking component
uint8 STATE_TRACK_EM=8  # EM guidance to within 15 cm
uint8 STATE_MISSION_COMPLETE=9  # vertical thruster off, buoyancy lifts to the magnet
uint8 STATE_LATCHED=10  # the magnet holds the vehicle
uint8 STATE_RECOVERED=11  # lifted to the platform
uint8 STATE_ABORTED=12  # stopped on request or by a safety rule
uint8 STATE_FAILED=13  # retries exhausted

dockline_msgs/Header header  # [-] stamp: time of publication; frame_id: world frame (NED)
uint8 state  # [-] GuidanceState__STATE_*
string state_name  # [-] name of state, e.g. "FLS_DETECT"
uint8 previous_state  # [-] GuidanceState__STATE_* before the last transition
float64 time_in_state  # [s] time since the last transition
uint32 retries  # [-] retries of the approach so far
uint32 max_retries  # [-] retries allowed before FAILED
string last_transition_reason  # [-] why the last transition happened
float64 distance_to_dock  # [m] distance from the vehicle to the dock estimate (NaN: no estimate)
float64[3] goal_position  # [m] current goal north, east, down
string active_requester  # [-] requester whose motion request the controller follows
