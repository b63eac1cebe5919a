# Generated from idl/dockline_msgs/guidance.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Who asks for a motion and how much it matters.

# Priorities of GoalDescriptor_; the highest active request wins.
int32 PRIORITY_LOW=0
int32 PRIORITY_NORMAL=10
int32 PRIORITY_OPERATOR=40
int32 PRIORITY_SAFETY=50  # guidance's own safe position (ABORTED, unsafe)
int32 PRIORITY_SAFETY_HIGH=55  # the safety supervisor's surface and stop levels
int32 PRIORITY_OPERATOR_OVERRIDE=60

string requester  # [-] fully qualified name of the requesting component
int32 priority  # [-] GoalDescriptor__PRIORITY_*
