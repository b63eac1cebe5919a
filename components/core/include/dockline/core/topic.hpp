#pragma once
// A topic declaration: name, message type and QoS in one place (dockline/topics.hpp).
#include "dockline/core/msg.hpp"
#include "dockline/core/qos.hpp"

namespace dockline {

template <Message T>
struct Topic {
  using Type = T;
  const char* name;  // relative ("sonar/image") or absolute ("/clock") ROS-style name
  QosSpec qos;
};

}  // namespace dockline

// Binds a generated C type (prefix dockline_msgs_msg_dds__) to its descriptor.
#define DOCKLINE_MSG(CType)                                                              \
  template <>                                                                            \
  struct dockline::MsgTraits<CType> {                                                    \
    static const dds_topic_descriptor_t* descriptor() { return &CType##_desc; }          \
  };
