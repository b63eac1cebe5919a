#pragma once
// The runtime's own topics: clock, heartbeat, log, parameter service. Declared by core
// (which publishes and serves them) so that core never includes the application's
// topic list (dockline/topics.hpp, which includes this header).
#include "dockline/core/topic.hpp"
#include "dockline_msgs/core.h"

DOCKLINE_MSG(dockline_msgs_msg_dds__Clock_)
DOCKLINE_MSG(dockline_msgs_msg_dds__LockstepProbe_)
DOCKLINE_MSG(dockline_msgs_msg_dds__LockstepReport_)
DOCKLINE_MSG(dockline_msgs_msg_dds__Heartbeat_)
DOCKLINE_MSG(dockline_msgs_msg_dds__LogRecord_)
DOCKLINE_MSG(dockline_msgs_msg_dds__ParamRequest_)
DOCKLINE_MSG(dockline_msgs_msg_dds__ParamReply_)
DOCKLINE_MSG(dockline_msgs_msg_dds__ParameterEvent_)

namespace dockline::topics {

namespace m {
using Clock = dockline_msgs_msg_dds__Clock_;
using LockstepProbe = dockline_msgs_msg_dds__LockstepProbe_;
using LockstepReport = dockline_msgs_msg_dds__LockstepReport_;
using Heartbeat = dockline_msgs_msg_dds__Heartbeat_;
using LogRecord = dockline_msgs_msg_dds__LogRecord_;
using ParamRequest = dockline_msgs_msg_dds__ParamRequest_;
using ParamReply = dockline_msgs_msg_dds__ParamReply_;
using ParameterEvent = dockline_msgs_msg_dds__ParameterEvent_;
}  // namespace m

// Runtime topics (global).
inline constexpr Topic<m::Clock> kClock{"/clock", {QosProfile::SensorData, 1}};
// Lockstep (core/lockstep.hpp): the world's probes and the processes' answers. Reliable:
// a lost probe or answer would stall the world until its deadline.
inline constexpr Topic<m::LockstepProbe> kLockstepProbe{"/dockline/lockstep/probe", {QosProfile::ReliableState, 8}};
inline constexpr Topic<m::LockstepReport> kLockstepReport{"/dockline/lockstep/report", {QosProfile::Command, 256}};
inline constexpr Topic<m::Heartbeat> kHeartbeat{"/dockline/heartbeat", {QosProfile::Latched, 1}};
// Heartbeats carry no key, so every component's writer feeds one instance: a reader
// keeps many samples, or the burst of latched heartbeats at start-up overwrites itself.
inline constexpr QosSpec kHeartbeatReaderQos{QosProfile::Latched, 256};
// Transient-local like ROS 2's /rosout: a reader that joins late still gets the recent
// records, so the lines a process logs before discovery completes are not lost.
inline constexpr Topic<m::LogRecord> kLog{"/dockline/log", {QosProfile::Latched, 200}};
inline constexpr Topic<m::ParamRequest> kParamRequest{"/dockline/param/request", {QosProfile::Command, 100}};
inline constexpr Topic<m::ParamReply> kParamReply{"/dockline/param/reply", {QosProfile::Command, 100}};
inline constexpr Topic<m::ParameterEvent> kParameterEvents{"/parameter_events", {QosProfile::ReliableState, 100}};

}  // namespace dockline::topics
