#include "dockline/bringup/runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include "dockline/bringup/spawn.hpp"
#include "dockline/core/graph.hpp"
#include "dockline/core/log.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/reflect.hpp"
#include "dockline/topics.hpp"

extern char** environ;

namespace dockline::bringup {

namespace {

int g_sigpipe[2] = {-1, -1};
void on_signal(int sig) {
  char c = static_cast<char>(sig);
  [[maybe_unused]] auto r = write(g_sigpipe[1], &c, 1);
}

double now_s() { return static_cast<double>(Clock::steady_ns()) * 1e-9; }

struct Proc {
  const ProcessSpec* spec = nullptr;
  enum class State { Waiting, Running, Backoff, Exited, Failed } state = State::Waiting;
  pid_t pid = -1;
  int out_fd = -1, err_fd = -1;
  std::string out_buf, err_buf;
  double started_at = 0, waiting_since = 0, restart_at = 0;
  int restarts = 0;
  double backoff = 0;
  bool ready = false;       // its readiness condition holds for the current pid
  bool killed = false;      // SIGKILLed at shutdown
  int exit_code = 0;
  std::string spec_file;
};

// Readiness seen over DDS: heartbeats of components and first samples on topics.
class Watcher {
 public:
  Watcher() : exec_("launch", Runtime::get().clock()) {
    hb_ = std::make_unique<Subscription<topics::m::Heartbeat>>(
        topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec_, [this](const MsgPtr<topics::m::Heartbeat>& h) {
          std::lock_guard lk(m_);
          active_[std::string(get_string(h->node))] = {h->pid, h->state};
        });
    exec_.start_thread();
  }
  ~Watcher() {
    exec_.stop();
    topic_subs_.clear();
  }
  bool active(const std::string& fqn, int pid) {
    std::lock_guard lk(m_);
    auto it = active_.find(fqn);
    return it != active_.end() && it->second.first == pid &&
           it->second.second == dockline_msgs_msg_dds__Heartbeat__STATE_ACTIVE;
  }
  // Starts watching a topic (once its type is discovered); true once a sample arrived.
  bool topic_seen(const std::string& topic) {
    {
      std::lock_guard lk(m_);
      if (seen_.count(topic)) return true;
      if (watching_.count(topic)) return false;
    }
    graph_.refresh();
    auto w = graph_.writers_of(topic);
    if (w.empty()) return false;
    const auto* t = reflect::find_type(w.front().type);
    if (!t) {
      // Not one of ours: a matched writer is all we can tell.
      std::lock_guard lk(m_);
      seen_.insert(topic);
      return true;
    }
    auto sub = std::make_unique<GenericSubscription>(topic, t->desc, reader_qos_for(w.front()), exec_,
                                                     [this, topic](const std::shared_ptr<const void>&) {
                                                       std::lock_guard lk(m_);
                                                       seen_.insert(topic);
                                                     });
    std::lock_guard lk(m_);
    watching_.insert(topic);
    topic_subs_.push_back(std::move(sub));
    return false;
  }

 private:
  Executor exec_;
  Graph graph_;
  std::mutex m_;
  std::map<std::string, std::pair<int, uint8_t>> active_;
  std::set<std::string> seen_, watching_;
  std::unique_ptr<Subscription<topics::m::Heartbeat>> hb_;
  std::vector<std::unique_ptr<GenericSubscription>> topic_subs_;
};

class Runner {
 public:
  Runner(const LaunchPlan& plan, const RunOptions& opts) : plan_(plan), opts_(opts) {
    for (auto& p : plan.processes) procs_.push_back(Proc{&p});
    char tmpl[] = "/tmp/dockline-launch-XXXXXX";
    if (!mkdtemp(tmpl)) throw Error(std::string("cannot create a temporary folder: ") + std::strerror(errno));
    tmpdir_ = tmpl;
  }
  ~Runner() {
    std::error_code ec;
    std::filesystem::remove_all(tmpdir_, ec);
  }
  int run();

 private:
  void say(const std::string& s) { std::fprintf(stdout, "[launch] %s\n", s.c_str()), std::fflush(stdout); }
  Proc* find(const std::string& name) {
    for (auto& p : procs_)
      if (p.spec->name == name) return &p;
    return nullptr;
  }
  bool is_ready(Proc& p, const Readiness& r);
  bool deps_ready(Proc& p, std::string* waiting_for, bool* timed_out);
  void start(Proc& p);
  void reap();
  void pump(Proc& p, int fd, std::string& buf, FILE* to, bool eof);
  void on_exit(Proc& p, int status);
  void shutdown();
  bool any_running() const {
    for (auto& p : procs_)
      if (p.state == Proc::State::Running) return true;
    return false;
  }

  const LaunchPlan& plan_;
  RunOptions opts_;
  std::vector<Proc> procs_;
  std::string tmpdir_;
  std::unique_ptr<Watcher> watcher_;
  bool stopping_ = false;
  bool failed_ = false;
};

bool Runner::is_ready(Proc& p, const Readiness& r) {
  if (p.state != Proc::State::Running) return false;
  switch (r.kind) {
    case Readiness::Kind::Started: return true;
    case Readiness::Kind::Active:
      for (auto& c : p.spec->components)
        if (!watcher_->active(node_fqn(c.ns, c.name), p.pid)) return false;
      return true;
    case Readiness::Kind::Topic: return watcher_->topic_seen(r.topic);
  }
  return false;
}

bool Runner::deps_ready(Proc& p, std::string* waiting_for, bool* timed_out) {
  *timed_out = false;
  for (auto& d : p.spec->depends_on) {
    Proc* q = find(d.process);
    const Readiness& r = d.ready ? *d.ready : q->spec->ready;
    if (!is_ready(*q, r)) {
      *waiting_for = d.process;
      if (now_s() - p.waiting_since > d.timeout_s) *timed_out = true;
      return false;
    }
  }
  return true;
}

void Runner::start(Proc& p) {
  const ProcessSpec& s = *p.spec;
  std::vector<std::string> argv = s.cmd;
  if (s.kind == ProcessSpec::Kind::Container) {
    p.spec_file = tmpdir_ + "/" + s.name + ".yaml";
    std::ofstream(p.spec_file) << container_spec_yaml(s);
    argv = {opts_.dockline_exe, "container", "--spec", p.spec_file};
  }
  // Environment: ours, then the launch file's env actions, then the process's own.
  std::map<std::string, std::string> env;
  for (char** e = environ; *e; ++e) {
    std::string kv(*e);
    auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (auto& [k, v] : plan_.env) env[k] = v;
  for (auto& [k, v] : s.env) env[k] = v;
  if (s.domain_id) env["ROS_DOMAIN_ID"] = std::to_string(*s.domain_id);
  // `dockline` itself is on the PATH of every process it starts.
  std::string bindir = std::filesystem::path(opts_.dockline_exe).parent_path().string();
  env["PATH"] = bindir + (env.count("PATH") ? ":" + env["PATH"] : "");
  SpawnOptions so;
  so.argv = std::move(argv);
  so.env.emplace();
  for (auto& [k, v] : env) so.env->push_back(k + "=" + v);
  so.out = so.err = Stream::Pipe;
  so.own_process_group = true;
  // If the launcher itself dies (even by SIGKILL), its processes must not live on as orphans.
  so.die_with_parent = true;
  so.default_signals = true;
  const Child c = spawn(so);
  fcntl(c.out_fd, F_SETFL, O_NONBLOCK);
  fcntl(c.err_fd, F_SETFL, O_NONBLOCK);
  p.pid = c.pid;
  p.out_fd = c.out_fd;
  p.err_fd = c.err_fd;
  p.state = Proc::State::Running;
  p.started_at = now_s();
  say("started " + s.name + " (pid " + std::to_string(c.pid) + ")");
}

void Runner::pump(Proc& p, int fd, std::string& buf, FILE* to, bool eof) {
  char tmp[4096];
  while (true) {
    ssize_t n = read(fd, tmp, sizeof tmp);
    if (n <= 0) break;
    buf.append(tmp, static_cast<std::size_t>(n));
  }
  std::size_t pos;
  while ((pos = buf.find('\n')) != std::string::npos) {
    std::fprintf(to, "[%s] %s\n", p.spec->name.c_str(), buf.substr(0, pos).c_str());
    buf.erase(0, pos + 1);
  }
  if (eof && !buf.empty()) {
    std::fprintf(to, "[%s] %s\n", p.spec->name.c_str(), buf.c_str());
    buf.clear();
  }
  std::fflush(to);
}

void Runner::on_exit(Proc& p, int status) {
  if (p.out_fd >= 0) pump(p, p.out_fd, p.out_buf, stdout, true), close(p.out_fd), p.out_fd = -1;
  if (p.err_fd >= 0) pump(p, p.err_fd, p.err_buf, stderr, true), close(p.err_fd), p.err_fd = -1;
  std::string how;
  bool ok;
  if (WIFEXITED(status)) {
    p.exit_code = WEXITSTATUS(status);
    how = "exited with code " + std::to_string(p.exit_code);
    ok = p.exit_code == 0;
  } else {
    int sig = WTERMSIG(status);
    how = std::string("killed by signal ") + strsignal(sig);
    p.exit_code = 128 + sig;
    // Stopped by us with SIGINT at shutdown: a clean end.
    ok = stopping_ && !p.killed && (sig == SIGINT || sig == SIGTERM);
  }
  p.pid = -1;
  p.ready = false;
  if (stopping_) {
    p.state = ok && !p.killed ? Proc::State::Exited : Proc::State::Failed;
    if (!ok || p.killed) failed_ = true;
    say(p.spec->name + " " + how + (p.killed ? " (did not stop within its shutdown timeout)" : ""));
    return;
  }
  say(p.spec->name + " " + how);
  const ProcessSpec& s = *p.spec;
  if (s.respawn && (s.respawn_max < 0 || p.restarts < s.respawn_max)) {
    // Exponential back-off for processes that die soon after starting.
    double ran = now_s() - p.started_at;
    p.backoff = (ran > 30.0 || p.backoff == 0) ? s.respawn_delay_s : std::min(p.backoff * 2, s.respawn_max_delay_s);
    p.restart_at = now_s() + p.backoff;
    p.state = Proc::State::Backoff;
    ++p.restarts;
    say("respawning " + s.name + " in " + std::to_string(p.backoff).substr(0, 4) + " s (restart " +
        std::to_string(p.restarts) + (s.respawn_max >= 0 ? " of " + std::to_string(s.respawn_max) : "") + ")");
    return;
  }
  p.state = ok ? Proc::State::Exited : Proc::State::Failed;
  if (!ok) failed_ = true;
  if (s.respawn) say(s.name + ": no restarts left");
  if (s.required) {
    say(s.name + " is required: shutting down");
    shutdown();
  }
}

void Runner::reap() {
  int status;
  pid_t pid;
  while ((pid = waitpid(-1, &status, WNOHANG)) > 0)
    for (auto& p : procs_)
      if (p.pid == pid) on_exit(p, status);
}

void Runner::shutdown() {
  if (stopping_) return;
  stopping_ = true;
  say("shutting down");
  for (auto& p : procs_) {
    if (p.state == Proc::State::Running) kill(-p.pid, SIGINT);
    else if (p.state == Proc::State::Waiting || p.state == Proc::State::Backoff) p.state = Proc::State::Exited;
  }
}

int Runner::run() {
  if (pipe(g_sigpipe) != 0) throw Error("pipe failed");
  fcntl(g_sigpipe[0], F_SETFL, O_NONBLOCK);
  fcntl(g_sigpipe[1], F_SETFL, O_NONBLOCK);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGCHLD, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  watcher_ = std::make_unique<Watcher>();
  double t0 = now_s();
  for (auto& p : procs_) p.waiting_since = t0;
  double kill_at = 0;
  while (true) {
    // Start what may start.
    if (!stopping_) {
      for (auto& p : procs_) {
        if (p.state == Proc::State::Backoff && now_s() >= p.restart_at) {
          p.state = Proc::State::Waiting;
          p.waiting_since = now_s();
        }
        if (p.state != Proc::State::Waiting) continue;
        std::string dep;
        bool timed_out;
        if (deps_ready(p, &dep, &timed_out)) start(p);
        else if (timed_out) {
          say(p.spec->name + ": dependency '" + dep + "' not ready within its timeout; giving up");
          p.state = Proc::State::Failed;
          failed_ = true;
          shutdown();
          break;
        }
      }
    }
    if (stopping_) {
      if (!any_running()) break;
      double limit = 0;
      for (auto& p : procs_)
        if (p.state == Proc::State::Running) limit = std::max(limit, p.spec->shutdown_timeout_s);
      if (kill_at == 0) kill_at = now_s() + limit;
      if (now_s() > kill_at) {
        for (auto& p : procs_)
          if (p.state == Proc::State::Running && !p.killed) {
            say(p.spec->name + " did not stop within " + std::to_string(p.spec->shutdown_timeout_s).substr(0, 4) +
                " s: SIGKILL");
            p.killed = true;
            kill(-p.pid, SIGKILL);
          }
      }
    } else {
      bool all_done = true;
      for (auto& p : procs_)
        if (p.state != Proc::State::Exited && p.state != Proc::State::Failed) all_done = false;
      if (all_done) break;
    }
    // Wait for output, signals or the next tick.
    std::vector<pollfd> fds{{g_sigpipe[0], POLLIN, 0}};
    std::vector<std::pair<Proc*, int>> owners{{nullptr, 0}};
    for (auto& p : procs_) {
      if (p.out_fd >= 0) fds.push_back({p.out_fd, POLLIN, 0}), owners.push_back({&p, 1});
      if (p.err_fd >= 0) fds.push_back({p.err_fd, POLLIN, 0}), owners.push_back({&p, 2});
    }
    poll(fds.data(), fds.size(), 50);
    if (fds[0].revents & POLLIN) {
      char c;
      while (read(g_sigpipe[0], &c, 1) == 1) {
        if (c == SIGINT || c == SIGTERM) {
          if (stopping_) {
            say("second signal: SIGKILL to everything");
            kill_at = now_s();
          }
          shutdown();
        }
      }
    }
    for (std::size_t i = 1; i < fds.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP))) continue;
      Proc& p = *owners[i].first;
      if (owners[i].second == 1 && p.out_fd >= 0) pump(p, p.out_fd, p.out_buf, stdout, false);
      if (owners[i].second == 2 && p.err_fd >= 0) pump(p, p.err_fd, p.err_buf, stderr, false);
    }
    reap();
  }
  watcher_.reset();
  for (auto& p : procs_)
    if (p.state == Proc::State::Failed) failed_ = true;
  say(failed_ ? "done, with failures" : "done");
  return failed_ ? 1 : 0;
}

}  // namespace

int run_launch(const LaunchPlan& plan, const RunOptions& opts) {
  Runner r(plan, opts);
  return r.run();
}

}  // namespace dockline::bringup
