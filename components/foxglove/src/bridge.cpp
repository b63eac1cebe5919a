#include "dockline/foxglove/bridge.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <unistd.h>

#include "dockline/core/error.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/foxglove/convert.hpp"
#include "dockline/recorder/raw_cdr.hpp"
#include "dockline/reflect.hpp"

namespace dockline::foxglove {

namespace {
using ClientId = WsServer::ClientId;

void json_field(std::string& out, const char* key, const std::string& v) {
  out += '"';
  out += key;
  out += "\":";
  reflect::write_json_string(out, v);
}

std::string status(int level, const std::string& message) {
  std::string s = "{\"op\":\"status\",\"level\":" + std::to_string(level) + ",";
  json_field(s, "message", message);
  return s + "}";
}
}  // namespace

struct Bridge::Impl {
  struct Channel {
    uint32_t id = 0;
    std::string topic, schema_name, schema;
    std::map<ClientId, uint32_t> subs;  // client -> its subscription id
  };
  struct Source : Waitable {
    Impl* impl = nullptr;
    const reflect::TypeInfo* type = nullptr;
    EndpointInfo writer;
    Channel* raw = nullptr;
    Channel* fox = nullptr;
    std::unique_ptr<Converter> conv;
    std::unique_ptr<recorder::RawReader> reader;
    std::vector<uint8_t> fox_buf;
    void execute() override { impl->drain(*this); }
  };
  struct Discovery : Waitable {
    Impl* impl;
    void execute() override { impl->discover(); }
  };
  struct Reconcile : Waitable {
    Impl* impl;
    void execute() override { impl->reconcile(); }
  };

  BridgeOptions opts;
  Executor& exec;
  std::function<void(const std::string&)> warn, info;
  mutable std::mutex m;
  std::map<uint32_t, std::unique_ptr<Channel>> channels;
  std::map<std::string, std::unique_ptr<Source>> sources;
  std::map<ClientId, std::map<uint32_t, uint32_t>> clients;  // client -> subscription id -> channel id
  std::set<std::string> warned;
  uint32_t next_channel = 1;
  Graph graph;
  recorder::PublicationWatch watch;
  dds_entity_t guard = 0;
  Discovery discovery;
  Reconcile reconcile_w;
  std::unique_ptr<WsServer> ws;
  std::atomic<uint64_t> sent{0}, converted{0}, convert_failed{0};
  std::string session = std::to_string(::getpid()) + "-" + std::to_string(dds_time());

  Impl(BridgeOptions o, Executor& e, std::function<void(const std::string&)> w, std::function<void(const std::string&)> i)
      : opts(std::move(o)), exec(e), warn(std::move(w)), info(std::move(i)) {
    discovery.impl = this;
    reconcile_w.impl = this;
    guard = dds_check(dds_create_guardcondition(Runtime::get().participant()), "bridge guard");
    WsServer::Handlers h;
    h.open = [this](ClientId c) { on_open(c); };
    h.text = [this](ClientId c, std::string_view t) { on_text(c, t); };
    h.binary = [this](ClientId c, std::span<const uint8_t>) {
      ws->send_text(c, status(1, "client publishing is not supported by this server"));
    };
    h.close = [this](ClientId c) { on_close(c); };
    ws = std::make_unique<WsServer>(opts.ws, std::move(h), warn);
    exec.attach(watch.condition(), &discovery);
    exec.attach(guard, &reconcile_w);
  }

  ~Impl() {
    ws.reset();  // no more client events
    exec.detach(watch.condition());
    exec.detach(guard);
    for (auto& [n, s] : sources)
      if (s->reader) exec.detach(s->reader->read_condition());
    dds_delete(guard);
  }

  static std::string channel_json(const Channel& c) {
    std::string s = "{\"id\":" + std::to_string(c.id) + ",";
    json_field(s, "topic", c.topic);
    s += ",\"encoding\":\"cdr\",";
    json_field(s, "schemaName", c.schema_name);
    s += ',';
    json_field(s, "schema", c.schema);
    return s + ",\"schemaEncoding\":\"omgidl\"}";
  }

  static std::string advertise(const std::vector<const Channel*>& cs) {
    std::string s = "{\"op\":\"advertise\",\"channels\":[";
    for (std::size_t i = 0; i < cs.size(); ++i) s += (i ? "," : "") + channel_json(*cs[i]);
    return s + "]}";
  }

  Channel* add_channel(std::string topic, std::string schema_name, std::string schema) {
    auto c = std::make_unique<Channel>();
    c->id = next_channel++;
    c->topic = std::move(topic);
    c->schema_name = std::move(schema_name);
    c->schema = std::move(schema);
    auto* p = c.get();
    channels[p->id] = std::move(c);
    return p;
  }

  // Executor: new writers -> new channels, advertised to every client.
  void discover() {
    watch.mark_read();
    std::vector<const Channel*> fresh;
    std::vector<ClientId> to;
    {
      std::lock_guard lk(m);
      for (auto& [ros, w] : recorder::discovered_writers(graph, opts.topics)) {
        if (sources.count(ros)) continue;
        const auto* type = reflect::find_type(w.type);
        if (!type) {
          if (warned.insert(ros).second) warn(ros + " has type " + w.type + ", which this dockline does not know: not offered");
          continue;
        }
        auto s = std::make_unique<Source>();
        s->impl = this;
        s->type = type;
        s->writer = w;
        s->raw = add_channel(ros, type->dds_name, type->idl_schema);
        fresh.push_back(s->raw);
        if (opts.foxglove_channels) s->conv = Converter::make(ros, *type);
        if (s->conv) {
          const auto& d = s->conv->channel();
          s->fox = add_channel(d.topic, d.schema_name, *d.schema_idl);
          fresh.push_back(s->fox);
        }
        sources[ros] = std::move(s);
      }
      for (auto& [c, subs] : clients) to.push_back(c);
    }
    if (fresh.empty()) return;
    auto msg = advertise(fresh);
    for (ClientId c : to) ws->send_text(c, msg);
  }

  // Executor: a reader for each topic that some client subscribes to, none for the others.
  void reconcile() {
    bool b;
    dds_take_guardcondition(guard, &b);
    std::lock_guard lk(m);
    for (auto& [ros, s] : sources) {
      bool want = !s->raw->subs.empty() || (s->fox && !s->fox->subs.empty());
      if (want && !s->reader) {
        auto q = make_qos(reader_qos_for(s->writer));
        // Keep-last: the reader acknowledges what arrives whether or not we have taken it,
        // so a bridge that falls behind never holds a reliable writer back.
        dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 4);
        try {
          s->reader = std::make_unique<recorder::RawReader>(ros, s->type->desc, q.get());
        } catch (const std::exception& e) {
          warn(ros + ": cannot subscribe: " + e.what());
          continue;
        }
        exec.attach(s->reader->read_condition(), s.get());
        if (info) info("reading " + ros + " for " + std::to_string(s->raw->subs.size() + (s->fox ? s->fox->subs.size() : 0)) + " subscription(s)");
      } else if (!want && s->reader) {
        exec.detach(s->reader->read_condition());
        s->reader.reset();
        if (info) info("no subscriber left: stopped reading " + ros);
      }
    }
  }

  static std::vector<uint8_t> head(uint32_t sub, uint64_t ts) {
    std::vector<uint8_t> h(13);
    h[0] = 0x01;  // MESSAGE_DATA
    std::memcpy(h.data() + 1, &sub, 4);
    std::memcpy(h.data() + 5, &ts, 8);
    return h;
  }

  void send(const std::vector<std::pair<ClientId, uint32_t>>& to, uint64_t ts, std::span<const uint8_t> body) {
    for (auto& [c, sub] : to) {
      ws->send_binary(c, head(sub, ts), body);
      ++sent;
    }
  }

  // Executor: samples of a subscribed topic to its subscribers, and its Foxglove form to theirs.
  void drain(Source& s) {
    if (!s.reader) return;
    while (s.reader->take([&](std::span<const uint8_t> cdr, const dds_sample_info_t&) {
      const uint64_t ts = static_cast<uint64_t>(dds_time());
      std::vector<std::pair<ClientId, uint32_t>> raw, fox;
      {
        std::lock_guard lk(m);
        raw.assign(s.raw->subs.begin(), s.raw->subs.end());
        if (s.fox) fox.assign(s.fox->subs.begin(), s.fox->subs.end());
      }
      send(raw, ts, cdr);
      if (fox.empty()) return;
      std::string why;
      if (s.conv->convert_cdr(cdr, s.fox_buf, why)) {
        ++converted;
        send(fox, ts, s.fox_buf);
      } else if (!why.empty() && convert_failed++ == 0) {
        warn(s.fox->topic + ": not sent: " + why);
      }
    }) > 0) {
    }
  }

  // Service thread: a client connected.
  void on_open(ClientId c) {
    std::string hello = "{\"op\":\"serverInfo\",";
    json_field(hello, "name", opts.name);
    hello += ",\"capabilities\":[],\"supportedEncodings\":[],\"metadata\":{";
    json_field(hello, "ros_domain_id", std::to_string(Runtime::get().domain_id()));
    hello += "},";
    json_field(hello, "sessionId", session);
    hello += "}";
    std::vector<const Channel*> all;
    {
      std::lock_guard lk(m);
      clients[c];
      for (auto& [id, ch] : channels) all.push_back(ch.get());
      ws->send_text(c, hello);
      if (!all.empty()) ws->send_text(c, advertise(all));
    }
    if (info) info("client " + std::to_string(c) + " connected");
  }

  void on_close(ClientId c) {
    {
      std::lock_guard lk(m);
      for (auto& [id, ch] : channels) ch->subs.erase(c);
      clients.erase(c);
    }
    dds_set_guardcondition(guard, true);
    if (info) info("client " + std::to_string(c) + " left");
  }

  // Service thread: one text message. Anything malformed is answered with a status
  // message naming it; the connection stays.
  void on_text(ClientId c, std::string_view text) {
    YAML::Node j;
    try {
      j = YAML::Load(std::string(text));  // JSON is YAML's flow style
    } catch (const std::exception& e) {
      ws->send_text(c, status(2, std::string("not JSON: ") + e.what()));
      return;
    }
    std::string op = j.IsMap() && j["op"] && j["op"].IsScalar() ? j["op"].as<std::string>() : "";
    std::vector<std::string> problems;
    bool changed = false;
    try {
      if (op == "subscribe") {
        if (!j["subscriptions"] || !j["subscriptions"].IsSequence()) throw std::runtime_error("subscribe without a subscriptions list");
        std::lock_guard lk(m);
        auto& mine = clients[c];
        for (const auto& s : j["subscriptions"]) {
          if (!s.IsMap() || !s["id"] || !s["channelId"]) {
            problems.push_back("a subscription needs id and channelId");
            continue;
          }
          uint32_t sid = s["id"].as<uint32_t>(), cid = s["channelId"].as<uint32_t>();
          auto ch = channels.find(cid);
          if (ch == channels.end()) problems.push_back("channel " + std::to_string(cid) + " does not exist");
          else if (mine.count(sid)) problems.push_back("subscription id " + std::to_string(sid) + " is in use");
          else if (ch->second->subs.count(c)) problems.push_back("already subscribed to channel " + std::to_string(cid));
          else {
            mine[sid] = cid;
            ch->second->subs[c] = sid;
            changed = true;
            if (info) info("client " + std::to_string(c) + " subscribed to " + ch->second->topic);
          }
        }
      } else if (op == "unsubscribe") {
        if (!j["subscriptionIds"] || !j["subscriptionIds"].IsSequence()) throw std::runtime_error("unsubscribe without a subscriptionIds list");
        std::lock_guard lk(m);
        auto& mine = clients[c];
        for (const auto& s : j["subscriptionIds"]) {
          uint32_t sid = s.as<uint32_t>();
          auto it = mine.find(sid);
          if (it == mine.end()) {
            problems.push_back("no subscription " + std::to_string(sid));
            continue;
          }
          if (auto ch = channels.find(it->second); ch != channels.end()) ch->second->subs.erase(c);
          mine.erase(it);
          changed = true;
        }
      } else {
        problems.push_back(op.empty() ? "a message without op" : "op " + op + " is not supported by this server");
      }
    } catch (const std::exception& e) {
      problems.push_back(std::string(op) + ": " + e.what());
    }
    for (auto& p : problems) ws->send_text(c, status(op == "subscribe" || op == "unsubscribe" ? 2 : 1, p));
    if (changed) dds_set_guardcondition(guard, true);
  }
};

Bridge::Bridge(BridgeOptions opts, Executor& exec, std::function<void(const std::string&)> warn,
               std::function<void(const std::string&)> info)
    : p_(std::make_unique<Impl>(std::move(opts), exec, std::move(warn), std::move(info))) {
  p_->discover();
}

Bridge::~Bridge() = default;

int Bridge::port() const { return p_->ws->port(); }

BridgeStats Bridge::stats() const {
  BridgeStats s;
  {
    std::lock_guard lk(p_->m);
    s.clients = p_->clients.size();
    s.channels = p_->channels.size();
    for (auto& [c, subs] : p_->clients) s.subscriptions += subs.size();
  }
  s.sent = p_->sent;
  s.dropped = p_->ws->dropped_total();
  s.converted = p_->converted;
  s.convert_failed = p_->convert_failed;
  return s;
}

}  // namespace dockline::foxglove
