#pragma once
// A waitset-based executor: wakes on samples (DDS or intra-process) and timers,
// runs callbacks one at a time on its own thread. Each component has one, so a
// slow component never delays another's callbacks.
#include <dds/dds.h>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dockline/core/clock.hpp"

namespace dockline {

// Something an executor waits on: attached to the waitset with itself as argument.
class Waitable {
 public:
  virtual ~Waitable() = default;
  virtual void execute() = 0;
};

struct CallbackStats {
  uint64_t callbacks = 0;
  double total_s = 0;
  double max_s = 0;
  void add(double s) { ++callbacks; total_s += s; if (s > max_s) max_s = s; }
};

class Timer {
 public:
  void cancel() { cancelled_ = true; }
  bool cancelled() const { return cancelled_; }
  int64_t period_ns() const { return period_ns_; }
  void set_period(int64_t ns) { period_ns_ = ns; }

 private:
  friend class Executor;
  int64_t period_ns_ = 0;
  int64_t next_ns_ = 0;
  bool sim_time_ = false;
  std::atomic<bool> cancelled_{false};
  std::function<void()> cb_;
};

class SubscriptionBase;

// What one lockstep round ran on one executor (core/lockstep.hpp).
struct RoundResult {
  uint64_t samples = 0, timers = 0;
};

class Executor {
 public:
  // `lockstep_exempt`: never takes part in lockstep rounds (the runtime's own services).
  Executor(std::string name, Clock& clock, bool lockstep_exempt = false);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  const std::string& name() const { return name_; }
  dds_entity_t waitset() const { return waitset_; }
  void attach(dds_entity_t cond, Waitable* w);
  void detach(dds_entity_t cond);
  // A timer on the component's clock (sim time in SIL) or, with wall=true, on the wall clock.
  std::shared_ptr<Timer> add_timer(double period_s, std::function<void()> cb, bool wall = false);

  // Runs until stop(); or runs pending work for at most `timeout_s`.
  void spin();
  void spin_once(double timeout_s);
  void start_thread();
  void stop();              // makes spin() return; joins the thread if started
  void wake();              // re-evaluates timers now (clock updates)
  bool running() const { return running_; }
  // A copy: heartbeats read it from other threads (a driver's I/O thread setting its state).
  CallbackStats stats() const {
    std::lock_guard lk(stats_m_);
    return stats_;
  }
  void add_stats(double s) {
    busy_since_ns_.store(0, std::memory_order_relaxed);
    std::lock_guard lk(stats_m_);
    stats_.add(s);
  }
  // A callback starts (steady clock; add_stats ends it). busy_s: how long the one running
  // now has run, 0 when idle; read by the heartbeat thread.
  void begin_callback(int64_t t0) { busy_since_ns_.store(t0, std::memory_order_relaxed); }
  double busy_s() const {
    const int64_t t = busy_since_ns_.load(std::memory_order_relaxed);
    return t ? static_cast<double>(Clock::steady_ns() - t) * 1e-9 : 0.0;
  }

  // Component code that throws never ends the process: every timer callback and every
  // Waitable::execute runs guarded; what it threw is counted and handed to this handler
  // (the component's Context puts it in ERROR). Without a handler it is logged.
  using ExceptionHandler = std::function<void(const std::string& what)>;
  void on_exception(ExceptionHandler h);
  // Counts one exception and reports it; subscriptions call it per sample, naming the topic.
  void report_exception(const std::string& what);
  uint64_t exceptions() const { return exceptions_; }

  // Lockstep (core/lockstep.hpp): this executor's sim-time timers and the samples written
  // in rounds run only inside rounds, in a fixed order.
  bool lockstep() const { return lockstep_; }
  void add_lockstep_source(SubscriptionBase* s);
  void remove_lockstep_source(SubscriptionBase* s);
  // Asks the executor's thread to run a round (samples tagged before `tag`, then due
  // timers); `done` is called from that thread when it has. False when not spinning.
  bool request_round(int64_t tag, std::function<void(const RoundResult&)> done);
  // Whether a round with this tag has anything to run here (samples, sim timers due by
  // now); the agent does not wake an executor that has not. False positives are harmless.
  bool round_work_due(int64_t tag);

 private:
  enum class Which { All, Wall, Sim };
  int64_t fire_timers(Which which = Which::All, uint64_t* fired = nullptr);  // ns until the next wall deadline (or a cap)
  void run_round();
  std::string name_;
  Clock& clock_;
  dds_entity_t waitset_ = 0;
  dds_entity_t wake_ = 0;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex timers_m_;
  std::vector<std::shared_ptr<Timer>> timers_;
  int clock_listener_ = 0;
  mutable std::mutex stats_m_;
  CallbackStats stats_;
  std::atomic<int64_t> busy_since_ns_{0};
  std::mutex exc_m_;
  ExceptionHandler on_exception_;
  std::atomic<uint64_t> exceptions_{0};
  bool lockstep_ = false;
  std::vector<SubscriptionBase*> sources_;  // lockstep: in creation order (the order of a round)
  std::mutex round_m_;
  bool round_pending_ = false;
  int64_t round_tag_ = 0;
  std::function<void(const RoundResult&)> round_done_;
};

}  // namespace dockline
