#include "dockline/core/lockstep.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <climits>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "dockline/core/executor.hpp"
#include "dockline/core/log.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/core/runtime_topics.hpp"

namespace dockline::lockstep {

namespace m = topics::m;

namespace {

std::string fmt_seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

// Process-wide state; never destroyed (executors and writers may outlive statics).
struct State {
  std::mutex reg_m;
  std::vector<Executor*> executors;
  std::atomic<uint64_t> written_count{0};
  std::atomic<int64_t> tag{-1};
  std::mutex hold_m;
  std::condition_variable hold_cv;
  int holds = 0;
  std::mutex handled_m;
  std::condition_variable handled_cv;
  int64_t handled_through = -1;
  std::atomic<bool> wait_ready{false}, ready{false};
};
State& st() {
  static State* s = new State;
  return *s;
}


// One per process in lockstep: answers the world's probes.
class Agent {
 public:
  Agent()
      : clock_(Runtime::get().clock()),
        exec_("lockstep", clock_, true),
        reports_(topics::kLockstepReport.name, topics::kLockstepReport.qos),
        probes_(topics::kLockstepProbe.name, topics::kLockstepProbe.qos, exec_,
                [this](const MsgPtr<m::LockstepProbe>& p) { on_probe(*p); }) {
    exec_.start_thread();
  }
  ~Agent() { exec_.stop(); }

 private:
  void on_probe(const m::LockstepProbe& p) {
    // A new world (a restart, or a leftover one's last probes) starts its own sequence.
    if (p.world != world_) world_ = p.world, last_seq_ = 0;
    if (p.seq <= last_seq_) return;
    if (p.round == 0 && st().wait_ready && !st().ready) return;  // components not built yet
    last_seq_ = p.seq;
    const int64_t t0 = Clock::steady_ns();
    auto r = make_msg<m::LockstepReport>();
    set_string(r->process, Runtime::get().process_name());
    r->pid = Runtime::get().pid();
    r->world = p.world;
    r->seq = p.seq;
    r->time_ns = p.time_ns;
    r->round = p.round;
    if (p.round > 0) run_round(p, *r);
    else r->samples = matched_endpoints();  // roll call: discovery's progress
    r->busy_s = static_cast<double>(Clock::steady_ns() - t0) * 1e-9;
    reports_.publish(std::move(r));
  }

  // Matched remote endpoints of all this process's readers and writers: the world waits
  // for the sum over the loop to settle before its first step.
  static uint64_t matched_endpoints() {
    uint64_t n = 0;
    std::vector<dds_entity_t> level{Runtime::get().participant()};
    for (int depth = 0; depth < 2; ++depth) {
      std::vector<dds_entity_t> next;
      for (auto e : level) {
        dds_entity_t kids[512];
        const dds_return_t k = dds_get_children(e, kids, 512);
        for (int i = 0; i < std::min<int>(k, 512); ++i) {
          dds_publication_matched_status_t pm{};
          dds_subscription_matched_status_t sm{};
          if (dds_get_publication_matched_status(kids[i], &pm) == DDS_RETCODE_OK) n += pm.current_count;
          else if (dds_get_subscription_matched_status(kids[i], &sm) == DDS_RETCODE_OK) n += sm.current_count;
          else next.push_back(kids[i]);
        }
      }
      level = std::move(next);
    }
    return n;
  }

  void run_round(const m::LockstepProbe& p, m::LockstepReport& r) {
    auto& s = st();
    clock_.set_sim_time(p.time_ns);
    const uint64_t written0 = s.written_count.load();
    s.tag = p.time_ns + static_cast<int64_t>(p.round);
    {
      // Held for the round: an executor is not destroyed while it runs one.
      std::unique_lock reg(s.reg_m);
      struct Wait {
        std::mutex m;
        std::condition_variable cv;
        std::size_t left = 0;
        RoundResult sum;
      };
      auto w = std::make_shared<Wait>();
      std::vector<Executor*> asked;
      for (auto* e : s.executors) {
        // Most executors have nothing in most rounds: waking them costs more than asking.
        if (!e->round_work_due(s.tag.load())) continue;
        {
          std::lock_guard lk(w->m);
          ++w->left;
        }
        const bool ok = e->request_round(s.tag.load(), [w](const RoundResult& rr) {
          std::lock_guard lk(w->m);
          w->sum.samples += rr.samples, w->sum.timers += rr.timers;
          --w->left;
          w->cv.notify_all();
        });
        if (ok) {
          asked.push_back(e);
        } else {
          std::lock_guard lk(w->m);
          --w->left;
        }
      }
      std::unique_lock lk(w->m);
      while (w->left > 0) {
        w->cv.wait_for(lk, std::chrono::milliseconds(50));
        // An executor that stopped spinning will not run its round.
        std::size_t spinning = 0;
        for (auto* e : asked) spinning += e->running();
        if (spinning == 0) break;
      }
      r.samples = w->sum.samples;
      r.timers = w->sum.timers;
    }
    if (p.round == 1) {
      std::lock_guard lk(s.handled_m);
      s.handled_through = std::max(s.handled_through, p.time_ns);
      s.handled_cv.notify_all();
    }
    {
      std::unique_lock lk(s.hold_m);
      s.hold_cv.wait(lk, [&] { return s.holds == 0; });
    }
    // What a process wrote in a round is on its way before the process answers: dds_write
    // sends at once (no write batching), over loopback in order, to each peer's one unicast
    // data socket, whose receive thread delivers in arrival order. So a sample written in
    // round r is in its readers' caches before the world's probe for round r+1 (which it sends
    // only after this answer) is. Waiting for acknowledgements instead (dds_wait_for_acks)
    // costs a writer heartbeat per round (~30 ms here) and is not needed on loopback; a
    // retransmission after a lost packet would make that sample one round late.
    s.tag = -1;
    r.written = s.written_count.load() - written0;
    r.worked = r.samples > 0 || r.timers > 0 || r.written > 0;
  }

  Clock& clock_;
  Executor exec_;
  Publisher<m::LockstepReport> reports_;
  Subscription<m::LockstepProbe> probes_;
  uint64_t last_seq_ = 0, world_ = 0;
};

std::mutex g_agent_m;
std::unique_ptr<Agent> g_agent;

}  // namespace

bool requested() {
  static const bool on = [] {
    const char* v = std::getenv("DOCKLINE_LOCKSTEP");
    return v && (std::strcmp(v, "1") == 0 || std::strcmp(v, "true") == 0);
  }();
  return on;
}

bool enabled() {
  return requested() && Runtime::initialised() && Runtime::get().clock().source() == ClockSource::Sim;
}

namespace {
thread_local bool t_untagged = false;
}

Untagged::Untagged() : before_(t_untagged) { t_untagged = true; }
Untagged::~Untagged() { t_untagged = before_; }

int64_t write_tag() { return t_untagged ? -1 : st().tag.load(std::memory_order_relaxed); }

Hold::Hold(std::string /*what*/) {
  if (!enabled()) return;
  auto& s = st();
  std::lock_guard lk(s.hold_m);
  ++s.holds;
  active_ = true;
}

Hold& Hold::operator=(Hold&& o) noexcept {
  if (this != &o) {
    release();
    active_ = o.active_;
    o.active_ = false;
  }
  return *this;
}

void Hold::release() {
  if (!active_) return;
  active_ = false;
  auto& s = st();
  std::lock_guard lk(s.hold_m);
  --s.holds;
  s.hold_cv.notify_all();
}

bool wait_step_handled(int64_t t_ns, double timeout_s) {
  if (!enabled()) return true;
  auto& s = st();
  std::unique_lock lk(s.handled_m);
  return s.handled_cv.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return s.handled_through >= t_ns; });
}

namespace detail {

void register_executor(Executor* e) {
  auto& s = st();
  std::lock_guard lk(s.reg_m);
  s.executors.push_back(e);
}

void unregister_executor(Executor* e) {
  auto& s = st();
  std::lock_guard lk(s.reg_m);
  std::erase(s.executors, e);
}

void note_written() { st().written_count++; }

void set_ready() { st().ready = true; }
void require_ready_call() { st().wait_ready = true; }

void start_agent() {
  std::lock_guard lk(g_agent_m);
  if (!g_agent) g_agent = std::make_unique<Agent>();
}

void stop_agent() {
  std::lock_guard lk(g_agent_m);
  g_agent.reset();
}

}  // namespace detail

// ---- the world's side ----------------------------------------------------------

struct Master::Impl {
  explicit Impl(Options opt)
      : o(std::move(opt)),
        exec("lockstep_master", Runtime::get().clock(), true),
        probes(topics::kLockstepProbe.name, topics::kLockstepProbe.qos),
        reports(topics::kLockstepReport.name, topics::kLockstepReport.qos, exec,
                [this](const MsgPtr<m::LockstepReport>& r) { on_report(*r); }) {
    if (!o.on_problem) o.on_problem = [](const std::string& l) { get_logger("lockstep")->warn("{}", l); };
    exec.start_thread();
  }
  ~Impl() { exec.stop(); }

  void on_report(const m::LockstepReport& r) {
    if (r.world != world) return;  // another world's process
    std::string name(get_string(r.process));
    std::string back;
    {
      std::lock_guard lk(mu);
      if (r.seq == seq) answered[name] = {r.written > 0, r.pid};
      busy[name] += r.busy_s;
      if (missing.erase(name)) back = name;
      if (roll_calling) seen.insert(name);  // an answer to any roll-call probe counts
      if (r.round == 0) matched[name] = r.samples;
    }
    if (!back.empty()) o.on_problem("lockstep: " + back + " (pid " + std::to_string(r.pid) + ") answers again");
    cv.notify_all();
  }

  // Probes (seq, t, round) and waits for the expected processes; the names of those that
  // did not answer within `limit_s`.
  std::vector<std::string> probe(int64_t t, uint32_t round, double limit_s, bool& worked) {
    auto p = make_msg<m::LockstepProbe>();
    {
      std::lock_guard lk(mu);
      p->seq = ++seq;
      answered.clear();
    }
    p->world = world;
    p->time_ns = t;
    p->round = round;
    probes.publish(p);
    const int64_t t0 = Clock::steady_ns();
    std::unique_lock lk(mu);
    auto waiting = [&] {
      std::vector<std::string> w;
      for (auto& n : expected())
        if (!answered.count(n) && !missing.count(n)) w.push_back(n);
      return w;
    };
    // The same probe again every second while someone is missing: a process that was
    // respawned after it was sent never saw it (agents ignore a probe they have answered).
    for (double waited = 0; waited < limit_s;) {
      const double slice = std::min(1.0, limit_s - waited);
      if (cv.wait_for(lk, std::chrono::duration<double>(slice), [&] { return stop || waiting().empty(); })) break;
      waited = static_cast<double>(Clock::steady_ns() - t0) * 1e-9;
      if (waited < limit_s) {
        lk.unlock();
        probes.publish(p);
        lk.lock();
      }
    }
    stats.wait_s += static_cast<double>(Clock::steady_ns() - t0) * 1e-9;
    worked = false;
    for (auto& [n, a] : answered) worked |= a.wrote;
    return stop ? std::vector<std::string>{} : waiting();
  }
  std::vector<std::string> expected() const { return o.processes.empty() ? std::vector<std::string>(seen.begin(), seen.end()) : o.processes; }

  struct Answer {
    bool wrote;  // samples written in the round: only they can cause work in the next one
    int pid;
  };
  Options o;
  Executor exec;
  Publisher<m::LockstepProbe> probes;
  Subscription<m::LockstepReport> reports;
  mutable std::mutex mu;
  std::condition_variable cv;
  uint64_t seq = 0;
  const uint64_t world = std::random_device{}() * 0x100000001ULL ^ static_cast<uint64_t>(Clock::steady_ns());
  std::map<std::string, Answer> answered;
  std::map<std::string, double> busy;
  std::map<std::string, uint64_t> matched;  // roll call: each process's matched endpoints
  std::set<std::string> missing, seen;
  bool roll_calling = false, stop = false;
  Stats stats;
};

Master::Master(Options o) : impl_(std::make_unique<Impl>(std::move(o))) {}
Master::~Master() = default;

void Master::roll_call() {
  auto& I = *impl_;
  {
    std::lock_guard lk(I.mu);
    I.roll_calling = true;
  }
  const int64_t t0 = Clock::steady_ns();
  std::vector<std::string> absent;
  for (;;) {
    bool worked;
    // Without a list: whoever answers within two seconds takes part. With one: each must
    // have answered some probe of the roll call (a busy machine answers late).
    I.probe(0, 0, 0.25, worked);
    const double waited = static_cast<double>(Clock::steady_ns() - t0) * 1e-9;
    {
      std::lock_guard lk(I.mu);
      absent.clear();
      for (auto& n : I.o.processes)
        if (!I.seen.count(n)) absent.push_back(n);
      if (I.stop) break;
    }
    if (I.o.processes.empty() ? waited > 2.0 : absent.empty()) break;
    if (waited > I.o.roll_call_s) break;
  }
  // Every process is up; its readers and writers may not all be matched yet (SEDP).
  // A sample written before its reader matched would be lost, in one run and not in the
  // next: wait until the loop's matched endpoints have not changed for settle_s (at least
  // that long; at most 30 s more).
  {
    const int64_t s0 = Clock::steady_ns();
    uint64_t last = UINT64_MAX;
    int64_t stable_since = Clock::steady_ns();
    while (I.o.settle_s > 0) {
      bool worked;
      I.probe(0, 0, 0.25, worked);
      uint64_t total = 0;
      {
        std::lock_guard lk(I.mu);
        if (I.stop) break;
        for (auto& [n, c] : I.matched) total += c;
      }
      const int64_t now = Clock::steady_ns();
      if (total != last) last = total, stable_since = now;
      if (static_cast<double>(now - stable_since) * 1e-9 >= I.o.settle_s) break;
      if (static_cast<double>(now - s0) * 1e-9 > I.o.settle_s + 30) {
        I.o.on_problem("lockstep: DDS discovery still changing after " + fmt_seconds(I.o.settle_s + 30) + "; starting anyway");
        break;
      }
    }
  }
  std::lock_guard lk(I.mu);
  I.roll_calling = false;
  for (auto& n : absent) I.missing.insert(n);
  if (!absent.empty()) {
    std::string names;
    for (auto& n : absent) names += (names.empty() ? "" : ", ") + n;
    I.o.on_problem("lockstep: no answer from " + names + " within " + fmt_seconds(I.o.roll_call_s) +
                   " of the start; the world goes on without them until they answer");
  }
}

void Master::begin_writes(int64_t t_ns) { st().tag = t_ns; }

void Master::end_writes() { st().tag = -1; }  // sent already: see Agent::run_round

int Master::run_step(int64_t t_ns) {
  auto& I = *impl_;
  constexpr uint32_t kMaxRounds = 200;
  uint32_t r = 1;
  for (; r <= kMaxRounds; ++r) {
    bool worked = false;
    auto late = I.probe(t_ns, r, I.o.deadline_s, worked);
    {
      std::lock_guard lk(I.mu);
      ++I.stats.rounds;
      if (I.stop) return static_cast<int>(r);
      for (auto& n : late) I.missing.insert(n);
    }
    if (!late.empty()) {
      std::string names;
      for (auto& n : late) names += (names.empty() ? "" : ", ") + n;
      I.o.on_problem("lockstep: no answer from " + names + " for round " + std::to_string(r) + " of the step at " +
                     fmt_seconds(static_cast<double>(t_ns) * 1e-9) + " within " + fmt_seconds(I.o.deadline_s) +
                     " (hung or dead); the world goes on without it until it answers");
    }
    if (!worked) break;
  }
  if (r > kMaxRounds)
    I.o.on_problem("lockstep: the step at " + fmt_seconds(static_cast<double>(t_ns) * 1e-9) + " still had work after " +
                   std::to_string(kMaxRounds) + " rounds (components answering each other without end?)");
  std::lock_guard lk(I.mu);
  ++I.stats.steps;
  return static_cast<int>(std::min(r, kMaxRounds));
}

void Master::stop() {
  {
    std::lock_guard lk(impl_->mu);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
}

Master::Stats Master::stats() const {
  std::lock_guard lk(impl_->mu);
  Stats s = impl_->stats;
  for (auto& [n, b] : impl_->busy) s.busy_s.emplace_back(n, b);
  return s;
}

std::vector<std::string> Master::missing() const {
  std::lock_guard lk(impl_->mu);
  return {impl_->missing.begin(), impl_->missing.end()};
}

}  // namespace dockline::lockstep
