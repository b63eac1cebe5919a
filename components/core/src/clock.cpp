#include "dockline/core/clock.hpp"

#include <chrono>

namespace dockline {

int64_t Clock::wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
int64_t Clock::steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int64_t Clock::now_ns() const { return source_ == ClockSource::Wall ? wall_ns() : sim_ns_.load(); }

void Clock::set_sim_time(int64_t t) {
  // Time never runs backwards for components; a replay restart is a new process.
  int64_t prev = sim_ns_.load();
  while (t > prev && !sim_ns_.compare_exchange_weak(prev, t)) {
  }
  sim_started_ = true;
  std::vector<std::function<void()>> fns;
  {
    std::lock_guard lk(m_);
    for (auto& [id, fn] : listeners_) fns.push_back(fn);
  }
  for (auto& fn : fns) fn();
}

int Clock::add_listener(std::function<void()> fn) {
  std::lock_guard lk(m_);
  listeners_.emplace_back(next_id_, std::move(fn));
  return next_id_++;
}

void Clock::remove_listener(int id) {
  std::lock_guard lk(m_);
  std::erase_if(listeners_, [id](auto& p) { return p.first == id; });
}

}  // namespace dockline
