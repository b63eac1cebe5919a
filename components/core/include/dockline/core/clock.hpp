#pragma once
// Time for components: the wall clock at sea, the simulator's (or player's)
// /clock topic in SIL and replay, so a mission can run faster than real time.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

namespace dockline {

enum class ClockSource { Wall, Sim };

class Clock {
 public:
  explicit Clock(ClockSource src = ClockSource::Wall) : source_(src) {}
  ClockSource source() const { return source_; }
  // Nanoseconds since the epoch (wall) or since the simulation's start (sim).
  int64_t now_ns() const;
  double now_s() const { return static_cast<double>(now_ns()) * 1e-9; }
  // Sim only: true once the first /clock sample arrived.
  bool started() const { return source_ == ClockSource::Wall || sim_started_.load(); }
  // Fed by the runtime's /clock subscription (or by a simulator in the same process).
  void set_sim_time(int64_t t_ns);
  // Called (from the thread that set the time) after every sim time update.
  int add_listener(std::function<void()> fn);
  void remove_listener(int id);

  static int64_t wall_ns();
  static int64_t steady_ns();

 private:
  ClockSource source_;
  std::atomic<int64_t> sim_ns_{0};
  std::atomic<bool> sim_started_{false};
  std::mutex m_;
  std::vector<std::pair<int, std::function<void()>>> listeners_;
  int next_id_ = 1;
};

}  // namespace dockline
