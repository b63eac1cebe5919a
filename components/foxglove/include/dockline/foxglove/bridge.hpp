#pragma once
// Foxglove's WebSocket protocol (foxglove.websocket.v1) over dockline's DDS graph: every
// topic discovery finds, whose type dockline knows, is advertised as a channel (encoding
// `cdr`, schemaEncoding `omgidl`, schema the type's self-contained IDL), and with it the
// topic's Foxglove form where it has one (convert.hpp: camera frames and sonar fans as
// foxglove::RawImage, poses as foxglove::FrameTransform, on /foxglove/...). A topic is read
// only while some client subscribes to it (or its Foxglove form), with a keep-last reader
// that never holds a writer back; a client that cannot keep up loses its own oldest
// messages (ws_server.hpp). Runs on the executor given to it (the caller spins it).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dockline/core/executor.hpp"
#include "dockline/foxglove/ws_server.hpp"

namespace dockline::foxglove {

struct BridgeOptions {
  WsServerOptions ws;
  std::vector<std::string> topics;  // ROS names to offer; empty: every topic
  bool foxglove_channels = true;    // also offer the /foxglove/... forms
  std::string name = "dockline";    // serverInfo's name
};

struct BridgeStats {
  uint64_t clients = 0, channels = 0, subscriptions = 0;
  uint64_t sent = 0;     // messages queued to clients
  uint64_t dropped = 0;  // messages a slow client lost (oldest first)
  uint64_t converted = 0, convert_failed = 0;  // Foxglove forms made, and samples that had none (malformed)
};

class Bridge {
 public:
  // Listens (throws dockline::Error when it cannot) and starts discovering on `exec`.
  Bridge(BridgeOptions opts, Executor& exec, std::function<void(const std::string&)> warn,
         std::function<void(const std::string&)> info = {});
  ~Bridge();  // detaches; stop the executor first
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;
  int port() const;
  BridgeStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

}  // namespace dockline::foxglove
