#pragma once
// Components: one class, one constructor taking a Context, one registration
// macro. The same class runs composed in a container process, alone
// (`dockline run`), or inside a test.
#include <spdlog/logger.h>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "dockline/core/clock.hpp"
#include "dockline/core/error.hpp"
#include "dockline/core/executor.hpp"
#include "dockline/core/names.hpp"
#include "dockline/base/params.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/topic.hpp"

namespace dockline {

enum class NodeState : uint8_t { Configuring = 0, Active = 1, Error = 2, Finished = 3 };
const char* node_state_name(NodeState s);

struct ComponentConfig {
  std::string type;                              // registered type, e.g. "examples::Talker"
  std::string name;                              // node name
  std::string ns;                                // namespace without leading '/' ("" = root)
  std::vector<ParamAssignment> params;           // applied in order (files, then inline)
  std::map<std::string, std::string> remaps;     // topic remaps: from -> to
};

class Component {
 public:
  virtual ~Component() = default;
};

class Context {
 public:
  // Validates the parameters against `schema` (throws Error listing every problem).
  Context(const ComponentConfig& cfg, const ParamSchema& schema);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const std::string& name() const { return cfg_.name; }
  const std::string& ns() const { return cfg_.ns; }
  const std::string& fqn() const { return fqn_; }
  const std::string& type() const { return cfg_.type; }
  spdlog::logger& log() { return *logger_; }
  Params& params() { return *params_; }
  Clock& clock();
  Executor& executor() { return *exec_; }

  // Resolves a declared topic name with this node's namespace and remaps.
  std::string resolve(std::string_view topic) const;

  template <Message T>
  std::shared_ptr<Publisher<T>> publisher(const Topic<T>& t, std::optional<QosSpec> qos = {}) {
    auto p = std::make_shared<Publisher<T>>(resolve(t.name), qos.value_or(t.qos));
    track(p->topic_name(), p->counters_ptr(), true);
    return p;
  }
  template <Message T>
  Subscription<T>& subscribe(const Topic<T>& t, typename Subscription<T>::Callback cb,
                             std::optional<QosSpec> qos = {}) {
    auto s = std::make_unique<Subscription<T>>(resolve(t.name), qos.value_or(t.qos), *exec_, std::move(cb));
    auto& ref = *s;
    track(s->topic_name(), s->counters_ptr(), false);
    std::lock_guard lk(m_);
    subs_.push_back(std::move(s));
    return ref;
  }
  // The same in another namespace (e.g. a simulator feeding /vehicle/... and /dock/...).
  template <Message T>
  std::shared_ptr<Publisher<T>> publisher_at(std::string_view ns, const Topic<T>& t) {
    auto p = std::make_shared<Publisher<T>>(resolve_name(ns, cfg_.name, t.name), t.qos);
    track(p->topic_name(), p->counters_ptr(), true);
    return p;
  }
  template <Message T>
  Subscription<T>& subscribe_at(std::string_view ns, const Topic<T>& t, typename Subscription<T>::Callback cb) {
    auto s = std::make_unique<Subscription<T>>(resolve_name(ns, cfg_.name, t.name), t.qos, *exec_, std::move(cb));
    auto& ref = *s;
    track(s->topic_name(), s->counters_ptr(), false);
    std::lock_guard lk(m_);
    subs_.push_back(std::move(s));
    return ref;
  }
  // A timer on the component's clock (the simulator's in SIL).
  std::shared_ptr<Timer> timer(double period_s, std::function<void()> cb) {
    return exec_->add_timer(period_s, std::move(cb));
  }
  // Called before a runtime parameter change is applied; return an error text (or throw) to refuse it.
  void on_param_change(Params::Validator v) { params_->set_validator(std::move(v)); }
  // Runs after a runtime change has been stored. If it throws, the change is refused: the old
  // value is put back and the client gets the exception's text. So a hook that throws must
  // leave the component as it was (build the new thing, then swap it in).
  void on_param_changed(std::function<void(const std::string& name)> fn) { changed_ = std::move(fn); }

  NodeState state() const { return state_; }
  // A callback or timer that throws puts the component in ERROR with what it threw; it stays
  // there until it sets another state itself or a later runtime parameter change is accepted.
  void set_state(NodeState s, const std::string& reason = "");
  uint64_t exceptions() const { return exec_->exceptions(); }
  // Keeps the component CONFIGURING after construction (it calls set_state(Active) itself).
  void defer_activation() { defer_activation_ = true; }
  bool activation_deferred() const { return defer_activation_; }
  void count_dropped(uint64_t n = 1) { dropped_extra_ += n; }
  // The same from a running total kept elsewhere (a library's loss counter): counts what it
  // grew by since the last call. Call it from one thread.
  void count_dropped_total(uint64_t total) {
    if (total > dropped_total_seen_) count_dropped(total - dropped_total_seen_);
    dropped_total_seen_ = total;
  }
  // An input the component must not act on (a non-finite pose from any writer): counted as
  // dropped, and logged the first time and every 100th after with `why` and the topic.
  void reject_input(const char* topic, const char* why);
  void publish_heartbeat();

 private:
  friend class ComponentHost;
  void track(const std::string& topic, std::shared_ptr<EndpointCounters> c, bool pub);
  void handle_param_request(const void* req);
  void change_state(NodeState s, const std::string& reason, bool from_exception);
  // The component's constructor threw: ERROR with `reason`, parameter changes refused.
  void configuration_failed(const std::string& reason);

  ComponentConfig cfg_;
  std::string fqn_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<Params> params_;
  std::unique_ptr<Executor> exec_;
  std::mutex m_;
  std::vector<std::unique_ptr<SubscriptionBase>> subs_;
  std::vector<std::pair<std::string, std::shared_ptr<EndpointCounters>>> sub_counters_, pub_counters_;
  std::function<void(const std::string&)> changed_;
  std::atomic<NodeState> state_{NodeState::Configuring};
  std::string reason_;
  bool exception_error_ = false;                 // ERROR came from a caught exception
  NodeState before_exception_ = NodeState::Active;  // what an accepted parameter change restores
  std::string before_exception_reason_;
  std::string failed_;                           // why construction failed ("" = it did not)
  bool defer_activation_ = false;
  std::atomic<uint64_t> dropped_extra_{0};
  uint64_t dropped_total_seen_ = 0;
  std::atomic<uint64_t> rejected_{0};
  struct Internals;  // heartbeat, parameter service, timers
  std::unique_ptr<Internals> in_;
};

struct ComponentInfo {
  std::string type;
  std::string description;
  std::function<ParamSchema()> schema;
  std::function<std::unique_ptr<Component>(Context&)> create;
  std::string library;  // file it was loaded from ("" = linked in)
};

class Registry {
 public:
  static Registry& get();
  bool add(ComponentInfo info);
  const ComponentInfo* find(std::string_view type) const;
  std::vector<const ComponentInfo*> all() const;
  // dlopen()s one plugin library; throws Error naming the file and dlerror().
  void load_library(const std::string& path);
  // Loads every libdockline_*.so in the plugin folders: $DOCKLINE_PLUGIN_PATH
  // (colon-separated), then <executable>/../lib/dockline.
  void load_plugins();
  static std::vector<std::string> plugin_dirs();

 private:
  mutable std::mutex m_;
  std::map<std::string, ComponentInfo, std::less<>> infos_;
  std::vector<std::string> loaded_;
  std::string loading_;
};

// Runs one component: builds its Context, constructs it, spins its executor.
// A constructor that throws does not throw out of here: the host keeps a bare Context
// (heartbeat in ERROR "configuration failed: ...", parameters readable, not settable).
class ComponentHost {
 public:
  explicit ComponentHost(const ComponentConfig& cfg);  // throws Error on unknown type or bad params
  ~ComponentHost();
  void start();       // executor thread on; state ACTIVE unless deferred or failed
  void stop();        // executor off; state FINISHED published
  bool failed() const { return !comp_; }  // the component's constructor threw
  Context& context() { return *ctx_; }
  Component& component() { return *comp_; }  // only when !failed()

 private:
  std::unique_ptr<Context> ctx_;
  std::unique_ptr<Component> comp_;
};

// The full name of a node: "/ns/name" (or "/name").
std::string node_fqn(std::string_view ns, std::string_view name);

}  // namespace dockline

#define DOCKLINE_CONCAT_(a, b) a##b
#define DOCKLINE_CONCAT(a, b) DOCKLINE_CONCAT_(a, b)
// Registers a component class under a type name. The class needs
// `static dockline::ParamSchema schema()` and a constructor taking `dockline::Context&`.
#define DOCKLINE_REGISTER_COMPONENT(Class, TypeName, Description)                          \
  namespace {                                                                           \
  const bool DOCKLINE_CONCAT(dockline_registered_, __LINE__) = ::dockline::Registry::get().add( \
      {TypeName, Description, &Class::schema,                                           \
       [](::dockline::Context& c) -> std::unique_ptr<::dockline::Component> { return std::make_unique<Class>(c); }, \
       ""});                                                                            \
  }
