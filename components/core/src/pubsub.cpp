#include "dockline/core/pubsub.hpp"

#include <algorithm>
#include <cstring>
#include <functional>

#include "dockline/core/error.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/runtime.hpp"

namespace dockline {

namespace {
// Waits on a waitset woken by the entity's matched status until `done` holds.
bool wait_matched(dds_entity_t e, uint32_t status, const std::function<bool()>& done, double timeout_s) {
  auto deadline = Clock::steady_ns() + static_cast<int64_t>(timeout_s * 1e9);
  dds_entity_t ws = dds_create_waitset(Runtime::get().participant());
  dds_set_status_mask(e, status);
  dds_waitset_attach(ws, e, 0);
  bool ok = false;
  while (true) {
    if (done()) { ok = true; break; }
    int64_t left = deadline - Clock::steady_ns();
    if (left <= 0) break;
    dds_waitset_wait(ws, nullptr, 0, std::min<int64_t>(left, DDS_MSECS(100)));
  }
  dds_delete(ws);
  return ok;
}
}  // namespace

// ---- intra-process bus ------------------------------------------------------

void IntraTopic::add(IntraEndpoint* e) {
  std::shared_ptr<const void> last;
  int64_t tag;
  {
    std::lock_guard lk(m_);
    subs_.push_back(e);
    last = last_latched_;
    tag = last_latched_tag_;
  }
  // A late-joining latched subscriber gets the last latched sample, as DDS would.
  if (last && e->wants_latched()) e->deliver_local(last, tag);
}

void IntraTopic::remove(IntraEndpoint* e) {
  std::lock_guard lk(m_);
  std::erase(subs_, e);
}

std::size_t IntraTopic::deliver(const std::shared_ptr<const void>& s, bool reliable_writer, bool latched_writer,
                                int64_t tag) {
  std::lock_guard lk(m_);
  if (latched_writer) last_latched_ = s, last_latched_tag_ = tag;
  std::size_t n = 0;
  for (auto* e : subs_) {
    // Offered/requested rule: a best-effort writer does not match a reliable reader.
    if (e->reliable() && !reliable_writer) continue;
    e->deliver_local(s, tag);
    ++n;
  }
  return n;
}

std::shared_ptr<IntraTopic> IntraBus::topic(const std::string& dds_name, const dds_topic_descriptor_t* desc) {
  std::lock_guard lk(m_);
  auto& t = topics_[dds_name];
  if (!t) t = std::make_shared<IntraTopic>(desc);
  if (std::strcmp(t->desc->m_typename, desc->m_typename) != 0)
    throw Error("topic '" + from_dds_topic(dds_name) + "' is used with type " + t->desc->m_typename + " and " +
                desc->m_typename + " in one process");
  return t;
}

// ---- publisher ---------------------------------------------------------------

PublisherBase::PublisherBase(const std::string& ros_name, const dds_topic_descriptor_t* desc, const QosSpec& qos)
    : name_(ros_name), qos_(qos), counters_(std::make_shared<EndpointCounters>()) {
  if (auto e = check_name(ros_name); !e.empty()) throw Error("publisher: " + e);
  auto& rt = Runtime::get();
  std::string dds = to_dds_topic(ros_name);
  dds_entity_t topic = rt.topic(dds, desc);
  auto q = make_qos(qos_);
  writer_ = dds_create_writer(rt.participant(), topic, q.get(), nullptr);
  if (writer_ < 0) throw Error("cannot create writer for " + ros_name + ": " + dds_strretcode(writer_));
  intra_ = rt.bus().topic(dds, desc);
}

PublisherBase::~PublisherBase() {
  if (writer_ > 0) dds_delete(writer_);
}

uint32_t PublisherBase::remote_readers() const {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

bool PublisherBase::wait_for_readers(uint32_t n, double timeout_s) const {
  return wait_matched(writer_, DDS_PUBLICATION_MATCHED_STATUS, [&] { return remote_readers() >= n; }, timeout_s);
}

bool PublisherBase::publish_raw(const std::shared_ptr<const void>& sample) {
  counters_->count++;
  // In a lockstep round the sample's source timestamp is its tag (the round it was written in).
  const int64_t tag = lockstep::write_tag();
  if (tag >= 0) lockstep::detail::note_written();
  intra_->deliver(sample, is_reliable(qos_.profile), is_transient_local(qos_.profile), tag);
  // Volatile samples with no remote reader have nobody to go to over DDS: skip the
  // serialisation. Transient-local ones are kept by the writer for late joiners.
  if (!is_transient_local(qos_.profile) && remote_readers() == 0) return true;
  dds_return_t rc = tag >= 0 ? dds_write_ts(writer_, sample.get(), tag) : dds_write(writer_, sample.get());
  if (rc < 0) {
    counters_->dropped++;
    return false;
  }
  return true;
}

// ---- subscription -------------------------------------------------------------

SubscriptionBase::SubscriptionBase(const std::string& ros_name, const dds_topic_descriptor_t* desc,
                                   const QosSpec& qos, Executor& exec)
    : name_(ros_name), desc_(desc), qos_(qos), exec_(exec), counters_(std::make_shared<EndpointCounters>()) {
  if (auto e = check_name(ros_name); !e.empty()) throw Error("subscription: " + e);
  auto& rt = Runtime::get();
  std::string dds = to_dds_topic(ros_name);
  dds_entity_t topic = rt.topic(dds, desc);
  auto q = make_qos(qos_);
  reader_ = dds_create_reader(rt.participant(), topic, q.get(), nullptr);
  if (reader_ < 0) throw Error("cannot create reader for " + ros_name + ": " + dds_strretcode(reader_));
  readcond_ = dds_check(dds_create_readcondition(reader_, DDS_ANY_STATE), "read condition for " + ros_name);
  guard_ = dds_check(dds_create_guardcondition(rt.participant()), "guard condition for " + ros_name);
  int32_t depth = qos_.depth > 0 ? qos_.depth : default_depth(qos_.profile);
  max_queue_ = static_cast<std::size_t>(std::max(1, depth));
  intra_ = rt.bus().topic(dds, desc);
}

void SubscriptionBase::activate() {
  if (exec_.lockstep()) exec_.add_lockstep_source(this);
  exec_.attach(readcond_, this);
  exec_.attach(guard_, this);
  intra_->add(this);
}

void SubscriptionBase::deactivate() {
  if (!intra_) return;
  if (exec_.lockstep()) exec_.remove_lockstep_source(this);
  intra_->remove(this);
  exec_.detach(readcond_);
  exec_.detach(guard_);
  intra_.reset();
}

SubscriptionBase::~SubscriptionBase() {
  deactivate();
  if (reader_ > 0) dds_delete(reader_);
  if (guard_ > 0) dds_delete(guard_);
}

uint32_t SubscriptionBase::remote_writers() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
  return st.current_count;
}

bool SubscriptionBase::wait_for_writers(uint32_t n, double timeout_s) const {
  return wait_matched(reader_, DDS_SUBSCRIPTION_MATCHED_STATUS, [&] { return remote_writers() >= n; }, timeout_s);
}

void SubscriptionBase::deliver_local(const std::shared_ptr<const void>& sample, int64_t tag) {
  {
    std::lock_guard lk(qm_);
    if (queue_.size() >= max_queue_) {
      queue_.pop_front();  // keep-last semantics: the oldest goes
      counters_->dropped++;
    }
    queue_.emplace_back(sample, tag);
    counters_->queued = queue_.size();
  }
  dds_set_guardcondition(guard_, true);
}

void SubscriptionBase::run(const std::shared_ptr<const void>& sample) {
  counters_->count++;
  int64_t t0 = Clock::steady_ns();
  exec_.begin_callback(t0);
  // Caught here, not only in the executor, so the samples queued after this one still run.
  try {
    invoke(sample);
  } catch (const std::exception& e) {
    exec_.report_exception("callback on " + name_ + " threw: " + e.what());
  } catch (...) {
    exec_.report_exception("callback on " + name_ + " threw an exception that is not a std::exception");
  }
  exec_.add_stats(static_cast<double>(Clock::steady_ns() - t0) * 1e-9);
}

void SubscriptionBase::arrived(std::shared_ptr<const void> sample, int64_t tag) {
  if (!exec_.lockstep() || !lockstep::is_round_tag(tag)) {
    run(sample);
    return;
  }
  if (pending_.size() >= max_queue_) {
    pending_.pop_front();  // keep-last, as the queue and the reader's history
    counters_->dropped++;
  }
  pending_.push_back({tag, arrivals_++, std::move(sample)});
  if (tag < min_pending_tag_) min_pending_tag_ = tag;
}

// The order of the checks matters: a sample is first in the queue or the reader, then
// (taking_ raised before it leaves them) on its way, then in pending_ (before taking_
// drops), so it is seen in one of them whenever the executor thread moves it meanwhile.
bool SubscriptionBase::lockstep_may_have(int64_t tag) const {
  {
    std::lock_guard lk(const_cast<std::mutex&>(qm_));
    if (!queue_.empty()) return true;
  }
  if (dds_triggered(readcond_) > 0) return true;
  if (taking_.load() > 0) return true;
  return min_pending_tag_.load() < tag;
}

void SubscriptionBase::take_arrived(bool all) {
  struct Taking {
    std::atomic<int>& n;
    explicit Taking(std::atomic<int>& x) : n(x) { ++n; }
    ~Taking() { --n; }
  } taking(taking_);
  bool b;
  dds_take_guardcondition(guard_, &b);
  // Outside a lockstep round only what is here now runs: samples that keep coming while
  // these run wait for the executor's next pass, so its timers (the component's heartbeat
  // among them) run in between. Draining until empty starved them under a steady stream
  // of frames slower to handle than to arrive (issue 16: a busy camera detector's
  // heartbeat was 50 s old). A round (`all`) takes everything written before it.
  std::deque<std::pair<std::shared_ptr<const void>, int64_t>> batch;
  while (true) {
    {
      std::lock_guard lk(qm_);
      batch.swap(queue_);
      counters_->queued = 0;
    }
    if (batch.empty()) break;
    for (auto& s : batch) arrived(std::move(s.first), s.second);
    batch.clear();
    if (!all) break;
  }
  // Samples from other processes: deserialised into a sample we own, then shared (outside
  // a round at most a history's worth per pass; the read condition stays triggered for the rest).
  for (std::size_t budget = all ? SIZE_MAX : std::max<std::size_t>(max_queue_, 1); budget > 0; --budget) {
    void* p = dds_alloc(desc_->m_size);
    std::memset(p, 0, desc_->m_size);
    void* buf[1] = {p};
    dds_sample_info_t info;
    dds_return_t n = dds_take(reader_, buf, &info, 1, 1);
    if (n <= 0 || !info.valid_data) {
      free_sample(p, desc_);
      if (n <= 0) break;
      continue;
    }
    const auto* d = desc_;
    arrived(std::shared_ptr<const void>(p, [d](const void* q) { free_sample(const_cast<void*>(q), d); }),
            info.source_timestamp);
  }
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(reader_, &lost) == 0 && lost.total_count_change > 0)
    counters_->dropped += static_cast<uint64_t>(lost.total_count_change);
}

void SubscriptionBase::execute() { take_arrived(false); }

void SubscriptionBase::lockstep_collect(int64_t tag,
                                        const std::function<void(int64_t, uint64_t, std::shared_ptr<const void>)>& out) {
  take_arrived(true);
  while (!pending_.empty() && pending_.front().tag < tag) {
    out(pending_.front().tag, pending_.front().seq, std::move(pending_.front().sample));
    pending_.pop_front();
  }
  // Later-tagged samples behind an earlier one (two writers) are rare; keep arrival order
  // among those that qualify.
  int64_t lowest = INT64_MAX;
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->tag < tag) {
      out(it->tag, it->seq, std::move(it->sample));
      it = pending_.erase(it);
    } else {
      lowest = std::min(lowest, it->tag);
      ++it;
    }
  }
  min_pending_tag_ = lowest;
}

}  // namespace dockline
