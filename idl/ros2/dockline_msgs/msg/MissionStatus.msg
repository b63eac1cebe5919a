# Generated from idl/dockline_msgs/guidance.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Summary of the docking mission (transient-local). Topic: mission/status.

uint8 RESULT_NONE=0
uint8 RESULT_RUNNING=1
uint8 RESULT_DOCKED=2
uint8 RESULT_ABORTED=3
uint8 RESULT_FAILED=4

dockline_msgs/Header header  # [-] stamp: time of publication
uint8 state  # [-] GuidanceState__STATE_*
uint8 result  # [-] MissionStatus__RESULT_*
string message  # [-] human-readable status or the reason of the result
float64 elapsed  # [s] time since START
uint32 retries  # [-] retries so far
uint64 last_request_id  # [-] request_id of the last MissionCommand_ handled
bool last_command_ok  # [-] the last command was accepted
