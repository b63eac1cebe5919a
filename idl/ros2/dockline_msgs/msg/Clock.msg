# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Simulation or replay time; components in SIL follow it instead of the wall clock.

int64 time_ns  # [ns] current time of the simulated or replayed world
float64 rate  # [-] simulated seconds per wall second (0 = as fast as possible)
