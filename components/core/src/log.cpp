#include "dockline/core/log.hpp"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <atomic>
#include <cstdlib>
#include <mutex>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/core/runtime_topics.hpp"

namespace dockline {

namespace {

std::atomic<bool> g_dds_enabled{true};

uint8_t to_level(spdlog::level::level_enum l) {
  switch (l) {
    case spdlog::level::trace: return dockline_msgs_msg_dds__LogRecord__LEVEL_TRACE;
    case spdlog::level::debug: return dockline_msgs_msg_dds__LogRecord__LEVEL_DEBUG;
    case spdlog::level::info: return dockline_msgs_msg_dds__LogRecord__LEVEL_INFO;
    case spdlog::level::warn: return dockline_msgs_msg_dds__LogRecord__LEVEL_WARN;
    case spdlog::level::err: return dockline_msgs_msg_dds__LogRecord__LEVEL_ERROR;
    default: return dockline_msgs_msg_dds__LogRecord__LEVEL_CRITICAL;
  }
}

// Publishes each record as a LogRecord_. Never logs itself (no recursion).
class DdsSink : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (!g_dds_enabled || !Runtime::initialised()) return;
    try {
      if (!pub_) pub_ = std::make_unique<Publisher<topics::m::LogRecord>>(topics::kLog.name, topics::kLog.qos);
      auto& rt = Runtime::get();
      auto m = make_msg<topics::m::LogRecord>();
      m->header.stamp_ns = rt.clock().now_ns();
      set_string(m->header.frame_id, "");
      set_string(m->node, std::string_view(msg.logger_name.data(), msg.logger_name.size()));
      set_string(m->host, rt.host());
      m->pid = rt.pid();
      m->level = to_level(msg.level);
      set_string(m->message, std::string_view(msg.payload.data(), msg.payload.size()));
      pub_->publish(std::move(m));
    } catch (...) {
      // Logging must never take a component down.
    }
  }
  void flush_() override {}

 public:
  void reset() {
    std::lock_guard lk(mutex_);
    pub_.reset();
  }

 private:
  std::unique_ptr<Publisher<topics::m::LogRecord>> pub_;
};

struct Sinks {
  std::shared_ptr<spdlog::sinks::stderr_color_sink_mt> console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  std::shared_ptr<DdsSink> dds = std::make_shared<DdsSink>();
};
Sinks& sinks() {
  static Sinks s;
  return s;
}
std::mutex g_m;
}  // namespace

std::shared_ptr<spdlog::logger> get_logger(const std::string& name) {
  std::lock_guard lk(g_m);
  if (auto l = spdlog::get(name)) return l;
  auto& s = sinks();
  auto l = std::make_shared<spdlog::logger>(name, spdlog::sinks_init_list{s.console, s.dds});
  l->set_pattern("%H:%M:%S.%e %^%l%$ [%n] %v");
  const char* lvl = std::getenv("DOCKLINE_LOG_LEVEL");
  l->set_level(lvl ? spdlog::level::from_str(lvl) : spdlog::level::info);
  spdlog::register_logger(l);
  return l;
}

void disable_dds_logging() {
  g_dds_enabled = false;
  sinks().dds->reset();
}

}  // namespace dockline
