# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Lockstep (SIL): the world runs each step of simulated time in rounds. It asks every process in the loop to run round `round` of the step at `time_ns`: to handle the samples written before that round, in a fixed order, and (in round 1) the timers due, then to answer with a LockstepReport_ once what it wrote has been acknowledged.

uint64 world  # [-] random id of the world (a leftover world's probes are not this one's)
uint64 seq  # [-] increases with every probe of this world
int64 time_ns  # [ns] simulated time of the step
uint32 round  # [-] 1, 2, ... within the step
