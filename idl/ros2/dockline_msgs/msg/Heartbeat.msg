# Generated from idl/dockline_msgs/core.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Published by every component at 1 Hz (and on every state change).

# Component lifecycle states reported in Heartbeat_.state.
uint8 STATE_CONFIGURING=0
uint8 STATE_ACTIVE=1
uint8 STATE_ERROR=2
uint8 STATE_FINISHED=3

dockline_msgs/Header header
string node  # [-] fully qualified component name, e.g. /vehicle/sonar_driver
string type  # [-] registered component type, e.g. dockline::sonar_driver::SonarDriver
string host  # [-] host name of the process
int32 pid  # [-] process id
uint8 state  # [-] Heartbeat__STATE_*
string reason  # [-] why the component is in ERROR (empty otherwise)
uint64 received  # [-] samples received, all subscriptions
uint64 published  # [-] samples published, all publishers
uint64 dropped  # [-] samples dropped (queue overflow, invalid input)
uint64 callbacks  # [-] callbacks run
uint64 exceptions  # [-] exceptions caught from callbacks and timers (each puts the component in ERROR)
float64 callback_time_mean_s  # [s] mean callback duration since start
float64 callback_time_max_s  # [s] longest callback since start
float64 busy_s  # [s] how long the callback running now has run (0: idle); heartbeats come from the process's own thread, so a stuck or flooded component still reports
uint64 backlog  # [-] samples waiting in the component's in-process queues
dockline_msgs/TopicCounters[] subscriptions
dockline_msgs/TopicCounters[] publications
