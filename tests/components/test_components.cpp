// Example components used by the runtime's tests (not part of the product).
#include <chrono>
#include <thread>
#include <atomic>
#include <stdexcept>

#include "dockline/core/component.hpp"
#include "dockline/topics.hpp"

namespace dockline::test {

using Blob = topics::m::Blob;
inline constexpr Topic<Blob> kChatter{"chatter", {QosProfile::ReliableState, 10}};
inline constexpr Topic<Blob> kHeard{"heard", {QosProfile::ReliableState, 10}};

// Publishes Blob samples on `chatter` at `rate`.
class Talker : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_double("rate", 10.0, "Hz", "publish rate (runtime changes above 200 Hz are refused)")
        .range(0.1, 1000)
        .add_int("payload_size", 16, "B", "bytes of payload per sample")
        .range(0, 16 << 20)
        .read_only()
        .add_string("mode", "count", "what the payload holds")
        .choices({"count", "zeros"});
  }
  explicit Talker(Context& ctx) : ctx_(ctx), pub_(ctx.publisher(kChatter)) {
    ctx.on_param_change([](const std::string& name, const ParamValue& v) -> std::optional<std::string> {
      if (name == "rate" && std::get<double>(v) > 200.0) return "rate above 200 Hz would flood the test link";
      return std::nullopt;
    });
    ctx.on_param_changed([this](const std::string& name) {
      if (name == "rate") timer_->set_period(static_cast<int64_t>(1e9 / ctx_.params().get<double>("rate")));
    });
    timer_ = ctx.timer(1.0 / ctx.params().get<double>("rate"), [this] { tick(); });
  }

 private:
  void tick() {
    auto m = make_msg<Blob>();
    m->header.stamp_ns = ctx_.clock().now_ns();
    set_string(m->header.frame_id, "talker");
    m->seq = seq_++;
    m->send_time_ns = Clock::steady_ns();
    auto* d = seq_resize(m->data, static_cast<std::size_t>(ctx_.params().get<int64_t>("payload_size")));
    if (ctx_.params().get<std::string>("mode") == "count")
      for (uint32_t i = 0; i < m->data._length; ++i) d[i] = static_cast<uint8_t>(m->seq + i);
    pub_->publish(std::move(m));
  }
  Context& ctx_;
  std::shared_ptr<Publisher<Blob>> pub_;
  std::shared_ptr<Timer> timer_;
  uint64_t seq_ = 0;
};

// Republishes every `chatter` sample on `heard` (same object: zero copy in-process).
class Listener : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema().add_bool("forward", true, "republish what it hears on `heard`");
  }
  explicit Listener(Context& ctx) : ctx_(ctx), pub_(ctx.publisher(kHeard)) {
    ctx.subscribe(kChatter, [this](const MsgPtr<Blob>& m) {
      if (ctx_.params().get<bool>("forward")) pub_->publish(m);
    });
  }

 private:
  Context& ctx_;
  std::shared_ptr<Publisher<Blob>> pub_;
};

// Fails to configure: for the launcher's error paths.
class Broken : public Component {
 public:
  static ParamSchema schema() { return ParamSchema().add_double("gain", std::nullopt, "dB", "required gain"); }
  explicit Broken(Context&) { throw Error("hardware not found"); }
};

// Throws from its own code on purpose: for the runtime's exception guards. It hears
// `chatter` and ticks a timer; `throw_in` says which of them throws.
class Thrower : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_string("throw_in", "none", "what throws: callback (each chatter sample), timer (each tick) or none")
        .choices({"callback", "timer", "none"})
        .add_int("kernel", 3, "px", "odd; 15 makes the validator throw, an even value the on_param_changed hook")
        .range(1, 15);
  }
  explicit Thrower(Context& ctx) : ctx_(ctx) {
    ctx.on_param_change([](const std::string& name, const ParamValue& v) -> std::optional<std::string> {
      if (name == "kernel" && std::get<int64_t>(v) == 15) throw std::runtime_error("validator exploded on 15");
      return std::nullopt;
    });
    ctx.on_param_changed([this](const std::string& name) {
      if (name != "kernel") return;
      auto k = ctx_.params().get<int64_t>("kernel");
      if (k % 2 == 0) throw Error("kernel must be odd (got " + std::to_string(k) + ")");
    });
    ctx.subscribe(kChatter, [this](const MsgPtr<Blob>&) {
      if (ctx_.params().get<std::string>("throw_in") == "callback") throw Error("sample rejected on purpose");
    });
    timer_ = ctx.timer(0.05, [this] {
      if (ctx_.params().get<std::string>("throw_in") == "timer") throw std::runtime_error("tick failed on purpose");
    });
  }

 private:
  Context& ctx_;
  std::shared_ptr<Timer> timer_;
};

// Hangs in its own code on purpose: for heartbeats that tell busy from dead. Its first
// timer tick sleeps `stall_s`; each `chatter` sample it hears takes `sample_s`.
class Staller : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_double("stall_s", 0.0, "s", "how long the first timer tick hangs").range(0, 600)
        .add_double("sample_s", 0.0, "s", "how long each chatter sample takes").range(0, 10);
  }
  explicit Staller(Context& ctx) : ctx_(ctx) {
    ctx.subscribe(kChatter, [this](const MsgPtr<Blob>&) {
      std::this_thread::sleep_for(std::chrono::duration<double>(ctx_.params().get<double>("sample_s")));
    });
    timer_ = ctx.timer(0.1, [this] {
      if (stalled_) return;
      stalled_ = true;
      std::this_thread::sleep_for(std::chrono::duration<double>(ctx_.params().get<double>("stall_s")));
    });
  }

 private:
  Context& ctx_;
  std::shared_ptr<Timer> timer_;
  bool stalled_ = false;
};

}  // namespace dockline::test

DOCKLINE_REGISTER_COMPONENT(dockline::test::Talker, "test::Talker", "publishes Blob samples on chatter")
DOCKLINE_REGISTER_COMPONENT(dockline::test::Listener, "test::Listener", "forwards chatter to heard")
DOCKLINE_REGISTER_COMPONENT(dockline::test::Broken, "test::Broken", "always fails to configure")
DOCKLINE_REGISTER_COMPONENT(dockline::test::Thrower, "test::Thrower", "throws from a callback, timer or parameter hook")
DOCKLINE_REGISTER_COMPONENT(dockline::test::Staller, "test::Staller", "hangs in a timer or in each sample, on purpose")
