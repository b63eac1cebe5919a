#include "dockline/core/component.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "dockline/base/error.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/core/log.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/core/runtime_topics.hpp"

namespace dockline {

const char* node_state_name(NodeState s) {
  switch (s) {
    case NodeState::Configuring: return "configuring";
    case NodeState::Active: return "active";
    case NodeState::Error: return "error";
    case NodeState::Finished: return "finished";
  }
  return "?";
}

std::string node_fqn(std::string_view ns, std::string_view name) {
  while (!ns.empty() && ns.front() == '/') ns.remove_prefix(1);
  while (!ns.empty() && ns.back() == '/') ns.remove_suffix(1);
  return ns.empty() ? "/" + std::string(name) : "/" + std::string(ns) + "/" + std::string(name);
}

// ---- heartbeats -----------------------------------------------------------------

namespace {
// Every component's 1 Hz heartbeat goes out from one thread of the process's own, not from
// the component's executor: a component stuck in a callback or flooded with samples still
// reports on time, and says so (busy_s, backlog), so a watchdog can tell busy from dead.
// (On the executor, the heartbeat of a camera detector that never caught up went 50 s stale.)
class HeartbeatService {
 public:
  static HeartbeatService& get() {
    static auto* s = new HeartbeatService;  // never destroyed: contexts may outlive statics
    return *s;
  }
  void add(const void* key, std::function<void()> beat) {
    std::lock_guard lk(m_);
    beats_.emplace_back(key, std::move(beat));
    if (!thread_.joinable()) {
      stop_ = false;
      thread_ = std::thread([this] { run(); });
    }
  }
  // Waits for a beat of `key` that is under way; the thread ends with the last component.
  void remove(const void* key) {
    std::thread done;
    {
      std::lock_guard lk(m_);
      std::erase_if(beats_, [&](const auto& b) { return b.first == key; });
      if (beats_.empty() && thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) {
        stop_ = true;
        cv_.notify_all();
        done = std::move(thread_);
      }
    }
    if (done.joinable()) done.join();
  }

 private:
  void run() {
    lockstep::Untagged untagged;  // health is not part of any lockstep step
    std::unique_lock lk(m_);
    auto next = std::chrono::steady_clock::now();
    while (!stop_) {
      next += std::chrono::seconds(1);
      if (cv_.wait_until(lk, next, [&] { return stop_; })) break;
      const auto now = std::chrono::steady_clock::now();
      if (now > next + std::chrono::seconds(1)) next = now;  // after a stall (SIGSTOP): no burst of beats
      for (auto& b : beats_) {
        try {
          b.second();
        } catch (const std::exception& e) {
          std::fprintf(stderr, "heartbeat failed: %s\n", e.what());
        }
      }
    }
  }
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::pair<const void*, std::function<void()>>> beats_;
  std::thread thread_;
  bool stop_ = false;
};
}  // namespace

// ---- context -------------------------------------------------------------------

struct Context::Internals {
  std::shared_ptr<Publisher<topics::m::Heartbeat>> heartbeat;
  std::shared_ptr<Publisher<topics::m::ParamReply>> reply;
  std::shared_ptr<Publisher<topics::m::ParameterEvent>> events;
  std::unique_ptr<Subscription<topics::m::ParamRequest>> requests;
  std::mutex hb_m;
  // Runtime fault injection (`fault.stall`): the one-shot timer that holds the executor,
  // and the flag that lets it go when the component stops.
  std::shared_ptr<Timer> stall;
  std::atomic<bool> closing{false};
};

namespace {
// Runtime fault injection is refused unless the process was started for it (as PX4's
// `failure` command needs SYS_FAILURE_EN): `dockline mission run --fault stall:...` starts
// the target's process with DOCKLINE_FAULT_INJECTION=1. Nothing else ever sets it.
bool fault_injection_enabled() {
  static const bool on = [] {
    const char* v = std::getenv("DOCKLINE_FAULT_INJECTION");
    return v && std::string_view(v) == "1";
  }();
  return on;
}
}  // namespace

Context::Context(const ComponentConfig& cfg, const ParamSchema& schema)
    : cfg_(cfg), fqn_(node_fqn(cfg.ns, cfg.name)), in_(std::make_unique<Internals>()) {
  if (auto e = check_name(cfg_.name); !e.empty() || cfg_.name.find('/') != std::string::npos)
    throw Error("component name '" + cfg_.name + "': " + (e.empty() ? "must not contain '/'" : e));
  if (!cfg_.ns.empty())
    if (auto e = check_name(cfg_.ns); !e.empty()) throw Error("namespace '" + cfg_.ns + "': " + e);
  params_ = std::make_unique<Params>(schema, cfg_.params, fqn_);
  logger_ = get_logger(fqn_);
  auto& rt = Runtime::get();
  exec_ = std::make_unique<Executor>(fqn_, rt.clock());
  in_->heartbeat = std::make_shared<Publisher<topics::m::Heartbeat>>(topics::kHeartbeat.name, topics::kHeartbeat.qos);
  in_->reply = std::make_shared<Publisher<topics::m::ParamReply>>(topics::kParamReply.name, topics::kParamReply.qos);
  in_->events =
      std::make_shared<Publisher<topics::m::ParameterEvent>>(topics::kParameterEvents.name, topics::kParameterEvents.qos);
  in_->requests = std::make_unique<Subscription<topics::m::ParamRequest>>(
      topics::kParamRequest.name, topics::kParamRequest.qos, *exec_,
      [this](const MsgPtr<topics::m::ParamRequest>& r) { handle_param_request(r.get()); });
  // A callback or timer that threw: this component is in ERROR, the process and its other
  // components go on.
  exec_->on_exception([this](const std::string& what) { change_state(NodeState::Error, what, true); });
  // Health goes out on the wall clock, from the heartbeat thread: it says the process is
  // alive, whatever the sim does and however busy this component's executor is.
  publish_heartbeat();
  HeartbeatService::get().add(this, [this] { publish_heartbeat(); });
}

Context::~Context() {
  HeartbeatService::get().remove(this);
  in_->closing = true;  // a stalled callback ends within 0.1 s
  exec_->stop();
  in_->requests.reset();
  {
    std::lock_guard lk(m_);
    subs_.clear();
  }
}

Clock& Context::clock() { return Runtime::get().clock(); }

std::string Context::resolve(std::string_view topic) const {
  std::string resolved = resolve_name(cfg_.ns, cfg_.name, topic);
  return apply_remaps(cfg_.remaps, cfg_.ns, cfg_.name, topic, resolved);
}

void Context::track(const std::string& topic, std::shared_ptr<EndpointCounters> c, bool pub) {
  std::lock_guard lk(m_);
  (pub ? pub_counters_ : sub_counters_).emplace_back(topic, std::move(c));
}

void Context::set_state(NodeState s, const std::string& reason) { change_state(s, reason, false); }

void Context::change_state(NodeState s, const std::string& reason, bool from_exception) {
  {
    std::lock_guard lk(in_->hb_m);
    if (from_exception && exception_error_) {
      // Already in ERROR from an exception: counted, and the latest text goes out with the
      // next heartbeat, without a log line per sample.
      reason_ = reason;
      return;
    }
    if (from_exception) {
      before_exception_ = state_;
      before_exception_reason_ = reason_;
    }
    exception_error_ = from_exception;
    if (state_ == s && reason_ == reason) return;
    state_ = s;
    reason_ = reason;
  }
  if (s == NodeState::Error) logger_->error("state error: {}", reason);
  else logger_->info("state {}{}{}", node_state_name(s), reason.empty() ? "" : ": ", reason);
  publish_heartbeat();
}

void Context::reject_input(const char* topic, const char* why) {
  count_dropped();
  const uint64_t n = ++rejected_;
  if (n % 100 == 1) logger_->warn("{} sample rejected: {} ({} rejected so far)", topic, why, n);
}

void Context::configuration_failed(const std::string& reason) {
  failed_ = reason;
  set_state(NodeState::Error, reason);
}

void Context::publish_heartbeat() {
  auto& rt = Runtime::get();
  auto m = make_msg<topics::m::Heartbeat>();
  m->header.stamp_ns = Clock::wall_ns();
  set_string(m->header.frame_id, "");
  set_string(m->node, fqn_);
  set_string(m->type, cfg_.type);
  set_string(m->host, rt.host());
  m->pid = rt.pid();
  {
    std::lock_guard lk(in_->hb_m);
    m->state = static_cast<uint8_t>(state_.load());
    set_string(m->reason, reason_);
  }
  const auto st = exec_->stats();
  m->callbacks = st.callbacks;
  m->exceptions = exec_->exceptions();
  m->callback_time_mean_s = st.callbacks ? st.total_s / static_cast<double>(st.callbacks) : 0.0;
  m->callback_time_max_s = st.max_s;
  m->busy_s = exec_->busy_s();
  m->dropped = dropped_extra_;
  std::lock_guard lk(m_);
  auto fill = [](auto& seq, const auto& list, uint64_t& total, uint64_t& dropped) {
    auto* b = seq_resize(seq, list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      set_string(b[i].topic, list[i].first);
      b[i].count = list[i].second->count;
      b[i].dropped = list[i].second->dropped;
      b[i].queued = list[i].second->queued;
      total += b[i].count;
      dropped += b[i].dropped;
    }
  };
  fill(m->subscriptions, sub_counters_, m->received, m->dropped);
  for (const auto& s : seq_view(m->subscriptions)) m->backlog += s.queued;
  fill(m->publications, pub_counters_, m->published, m->dropped);
  in_->heartbeat->publish(std::move(m));
}

void Context::handle_param_request(const void* p) {
  const auto* r = static_cast<const topics::m::ParamRequest*>(p);
  if (get_string(r->node) != fqn_) return;
  auto reply = make_msg<topics::m::ParamReply>();
  reply->request_id = r->request_id;
  set_string(reply->node, fqn_);
  set_string(reply->error, "");
  std::vector<const ParamSpec*> out;
  std::string error;
  const std::string name(get_string(r->name));
  switch (r->op) {
    case dockline_msgs_msg_dds__ParamRequest__OP_LIST:
      for (auto& s : params_->schema().specs()) out.push_back(&s);
      break;
    case dockline_msgs_msg_dds__ParamRequest__OP_GET:
      if (auto* s = params_->schema().find(name)) out.push_back(s);
      else error = "unknown parameter '" + name + "'";
      break;
    case dockline_msgs_msg_dds__ParamRequest__OP_SET: {
      ParamValue old;
      if (name.rfind("fault.", 0) == 0) {
        // Fault injection, not a parameter: `fault.stall` = D [s] keeps this component's
        // executor in one callback for D wall seconds from now (a component stuck in a
        // callback). Its process, its other components and its heartbeats go on; the
        // heartbeat's busy_s shows how long it has been stuck.
        const std::string v(get_string(r->value));
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (!fault_injection_enabled()) {
          error = name + ": fault injection is off in this process (it is started with DOCKLINE_FAULT_INJECTION=1 only by `dockline mission run --fault`)";
        } else if (name != "fault.stall") {
          error = "unknown fault '" + name + "' (fault injection knows fault.stall)";
        } else if (v.empty() || *end || !(d > 0 && d <= 3600)) {
          error = "fault.stall: '" + v + "' is not a duration in s from 0 to 3600";
        } else {
          logger_->warn("fault injection by {}: this component's executor is stuck in one callback for {:.1f} s",
                        get_string(r->client), d);
          auto* in = in_.get();
          auto log = logger_;
          // Made and fired on this executor's own thread: `stall` is set before it fires.
          in->stall = exec_->add_timer(1e-3, [in, d, log] {
            if (in->stall) in->stall->cancel();
            const int64_t until = Clock::steady_ns() + static_cast<int64_t>(d * 1e9);
            while (!in->closing && Clock::steady_ns() < until) std::this_thread::sleep_for(std::chrono::milliseconds(100));
            log->warn("fault injection: the stalled callback ends");
          }, /*wall=*/true);
        }
        if (!error.empty()) logger_->warn("fault injection from {} refused: {}", get_string(r->client), error);
        break;
      }
      if (!failed_.empty()) {
        error = "component " + fqn_ + " is not running (" + failed_ + ")";
      } else if (auto e = params_->set(name, std::string(get_string(r->value)), &old)) {
        error = *e;
      } else if (changed_) {
        // The hook rebuilds from the stored value; if it throws, the change is refused.
        try {
          changed_(name);
        } catch (const std::exception& x) {
          error = name + ": refused by " + fqn_ + ": " + x.what();
        } catch (...) {
          error = name + ": refused by " + fqn_ + ": its on_param_changed hook threw";
        }
        if (!error.empty()) params_->restore(name, old);
      }
      if (!error.empty()) {
        logger_->warn("parameter change from {} refused: {}", get_string(r->client), error);
      } else {
        out.push_back(params_->schema().find(name));
        auto ev = make_msg<topics::m::ParameterEvent>();
        ev->header.stamp_ns = clock().now_ns();
        set_string(ev->header.frame_id, "");
        set_string(ev->node, fqn_);
        set_string(ev->name, name);
        set_string(ev->old_value, to_yaml_text(old));
        set_string(ev->new_value, to_yaml_text(params_->value(name)));
        set_string(ev->client, get_string(r->client));
        logger_->info("parameter {} = {} (was {}, set by {})", name, to_yaml_text(params_->value(name)),
                      to_yaml_text(old), get_string(r->client));
        in_->events->publish(std::move(ev));
        // An accepted change is the way out of an ERROR that an exception caused.
        std::optional<std::pair<NodeState, std::string>> back;
        {
          std::lock_guard lk(in_->hb_m);
          if (exception_error_) back = {before_exception_, before_exception_reason_};
        }
        if (back) change_state(back->first, back->second, false);
      }
      break;
    }
    default:
      error = "unknown operation " + std::to_string(r->op);
  }
  reply->ok = error.empty();
  set_string(reply->error, error);
  auto* b = seq_resize(reply->params, out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const ParamSpec& s = *out[i];
    set_string(b[i].name, s.name);
    b[i].type = static_cast<uint8_t>(s.type);
    set_string(b[i].value, to_yaml_text(params_->value(s.name)));
    set_string(b[i].unit, s.unit);
    set_string(b[i].description, s.description);
    set_string(b[i].min, s.min ? bound_text(s, *s.min) : "");
    set_string(b[i].max, s.max ? bound_text(s, *s.max) : "");
    b[i].read_only = s.read_only;
  }
  in_->reply->publish(std::move(reply));
}

// ---- registry ------------------------------------------------------------------

Registry& Registry::get() {
  static Registry r;
  return r;
}

bool Registry::add(ComponentInfo info) {
  std::lock_guard lk(m_);
  info.library = loading_;
  auto [it, inserted] = infos_.emplace(info.type, info);
  if (!inserted && it->second.library != info.library) {
    // Two libraries claim one type name: keep the first, say so.
    fprintf(stderr, "dockline: component type '%s' from %s is already registered by %s; ignored\n",
            info.type.c_str(), info.library.c_str(), it->second.library.c_str());
  }
  return inserted;
}

const ComponentInfo* Registry::find(std::string_view type) const {
  std::lock_guard lk(m_);
  auto it = infos_.find(type);
  return it == infos_.end() ? nullptr : &it->second;
}

std::vector<const ComponentInfo*> Registry::all() const {
  std::lock_guard lk(m_);
  std::vector<const ComponentInfo*> out;
  for (auto& [k, v] : infos_) out.push_back(&v);
  return out;
}

void Registry::load_library(const std::string& path) {
  std::string canon = std::filesystem::weakly_canonical(path).string();
  {
    std::lock_guard lk(m_);
    if (std::find(loaded_.begin(), loaded_.end(), canon) != loaded_.end()) return;
    loading_ = canon;
  }
  void* h = dlopen(canon.c_str(), RTLD_NOW | RTLD_LOCAL);
  std::lock_guard lk(m_);
  loading_.clear();
  if (!h) throw Error("cannot load component library " + path + ": " + dlerror());
  loaded_.push_back(canon);
}

std::vector<std::string> Registry::plugin_dirs() {
  std::vector<std::string> dirs;
  if (const char* p = std::getenv("DOCKLINE_PLUGIN_PATH")) {
    std::string s(p);
    std::size_t a = 0;
    while (a <= s.size()) {
      auto b = s.find(':', a);
      if (b == std::string::npos) b = s.size();
      if (b > a) dirs.push_back(s.substr(a, b - a));
      a = b + 1;
    }
  }
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) {
    buf[n] = 0;
    dirs.push_back((std::filesystem::path(buf).parent_path().parent_path() / "lib" / "dockline").string());
  }
  return dirs;
}

void Registry::load_plugins() {
  for (auto& d : plugin_dirs()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(d, ec)) continue;
    std::vector<std::string> files;
    for (auto& e : std::filesystem::directory_iterator(d, ec)) {
      auto fn = e.path().filename().string();
      if (fn.starts_with("libdockline_") && fn.ends_with(".so")) files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    for (auto& f : files) load_library(f);
  }
}

// ---- host ----------------------------------------------------------------------

ComponentHost::ComponentHost(const ComponentConfig& cfg) {
  const ComponentInfo* info = Registry::get().find(cfg.type);
  if (!info) {
    std::string known;
    for (auto* i : Registry::get().all()) known += (known.empty() ? "" : ", ") + i->type;
    throw Error("unknown component type '" + cfg.type + "' (known: " + (known.empty() ? "none" : known) + ")");
  }
  ctx_ = std::make_unique<Context>(cfg, info->schema());
  std::string why;
  try {
    comp_ = info->create(*ctx_);
  } catch (const std::exception& e) {
    why = e.what();
  } catch (...) {
    why = "its constructor threw an exception that is not a std::exception";
  }
  if (comp_) return;
  // What the constructor registered (subscriptions, timers, hooks) points into an object that
  // no longer exists: a fresh Context without them reports the failure.
  ctx_.reset();
  ctx_ = std::make_unique<Context>(cfg, info->schema());
  ctx_->configuration_failed("configuration failed: " + why);
}

ComponentHost::~ComponentHost() {
  stop();
  comp_.reset();
  ctx_.reset();
}

void ComponentHost::start() {
  if (!failed() && !ctx_->activation_deferred() && ctx_->state() == NodeState::Configuring)
    ctx_->set_state(NodeState::Active);
  ctx_->executor().start_thread();
}

void ComponentHost::stop() {
  if (!ctx_) return;
  ctx_->executor().stop();
  if (ctx_->state() != NodeState::Finished) ctx_->set_state(NodeState::Finished);
}

}  // namespace dockline
