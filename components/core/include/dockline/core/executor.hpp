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

class Executor {
 public:
  Executor(std::string name, Clock& clock);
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
    std::lock_guard lk(stats_m_);
    stats_.add(s);
  }

  // Component code that throws never ends the process: every timer callback and every
  // Waitable::execute runs guarded; what it threw is counted and handed to this handler
  // (the component's Context puts it in ERROR). Without a handler it is logged.
  using ExceptionHandler = std::function<void(const std::string& what)>;
  void on_exception(ExceptionHandler h);
  // Counts one exception and reports it; subscriptions call it per sample, naming the topic.
  void report_exception(const std::string& what);
  uint64_t exceptions() const { return exceptions_; }

 private:
  int64_t fire_timers();   // returns ns until the next wall deadline (or a cap)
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
  std::mutex exc_m_;
  ExceptionHandler on_exception_;
  std::atomic<uint64_t> exceptions_{0};
};

}  // namespace dockline
