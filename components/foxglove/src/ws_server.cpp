#include "dockline/foxglove/ws_server.hpp"

#include <libwebsockets.h>

#include <atomic>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "dockline/base/error.hpp"

namespace dockline::foxglove {

namespace {
// Every message carries LWS_PRE bytes of headroom, which lws_write needs for its header.
struct Out {
  std::vector<uint8_t> buf;  // LWS_PRE + payload
  bool text = false;
};

std::function<void(const std::string&)>* g_log = nullptr;  // lws logs through one global hook
std::mutex g_log_m;
void lws_log(int level, const char* line) {
  std::lock_guard lk(g_log_m);
  if (!g_log || !*g_log) return;
  std::string s(line);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  (*g_log)(std::string(level & LLL_ERR ? "libwebsockets error: " : "libwebsockets: ") + s);
}
}  // namespace

struct WsServer::Impl {
  struct Client {
    lws* wsi = nullptr;
    std::deque<Out> control, data;  // control first, never dropped
    std::size_t data_bytes = 0;
    uint64_t dropped = 0;
    bool closing = false;
    std::string rx;  // text message being reassembled
    std::vector<uint8_t> rxb;
    bool rx_binary = false;
  };
  WsServerOptions opts;
  Handlers h;
  std::function<void(const std::string&)> log;
  lws_context* ctx = nullptr;
  lws_protocols protocols[2] = {};
  int port = 0;
  std::atomic<bool> stop{false};
  std::thread thread;
  mutable std::mutex m;
  std::map<ClientId, Client> clients;
  std::map<lws*, ClientId> ids;
  ClientId next_id = 1;
  uint64_t dropped_gone = 0;  // drops of clients that have left

  static int callback(lws* wsi, lws_callback_reasons reason, void* /*user*/, void* in, size_t len) {
    auto* self = static_cast<Impl*>(lws_context_user(lws_get_context(wsi)));
    return self ? self->on_event(wsi, reason, in, len) : 0;
  }

  int on_event(lws* wsi, lws_callback_reasons reason, void* in, size_t len) {
    switch (reason) {
      case LWS_CALLBACK_ESTABLISHED: {
        ClientId id;
        {
          std::lock_guard lk(m);
          id = next_id++;
          clients[id].wsi = wsi;
          ids[wsi] = id;
        }
        if (h.open) h.open(id);
        return 0;
      }
      case LWS_CALLBACK_CLOSED: {
        ClientId id = 0;
        {
          std::lock_guard lk(m);
          auto it = ids.find(wsi);
          if (it == ids.end()) return 0;
          id = it->second;
          dropped_gone += clients[id].dropped;
          clients.erase(id);
          ids.erase(it);
        }
        if (h.close) h.close(id);
        return 0;
      }
      case LWS_CALLBACK_RECEIVE: {
        ClientId id = 0;
        std::string text;
        std::vector<uint8_t> bin;
        bool whole = false, binary = false;
        {
          std::lock_guard lk(m);
          auto it = ids.find(wsi);
          if (it == ids.end()) return 0;
          id = it->second;
          Client& c = clients[id];
          if (lws_is_first_fragment(wsi)) {
            c.rx.clear();
            c.rxb.clear();
            c.rx_binary = lws_frame_is_binary(wsi);
          }
          // A client's control messages are small; one that sends megabytes is cut off.
          if (c.rx.size() + c.rxb.size() + len > (1u << 20)) {
            c.closing = true;
            lws_callback_on_writable(wsi);
            return 0;
          }
          if (c.rx_binary) c.rxb.insert(c.rxb.end(), static_cast<uint8_t*>(in), static_cast<uint8_t*>(in) + len);
          else c.rx.append(static_cast<const char*>(in), len);
          if (lws_is_final_fragment(wsi) && lws_remaining_packet_payload(wsi) == 0) {
            whole = true;
            binary = c.rx_binary;
            text.swap(c.rx);
            bin.swap(c.rxb);
          }
        }
        if (whole && !binary && h.text) h.text(id, text);
        if (whole && binary && h.binary) h.binary(id, bin);
        return 0;
      }
      case LWS_CALLBACK_SERVER_WRITEABLE: {
        Out o;
        bool more = false;
        {
          std::lock_guard lk(m);
          auto it = ids.find(wsi);
          if (it == ids.end()) return 0;
          Client& c = clients[it->second];
          if (c.closing) return -1;  // closes the connection
          auto& q = !c.control.empty() ? c.control : c.data;
          if (q.empty()) return 0;
          o = std::move(q.front());
          q.pop_front();
          if (&q == &c.data) c.data_bytes -= o.buf.size();
          more = !c.control.empty() || !c.data.empty();
        }
        size_t n = o.buf.size() - LWS_PRE;
        int w = lws_write(wsi, o.buf.data() + LWS_PRE, n, o.text ? LWS_WRITE_TEXT : LWS_WRITE_BINARY);
        if (w < static_cast<int>(n)) return -1;  // the connection failed
        if (more) lws_callback_on_writable(wsi);
        return 0;
      }
      case LWS_CALLBACK_EVENT_WAIT_CANCELLED: {
        // Another thread queued something: ask for a writeable callback of each client with data.
        std::lock_guard lk(m);
        for (auto& [id, c] : clients)
          if (c.closing || !c.control.empty() || !c.data.empty()) lws_callback_on_writable(c.wsi);
        return 0;
      }
      default:
        return 0;
    }
  }

  void queue(ClientId id, Out o, bool droppable, bool* dropped_it) {
    {
      std::lock_guard lk(m);
      auto it = clients.find(id);
      if (it == clients.end()) {
        if (dropped_it) *dropped_it = true;
        return;
      }
      Client& c = it->second;
      if (!droppable) {
        c.control.push_back(std::move(o));
      } else {
        // Oldest first until the new one fits; a message larger than the whole budget
        // still goes when the queue is empty (a frame is never cut).
        while (!c.data.empty() && c.data_bytes + o.buf.size() > opts.client_queue_bytes) {
          c.data_bytes -= c.data.front().buf.size();
          c.data.pop_front();
          ++c.dropped;
          if (dropped_it) *dropped_it = true;
        }
        c.data_bytes += o.buf.size();
        c.data.push_back(std::move(o));
      }
    }
    lws_cancel_service(ctx);
  }
};

WsServer::WsServer(WsServerOptions opts, Handlers h, std::function<void(const std::string&)> log)
    : p_(std::make_unique<Impl>()) {
  auto& p = *p_;
  p.opts = std::move(opts);
  p.h = std::move(h);
  p.log = std::move(log);
  {
    std::lock_guard lk(g_log_m);
    g_log = &p.log;
  }
  lws_set_log_level(LLL_ERR | LLL_WARN, lws_log);
  p.protocols[0].name = kSubprotocol;
  p.protocols[0].callback = &Impl::callback;
  p.protocols[0].rx_buffer_size = 64 * 1024;
  lws_context_creation_info info;
  std::memset(&info, 0, sizeof info);
  info.port = p.opts.port;
  info.iface = p.opts.address.c_str();
  info.protocols = p.protocols;
  info.user = &p;
  info.gid = -1;
  info.uid = -1;
  info.options = LWS_SERVER_OPTION_DISABLE_IPV6;
  p.ctx = lws_create_context(&info);
  if (!p.ctx) {
    std::lock_guard lk(g_log_m);
    g_log = nullptr;
    throw Error("foxglove bridge: cannot listen on " + p.opts.address + ":" + std::to_string(p.opts.port) +
                " (address not on this host, or the port is in use)");
  }
  lws_vhost* vh = lws_get_vhost_by_name(p.ctx, "default");
  p.port = vh ? lws_get_vhost_listen_port(vh) : p.opts.port;
  p.thread = std::thread([&p] {
    while (!p.stop.load()) lws_service(p.ctx, 0);
  });
}

WsServer::~WsServer() {
  auto& p = *p_;
  p.stop = true;
  lws_cancel_service(p.ctx);
  if (p.thread.joinable()) p.thread.join();
  lws_context_destroy(p.ctx);
  std::lock_guard lk(g_log_m);
  if (g_log == &p.log) g_log = nullptr;
}

int WsServer::port() const { return p_->port; }

void WsServer::send_text(ClientId c, std::string text) {
  Out o;
  o.text = true;
  o.buf.resize(LWS_PRE + text.size());
  std::memcpy(o.buf.data() + LWS_PRE, text.data(), text.size());
  p_->queue(c, std::move(o), false, nullptr);
}

bool WsServer::send_binary(ClientId c, std::span<const uint8_t> head, std::span<const uint8_t> body) {
  Out o;
  o.buf.resize(LWS_PRE + head.size() + body.size());
  std::memcpy(o.buf.data() + LWS_PRE, head.data(), head.size());
  if (!body.empty()) std::memcpy(o.buf.data() + LWS_PRE + head.size(), body.data(), body.size());
  bool dropped = false;
  p_->queue(c, std::move(o), true, &dropped);
  return !dropped;
}

uint64_t WsServer::dropped_total() const {
  std::lock_guard lk(p_->m);
  uint64_t n = p_->dropped_gone;
  for (auto& [id, c] : p_->clients) n += c.dropped;
  return n;
}

}  // namespace dockline::foxglove
