#pragma once
// All idlc-generated C types of dockline_msgs. The generated reflection includes this
// header alone, so a message file missing here fails the build of dockline_msgs.
#include "dockline_msgs/core.h"
#include "dockline_msgs/dock.h"
#include "dockline_msgs/guidance.h"
#include "dockline_msgs/navigation.h"
#include "dockline_msgs/perception.h"
#include "dockline_msgs/safety.h"
#include "dockline_msgs/sensors.h"
#include "dockline_msgs/sim.h"
