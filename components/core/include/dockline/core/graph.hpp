#pragma once
// The DDS graph as the built-in topics tell it (no daemon, no cache to go stale):
// participants with host and process, and every reader and writer with its QoS.
#include <dds/dds.h>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/qos.hpp"

namespace dockline {

struct ParticipantInfo {
  dds_guid_t key;
  std::string host, process;
  int pid = 0;
};

struct EndpointInfo {
  std::string topic;       // DDS topic name ("rt/...")
  std::string type;        // DDS type name
  bool writer = false;
  std::string qos;         // describe_qos()
  bool reliable = false;
  bool transient_local = false;
  ParticipantInfo participant;
};

class Graph {
 public:
  Graph();
  ~Graph();
  // Takes what discovery has learned so far; waits up to `settle_s` for more.
  void refresh(double settle_s = 0.0);
  const std::vector<EndpointInfo>& endpoints() const { return endpoints_; }
  // Writers of a topic (ROS name "/a/b" or DDS name "rt/a/b").
  std::vector<EndpointInfo> writers_of(const std::string& topic) const;
  // Waits until a writer of `topic` is known; returns it.
  std::optional<EndpointInfo> wait_for_writer(const std::string& topic, double timeout_s);

 private:
  void take();
  dds_entity_t pp_reader_ = 0, pub_reader_ = 0, sub_reader_ = 0;
  std::vector<ParticipantInfo> participants_;
  std::vector<EndpointInfo> endpoints_;
};

// A QoS for a reader that matches a discovered writer.
QosSpec reader_qos_for(const EndpointInfo& writer);

// A subscription to a topic whose type is known only by its descriptor
// (from dockline/reflect.hpp): for tools, the launcher's readiness checks and tests.
class GenericSubscription : public SubscriptionBase {
 public:
  using Callback = std::function<void(const std::shared_ptr<const void>&)>;
  GenericSubscription(const std::string& ros_name, const dds_topic_descriptor_t* desc, const QosSpec& qos,
                      Executor& exec, Callback cb)
      : SubscriptionBase(ros_name, desc, qos, exec), cb_(std::move(cb)) {
    activate();
  }
  ~GenericSubscription() override { deactivate(); }

 protected:
  void invoke(const std::shared_ptr<const void>& s) override { cb_(s); }

 private:
  Callback cb_;
};

}  // namespace dockline
