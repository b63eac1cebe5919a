#pragma once
// Typed RAII publishers and subscriptions over the idlc C types.
//
// Delivery: a sample published in a process goes to that process's
// subscriptions as a shared pointer to the same immutable object (no copy,
// exactly once: DDS itself is told to ignore local peers) and, when readers in
// other processes are matched, over DDS as well.
#include <dds/dds.h>
#include <atomic>
#include <climits>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "dockline/core/executor.hpp"
#include "dockline/core/msg.hpp"
#include "dockline/core/qos.hpp"

namespace dockline {

struct EndpointCounters {
  std::atomic<uint64_t> count{0};
  std::atomic<uint64_t> dropped{0};
  std::atomic<uint64_t> queued{0};  // subscriptions: samples in the in-process queue, not yet handled
};

class IntraEndpoint {
 public:
  virtual ~IntraEndpoint() = default;
  // `tag`: the sample's lockstep tag (lockstep::write_tag() when it was written).
  virtual void deliver_local(const std::shared_ptr<const void>& sample, int64_t tag) = 0;
  virtual bool reliable() const = 0;
  virtual bool wants_latched() const = 0;
};

// The local subscribers of one topic, shared by every publisher of that topic.
class IntraTopic {
 public:
  explicit IntraTopic(const dds_topic_descriptor_t* d) : desc(d) {}
  const dds_topic_descriptor_t* desc;
  void add(IntraEndpoint* e);
  void remove(IntraEndpoint* e);
  // Delivers to every matching local subscriber; returns how many got it.
  std::size_t deliver(const std::shared_ptr<const void>& s, bool reliable_writer, bool latched_writer, int64_t tag);

 private:
  std::mutex m_;
  std::vector<IntraEndpoint*> subs_;
  std::shared_ptr<const void> last_latched_;
  int64_t last_latched_tag_ = -1;
};

class IntraBus {
 public:
  // Throws if the topic is already used with another type in this process.
  std::shared_ptr<IntraTopic> topic(const std::string& dds_name, const dds_topic_descriptor_t* desc);

 private:
  std::mutex m_;
  std::unordered_map<std::string, std::shared_ptr<IntraTopic>> topics_;
};

class PublisherBase {
 public:
  PublisherBase(const std::string& ros_name, const dds_topic_descriptor_t* desc, const QosSpec& qos);
  ~PublisherBase();
  PublisherBase(const PublisherBase&) = delete;
  PublisherBase& operator=(const PublisherBase&) = delete;

  const std::string& topic_name() const { return name_; }
  dds_entity_t writer() const { return writer_; }
  const EndpointCounters& counters() const { return *counters_; }
  std::shared_ptr<EndpointCounters> counters_ptr() const { return counters_; }
  // Number of readers in other processes currently matched.
  uint32_t remote_readers() const;
  // Blocks until at least `n` remote readers are matched (tests, benchmarks).
  bool wait_for_readers(uint32_t n, double timeout_s) const;

 protected:
  bool publish_raw(const std::shared_ptr<const void>& sample);

 private:
  std::string name_;
  QosSpec qos_;
  dds_entity_t writer_ = 0;
  std::shared_ptr<IntraTopic> intra_;
  std::shared_ptr<EndpointCounters> counters_;
};

template <Message T>
class Publisher : public PublisherBase {
 public:
  Publisher(const std::string& ros_name, const QosSpec& qos)
      : PublisherBase(ros_name, MsgTraits<T>::descriptor(), qos) {}
  // Publishes a sample; it must not be changed afterwards (subscribers share it).
  // Returns false when DDS refused or timed out (counted as dropped).
  bool publish(std::shared_ptr<const T> msg) { return publish_raw(std::static_pointer_cast<const void>(std::move(msg))); }
  bool publish(std::shared_ptr<T> msg) { return publish(std::shared_ptr<const T>(std::move(msg))); }
};

class SubscriptionBase : public IntraEndpoint, public Waitable {
 public:
  SubscriptionBase(const std::string& ros_name, const dds_topic_descriptor_t* desc, const QosSpec& qos,
                   Executor& exec);
  ~SubscriptionBase() override;
  SubscriptionBase(const SubscriptionBase&) = delete;
  SubscriptionBase& operator=(const SubscriptionBase&) = delete;

  const std::string& topic_name() const { return name_; }
  dds_entity_t reader() const { return reader_; }
  const EndpointCounters& counters() const { return *counters_; }
  std::shared_ptr<EndpointCounters> counters_ptr() const { return counters_; }
  // Number of writers in other processes currently matched.
  uint32_t remote_writers() const;
  bool wait_for_writers(uint32_t n, double timeout_s) const;

  void deliver_local(const std::shared_ptr<const void>& sample, int64_t tag) override;
  bool reliable() const override { return is_reliable(qos_.profile); }
  bool wants_latched() const override { return is_transient_local(qos_.profile); }
  void execute() override;

  // Lockstep (the executor's thread): hands over, in arrival order, the samples tagged
  // before `tag` (handled by the round), keeping the later ones for a later round.
  void lockstep_collect(int64_t tag, const std::function<void(int64_t, uint64_t, std::shared_ptr<const void>)>& out);
  // Lockstep (any thread): whether a round with this tag could have something to hand
  // over (samples arrived or held back with an earlier tag). False positives are harmless.
  bool lockstep_may_have(int64_t tag) const;
  // Runs the callback on one sample, guarded and counted.
  void run_sample(const std::shared_ptr<const void>& sample) { run(sample); }

 protected:
  virtual void invoke(const std::shared_ptr<const void>& sample) = 0;
  // Starts delivery (called by the typed subclass once its callback is set) and
  // stops it (before the callback goes). Destroy a subscription only while its
  // executor is not running or from the executor's own thread.
  void activate();
  void deactivate();

 private:
  void run(const std::shared_ptr<const void>& sample);
  // Takes what arrived (intra-process queue, DDS); outside lockstep runs it, in lockstep
  // keeps the samples written in rounds for lockstep_collect and runs the others. `all`:
  // until nothing is left (a lockstep round); else only what had arrived (see pubsub.cpp).
  void take_arrived(bool all);
  void arrived(std::shared_ptr<const void> sample, int64_t tag);
  std::string name_;
  const dds_topic_descriptor_t* desc_;
  QosSpec qos_;
  Executor& exec_;
  dds_entity_t reader_ = 0;
  dds_entity_t readcond_ = 0;
  dds_entity_t guard_ = 0;
  std::shared_ptr<IntraTopic> intra_;
  std::mutex qm_;
  std::deque<std::pair<std::shared_ptr<const void>, int64_t>> queue_;  // sample, lockstep tag
  std::size_t max_queue_;
  struct Pending {
    int64_t tag;
    uint64_t seq;
    std::shared_ptr<const void> sample;
  };
  std::deque<Pending> pending_;  // lockstep: waiting for their round (executor thread only)
  std::atomic<int64_t> min_pending_tag_{INT64_MAX};  // of pending_, for other threads
  std::atomic<int> taking_{0};  // take_arrived is moving samples (lockstep_may_have: assume some)
  uint64_t arrivals_ = 0;
  std::shared_ptr<EndpointCounters> counters_;
};

template <Message T>
class Subscription : public SubscriptionBase {
 public:
  using Callback = std::function<void(const MsgPtr<T>&)>;
  Subscription(const std::string& ros_name, const QosSpec& qos, Executor& exec, Callback cb)
      : SubscriptionBase(ros_name, MsgTraits<T>::descriptor(), qos, exec), cb_(std::move(cb)) {
    activate();
  }
  ~Subscription() override { deactivate(); }

 protected:
  void invoke(const std::shared_ptr<const void>& s) override { cb_(std::static_pointer_cast<const T>(s)); }

 private:
  Callback cb_;
};

}  // namespace dockline
