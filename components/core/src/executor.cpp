#include "dockline/core/executor.hpp"

#include <algorithm>
#include <tuple>

#include "dockline/core/error.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/core/log.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"

namespace dockline {

namespace {
// With sim-time timers the executor is woken by every clock update; this cap only
// bounds how long a missed wake-up could delay them.
constexpr int64_t kMaxWaitNs = 50'000'000;
}  // namespace

Executor::Executor(std::string name, Clock& clock, bool lockstep_exempt) : name_(std::move(name)), clock_(clock) {
  lockstep_ = !lockstep_exempt && clock_.source() == ClockSource::Sim && lockstep::requested();
  dds_entity_t pp = Runtime::get().participant();
  waitset_ = dds_check(dds_create_waitset(pp), "create waitset for " + name_);
  wake_ = dds_check(dds_create_guardcondition(pp), "create guard condition for " + name_);
  dds_check(dds_waitset_attach(waitset_, wake_, 0), "attach guard condition");
  if (clock_.source() == ClockSource::Sim && !lockstep_) clock_listener_ = clock_.add_listener([this] { wake(); });
  if (lockstep_) lockstep::detail::register_executor(this);
}

Executor::~Executor() {
  if (lockstep_) lockstep::detail::unregister_executor(this);
  stop();
  if (clock_listener_) clock_.remove_listener(clock_listener_);
  dds_delete(waitset_);
  dds_delete(wake_);
}

void Executor::attach(dds_entity_t cond, Waitable* w) {
  dds_check(dds_waitset_attach(waitset_, cond, reinterpret_cast<dds_attach_t>(w)), "attach to " + name_);
}

void Executor::detach(dds_entity_t cond) { dds_waitset_detach(waitset_, cond); }

std::shared_ptr<Timer> Executor::add_timer(double period_s, std::function<void()> cb, bool wall) {
  if (!(period_s > 0)) throw Error("timer period must be > 0 s (got " + std::to_string(period_s) + ")");
  auto t = std::make_shared<Timer>();
  t->period_ns_ = static_cast<int64_t>(period_s * 1e9);
  t->sim_time_ = !wall && clock_.source() == ClockSource::Sim;
  t->cb_ = std::move(cb);
  // Wall-clock deadlines are whole periods after the timer's creation. Sim-time deadlines
  // are whole periods of the simulated clock (k × period from 0), whenever the timer is
  // made: one made before the first /clock sample ticks at period, 2 period, ... (so runs
  // repeat exactly), and one made later (a respawned process) ticks on the same grid as
  // its peers, e.g. a camera's triggers at the simulated camera's render times.
  if (t->sim_time_) {
    const int64_t now = clock_.started() ? clock_.now_ns() : 0;
    t->next_ns_ = (now >= 0 ? now / t->period_ns_ : 0) * t->period_ns_ + t->period_ns_;
  } else {
    t->next_ns_ = Clock::steady_ns() + t->period_ns_;
  }
  {
    std::lock_guard lk(timers_m_);
    timers_.push_back(t);
  }
  wake();
  return t;
}

void Executor::wake() { dds_set_guardcondition(wake_, true); }

void Executor::on_exception(ExceptionHandler h) {
  std::lock_guard lk(exc_m_);
  on_exception_ = std::move(h);
}

void Executor::report_exception(const std::string& what) {
  ++exceptions_;
  ExceptionHandler h;
  {
    std::lock_guard lk(exc_m_);
    h = on_exception_;
  }
  try {
    if (h) h(what);
    else get_logger(name_)->error("{}", what);
  } catch (...) {
    // The handler reports; if even that fails, the count above still tells.
  }
}

int64_t Executor::fire_timers(Which which, uint64_t* fired) {
  std::vector<std::shared_ptr<Timer>> due;
  int64_t wait = kMaxWaitNs;
  {
    std::lock_guard lk(timers_m_);
    std::erase_if(timers_, [](auto& t) { return t->cancelled(); });
    for (auto& t : timers_) {
      if (t->sim_time_ && !clock_.started()) continue;
      if ((which == Which::Wall && t->sim_time_) || (which == Which::Sim && !t->sim_time_)) continue;
      int64_t now = t->sim_time_ ? clock_.now_ns() : Clock::steady_ns();
      if (now >= t->next_ns_) {
        due.push_back(t);
        t->next_ns_ += t->period_ns_;
        // Far behind (process stalled, or sim time jumped): resynchronise instead of bursting.
        if (now - t->next_ns_ > 10 * t->period_ns_) t->next_ns_ = now + t->period_ns_;
      }
      if (!t->sim_time_) wait = std::min(wait, std::max<int64_t>(0, t->next_ns_ - now));
      else if (now >= t->next_ns_) wait = 0;
    }
  }
  for (auto& t : due) {
    if (t->cancelled()) continue;
    int64_t t0 = Clock::steady_ns();
    begin_callback(t0);
    try {
      t->cb_();
    } catch (const std::exception& e) {
      report_exception(std::string("timer threw: ") + e.what());
    } catch (...) {
      report_exception("timer threw an exception that is not a std::exception");
    }
    add_stats(static_cast<double>(Clock::steady_ns() - t0) * 1e-9);
    if (fired) ++*fired;
  }
  return due.empty() ? wait : 0;
}

void Executor::add_lockstep_source(SubscriptionBase* s) {
  std::lock_guard lk(round_m_);
  sources_.push_back(s);
}

void Executor::remove_lockstep_source(SubscriptionBase* s) {
  std::lock_guard lk(round_m_);
  std::erase(sources_, s);
}

bool Executor::request_round(int64_t tag, std::function<void(const RoundResult&)> done) {
  if (!running_) return false;
  {
    std::lock_guard lk(round_m_);
    round_pending_ = true;
    round_tag_ = tag;
    round_done_ = std::move(done);
  }
  wake();
  return true;
}

bool Executor::round_work_due(int64_t tag) {
  {
    std::lock_guard lk(round_m_);
    for (auto* s : sources_)
      if (s->lockstep_may_have(tag)) return true;
  }
  const int64_t now = clock_.now_ns();
  std::lock_guard lk(timers_m_);
  for (auto& t : timers_)
    if (t->sim_time_ && !t->cancelled() && now >= t->next_ns_) return true;
  return false;
}

// One lockstep round: the samples written before it (tag below the round's), by tag, then
// by subscription (creation order), then by arrival; then the sim-time timers due. The
// order depends only on what was written, never on when it arrived.
void Executor::run_round() {
  std::vector<SubscriptionBase*> sources;
  int64_t tag;
  std::function<void(const RoundResult&)> done;
  {
    std::lock_guard lk(round_m_);
    if (!round_pending_) return;
    round_pending_ = false;
    tag = round_tag_;
    done = std::move(round_done_);
    sources = sources_;
  }
  struct Item {
    int64_t tag;
    std::size_t source;
    uint64_t seq;
    SubscriptionBase* sub;
    std::shared_ptr<const void> sample;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < sources.size(); ++i)
    sources[i]->lockstep_collect(tag, [&](int64_t t, uint64_t seq, std::shared_ptr<const void> s) {
      items.push_back({t, i, seq, sources[i], std::move(s)});
    });
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return std::tie(a.tag, a.source, a.seq) < std::tie(b.tag, b.source, b.seq);
  });
  RoundResult r;
  for (auto& it : items) it.sub->run_sample(it.sample);
  r.samples = items.size();
  fire_timers(Which::Sim, &r.timers);
  if (done) done(r);
}

void Executor::spin_once(double timeout_s) {
  if (lockstep_) run_round();
  int64_t wait = fire_timers(lockstep_ ? Which::Wall : Which::All);
  wait = std::min<int64_t>(wait, static_cast<int64_t>(timeout_s * 1e9));
  dds_attach_t xs[64];
  dds_return_t n = dds_waitset_wait(waitset_, xs, 64, wait);
  if (n <= 0) return;
  bool woke = false;
  for (int i = 0; i < std::min<int>(n, 64); ++i) {
    if (xs[i] == 0) {
      woke = true;
      continue;
    }
    // Subscriptions catch per sample (naming their topic); this guards everything else.
    try {
      reinterpret_cast<Waitable*>(xs[i])->execute();
    } catch (const std::exception& e) {
      report_exception(std::string("callback threw: ") + e.what());
    } catch (...) {
      report_exception("callback threw an exception that is not a std::exception");
    }
  }
  if (woke) {
    bool b;
    dds_take_guardcondition(wake_, &b);
  }
  if (lockstep_) run_round();
}

void Executor::spin() {
  running_ = true;
  while (!stop_) spin_once(0.5);
  running_ = false;
}

void Executor::start_thread() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { spin(); });
}

void Executor::stop() {
  stop_ = true;
  wake();
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

}  // namespace dockline
