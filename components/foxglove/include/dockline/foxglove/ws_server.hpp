#pragma once
// A WebSocket server for Foxglove's protocol (foxglove.websocket.v1) over Debian's
// libwebsockets: it moves text and binary messages to and from clients; what they say is
// the bridge's business (bridge.hpp). No DDS. One service thread; send_* may be called
// from any thread. Each client has its own queue: binary messages beyond its byte budget
// are dropped oldest first (a slow client loses frames, nobody waits for it), text
// messages (the protocol's control messages) are never dropped.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace dockline::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

struct WsServerOptions {
  std::string address = "127.0.0.1";       // interface address to listen on
  int port = 8765;                         // 0: any free port (see WsServer::port())
  std::size_t client_queue_bytes = 64u << 20;  // per client: queued binary bytes before dropping
};

class WsServer {
 public:
  using ClientId = uint64_t;
  struct Handlers {
    std::function<void(ClientId)> open;                    // a client connected
    std::function<void(ClientId, std::string_view)> text;  // a whole text message from it
    std::function<void(ClientId, std::span<const uint8_t>)> binary;
    std::function<void(ClientId)> close;                   // it went away
  };
  // Listens and starts the service thread; throws dockline::Error when it cannot listen.
  // Handlers run on the service thread. `log` gets libwebsockets' warnings and errors.
  WsServer(WsServerOptions opts, Handlers h, std::function<void(const std::string&)> log);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  int port() const;
  void send_text(ClientId c, std::string text);
  // One binary message: `head` then `body`. False when the client is gone or the message
  // was dropped (then, or an older one, counts in dropped_total()).
  bool send_binary(ClientId c, std::span<const uint8_t> head, std::span<const uint8_t> body);
  uint64_t dropped_total() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

}  // namespace dockline::foxglove
