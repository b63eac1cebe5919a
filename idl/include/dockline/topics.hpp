#pragma once
// Every topic of dockline, declared once: name, message type, QoS.
// Components refer to these declarations, never to string literals.
// Relative names are resolved in the component's namespace ("vehicle" ->
// /vehicle/sonar/image -> DDS "rt/vehicle/sonar/image"); absolute names are global.
#include "dockline/core/topic.hpp"
#include "dockline/msgs.hpp"

DOCKLINE_MSG(dockline_msgs_msg_dds__Clock_)
DOCKLINE_MSG(dockline_msgs_msg_dds__Heartbeat_)
DOCKLINE_MSG(dockline_msgs_msg_dds__LogRecord_)
DOCKLINE_MSG(dockline_msgs_msg_dds__ParamRequest_)
DOCKLINE_MSG(dockline_msgs_msg_dds__ParamReply_)
DOCKLINE_MSG(dockline_msgs_msg_dds__ParameterEvent_)
DOCKLINE_MSG(dockline_msgs_msg_dds__Blob_)

namespace dockline::topics {

namespace m {
using Clock = dockline_msgs_msg_dds__Clock_;
using Heartbeat = dockline_msgs_msg_dds__Heartbeat_;
using LogRecord = dockline_msgs_msg_dds__LogRecord_;
using ParamRequest = dockline_msgs_msg_dds__ParamRequest_;
using ParamReply = dockline_msgs_msg_dds__ParamReply_;
using ParameterEvent = dockline_msgs_msg_dds__ParameterEvent_;
using Blob = dockline_msgs_msg_dds__Blob_;
}  // namespace m

// Runtime topics (global).
inline constexpr Topic<m::Clock> kClock{"/clock", {QosProfile::SensorData, 1}};
inline constexpr Topic<m::Heartbeat> kHeartbeat{"/dockline/heartbeat", {QosProfile::Latched, 1}};
// Heartbeats carry no key, so every component's writer feeds one instance: a reader
// keeps many samples, or the burst of latched heartbeats at start-up overwrites itself.
inline constexpr QosSpec kHeartbeatReaderQos{QosProfile::Latched, 256};
inline constexpr Topic<m::LogRecord> kLog{"/dockline/log", {QosProfile::ReliableState, 100}};
inline constexpr Topic<m::ParamRequest> kParamRequest{"/dockline/param/request", {QosProfile::Command, 100}};
inline constexpr Topic<m::ParamReply> kParamReply{"/dockline/param/reply", {QosProfile::Command, 100}};
inline constexpr Topic<m::ParameterEvent> kParameterEvents{"/parameter_events", {QosProfile::ReliableState, 100}};

// Transport benchmark and tests.
inline constexpr Topic<m::Blob> kBenchBlob{"bench/blob", {QosProfile::Bulk, 4}};

}  // namespace dockline::topics
