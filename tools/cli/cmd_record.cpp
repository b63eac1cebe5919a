// record, bag info/recover, play and bench record: MCAP recordings of DDS topics
// (CDR payloads as received, omgidl schemas), built on dockline/recorder; and
// foxglove-bridge, the same topics live over Foxglove's WebSocket protocol.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "cli.hpp"
#include "dockline/bringup/spawn.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/foxglove/bridge.hpp"
#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/omgidl.hpp"
#include "dockline/introspection/ros2msg.hpp"
#include "dockline/recorder/mcap.hpp"
#include "dockline/recorder/raw_cdr.hpp"
#include "dockline/recorder/recorder.hpp"
#include "dockline/reflect.hpp"
#include "dockline/topics.hpp"

namespace dockline::cli {

namespace {

namespace mcap = recorder::mcap;

std::atomic<bool> g_stop{false};
void on_stop(int) { g_stop = true; }
void catch_stop() {
  signal(SIGINT, on_stop);
  signal(SIGTERM, on_stop);
}

// "--topics a b c": the values up to the next option.
std::vector<std::string> list_option(Args& a, const std::string& name) {
  auto& r = a.rest();
  std::vector<std::string> out;
  auto it = std::find(r.begin(), r.end(), name);
  if (it == r.end()) return out;
  auto end = it + 1;
  while (end != r.end() && !end->starts_with("--")) out.push_back(*end++);
  if (out.empty()) throw Error(name + " needs at least one value");
  r.erase(it, end);
  return out;
}

double seconds(uint64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

// ---- record --------------------------------------------------------------------

int cmd_record(Args a) {
  auto out = a.option("-o", "--output");
  bool all = a.flag("--all");
  double duration = a.number("--duration", 0, 0, 1e7);
  double split_mb = a.number("--split-size", 0, 0, 1e7);
  std::string comp = a.option("--compression").value_or("zstd");
  bool foxglove = a.flag("--foxglove");
  a.no_more_options();
  if (!out) throw Error("usage: dockline record -o FILE.mcap [TOPIC ... | --all] [--duration S] [--split-size MB] [--compression zstd|lz4|none] [--foxglove]");
  if (all == !a.rest().empty()) throw Error("record: name topics or give --all (not both)");
  recorder::RecordOptions o;
  o.path = *out;
  for (auto& t : a.rest()) o.topics.push_back(ros_topic_name(t));
  o.compression = mcap::parse_compression(comp);
  o.split_bytes = static_cast<uint64_t>(split_mb * 1e6);
  o.include_local = false;  // this process publishes nothing worth recording
  o.foxglove = foxglove;
  init_runtime("record");
  catch_stop();
  Executor exec("record", Runtime::get().clock());
  recorder::Recording rec(
      o, exec, [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); },
      [](const std::string& i) {
        std::printf("%s\n", i.c_str());
        std::fflush(stdout);
      });
  exec.start_thread();
  std::printf("recording into %s (%s); Ctrl-C to stop\n", o.path.c_str(), comp.c_str());
  std::fflush(stdout);
  int64_t end = duration > 0 ? Clock::steady_ns() + static_cast<int64_t>(duration * 1e9) : INT64_MAX;
  while (!g_stop && Clock::steady_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  exec.stop();
  rec.close();
  uint64_t total = 0, lost = 0;
  for (auto& s : rec.stats()) {
    std::printf("  %s  [%s]  messages=%llu bytes=%llu lost=%llu", s.topic.c_str(), s.type.c_str(),
                (unsigned long long)s.messages, (unsigned long long)s.bytes, (unsigned long long)s.lost);
    if (s.foxglove || s.foxglove_failed)
      std::printf(" foxglove=%llu foxglove_failed=%llu", (unsigned long long)s.foxglove, (unsigned long long)s.foxglove_failed);
    std::printf("\n");
    total += s.messages;
    lost += s.lost;
  }
  auto files = rec.files();
  std::string names;
  for (auto& f : files) names += (names.empty() ? "" : ", ") + f;
  std::printf("recorded messages=%llu topics=%zu lost=%llu files=%s\n", (unsigned long long)total, rec.stats().size(),
              (unsigned long long)lost, names.c_str());
  return 0;
}

// ---- foxglove-bridge -----------------------------------------------------------

int cmd_foxglove_bridge(Args a) {
  foxglove::BridgeOptions o;
  o.ws.address = a.option("--address").value_or("127.0.0.1");
  o.ws.port = static_cast<int>(a.number("--port", 8765, 0, 65535));
  o.ws.client_queue_bytes = static_cast<std::size_t>(a.number("--client-queue", 64, 1, 4096) * 1e6);
  o.foxglove_channels = !a.flag("--no-foxglove-channels");
  a.no_more_options();
  for (auto& t : a.rest()) o.topics.push_back(ros_topic_name(t));
  init_runtime("foxglove-bridge");
  catch_stop();
  Executor exec("foxglove-bridge", Runtime::get().clock());
  foxglove::Bridge bridge(
      o, exec, [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); },
      [](const std::string& i) {
        std::printf("%s\n", i.c_str());
        std::fflush(stdout);
      });
  exec.start_thread();
  std::printf("foxglove bridge on ws://%s:%d (%s); Ctrl-C to stop\n", o.ws.address.c_str(), bridge.port(),
              foxglove::kSubprotocol);
  std::fflush(stdout);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  exec.stop();
  auto st = bridge.stats();
  std::printf("foxglove-bridge channels=%llu clients=%llu sent=%llu dropped=%llu converted=%llu convert_failed=%llu\n",
              (unsigned long long)st.channels, (unsigned long long)st.clients, (unsigned long long)st.sent,
              (unsigned long long)st.dropped, (unsigned long long)st.converted, (unsigned long long)st.convert_failed);
  return 0;
}

// ---- bag -----------------------------------------------------------------------

namespace {

// How one channel's messages are printed by `bag echo`: from the channel's schema.
using Printer = std::function<std::string(std::span<const uint8_t>, bool json, bool full)>;

// A printer through the run-time types of a schema text: `parse` builds them into the set.
template <class Parse>
Printer dynamic_printer(const std::string& where, Parse parse) {
  auto types = std::make_shared<introspection::TypeSet>();
  const introspection::DynType* root = nullptr;
  try {
    root = parse(*types);
  } catch (const introspection::TypeError& e) {
    throw Error(where + ": " + e.what());
  }
  if (auto why = introspection::unsupported_part(*root)) throw Error(where + ": " + *why);
  return [types, root](std::span<const uint8_t> d, bool json, bool full) {
    auto v = introspection::decode(*root, d);
    return json ? introspection::to_json(v) + "\n" : introspection::to_yaml(v, full ? 0 : 16);
  };
}

Printer printer_for(const mcap::Bag& r, const mcap::Channel& c) {
  const mcap::Schema* s = r.schema_of(c);
  const std::string where = r.path() + ": topic " + c.topic;
  if (c.message_encoding == "json")
    return [](std::span<const uint8_t> d, bool, bool) { return std::string(d.begin(), d.end()) + "\n"; };
  if (c.message_encoding != "cdr")
    throw Error(where + ": message encoding '" + c.message_encoding + "' cannot be decoded (cdr and json can)");
  if (!s) throw Error(where + ": a cdr channel without a schema cannot be decoded");
  if (s->encoding == "ros2msg")
    return dynamic_printer(where, [&](introspection::TypeSet& ts) { return introspection::parse_ros2msg(ts, s->name, s->data).root; });
  if (s->encoding == "omgidl") {
    auto it = c.metadata.find("dds_type");
    const reflect::TypeInfo* t = reflect::find_type(it != c.metadata.end() ? it->second : s->name);
    if (!t)  // another writer's type: from the IDL text
      return dynamic_printer(where, [&](introspection::TypeSet& ts) { return introspection::parse_omgidl(ts, s->name, s->data); });
    return [t](std::span<const uint8_t> d, bool json, bool full) {
      auto sample = reflect::deserialize(*t, d);
      return json ? reflect::to_json(*t, sample.get()) + "\n" : reflect::to_yaml(*t, sample.get(), full ? 0 : 16);
    };
  }
  throw Error(where + ": schema encoding '" + s->encoding + "' cannot be decoded (ros2msg and omgidl can)");
}

// rosbag2's `offered_qos_profiles` channel metadata: a YAML list, one profile per
// publisher, the policies as numbers (rmw's enums) or, in newer rosbag2, as names.
struct OfferedQos {
  std::string reliability = "?", durability = "?", history = "?";  // of the first publisher
  int depth = 0;
  std::size_t publishers = 0;
  bool all_reliable = true, all_transient_local = true;  // over every publisher
};

std::optional<OfferedQos> offered_qos(const mcap::Channel& c) {
  auto it = c.metadata.find("offered_qos_profiles");
  if (it == c.metadata.end()) return std::nullopt;
  try {
    YAML::Node list = YAML::Load(it->second);
    if (!list.IsSequence() || list.size() == 0) return std::nullopt;
    auto policy = [](const YAML::Node& p, const char* key, std::initializer_list<const char*> names) -> std::string {
      const YAML::Node v = p[key];
      if (!v || !v.IsScalar()) return "?";
      int k = -1;
      try {
        k = v.as<int>();
      } catch (const YAML::Exception&) {
        return v.Scalar();  // a name already
      }
      std::size_t i = 0;
      for (const char* n : names)
        if (static_cast<int>(i++) == k) return n;
      return "?";
    };
    OfferedQos q;
    q.publishers = list.size();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node p = list[i];
      std::string rel = policy(p, "reliability", {"system_default", "reliable", "best_effort", "unknown", "best_available"});
      std::string dur = policy(p, "durability", {"system_default", "transient_local", "volatile", "unknown", "best_available"});
      q.all_reliable = q.all_reliable && rel == "reliable";
      q.all_transient_local = q.all_transient_local && dur == "transient_local";
      if (i == 0) {
        q.reliability = rel;
        q.durability = dur;
        q.history = policy(p, "history", {"system_default", "keep_last", "keep_all", "unknown"});
        if (p["depth"] && p["depth"].IsScalar()) q.depth = p["depth"].as<int>(0);
      }
    }
    return q;
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

// In dockline's words: "reliable volatile", "reliable transient_local keep_last(10)", "+N
// more" for further publishers; "?" when there is none or it cannot be read.
std::string rosbag2_qos(const mcap::Channel& c) {
  auto q = offered_qos(c);
  if (!q) return "?";
  // rosbag2 records the history of an offered profile as unknown (3): discovery does not
  // carry it. Only a known one is shown.
  std::string out = q->reliability + " " + q->durability;
  if (q->history == "keep_last" || q->history == "keep_all") out += " " + q->history;
  if (q->history == "keep_last" && q->depth > 0) out += "(" + std::to_string(q->depth) + ")";
  if (q->publishers > 1) out += " +" + std::to_string(q->publishers - 1) + " more";
  return out;
}

}  // namespace

int cmd_bag(Args a) {
  if (a.rest().empty())
    throw Error("usage: dockline bag info BAG | bag echo BAG TOPIC [-n N] [--json] [--full] | bag recover FILE [-o OUT]  (BAG: an MCAP file, a rosbag2 directory or its metadata.yaml, or a directory of split files)");
  std::string sub = a.rest()[0];
  a.rest().erase(a.rest().begin());
  if (sub == "echo") {
    const bool json = a.flag("--json");
    const bool full = a.flag("--full");
    const auto count = static_cast<uint64_t>(a.number("-n", 0, 0, 1e12));
    a.no_more_options();
    if (a.rest().size() != 2) throw Error("usage: dockline bag echo BAG TOPIC [-n N] [--json] [--full]");
    mcap::Bag r(a.rest()[0]);
    const std::string topic = a.rest()[1];
    std::map<uint16_t, Printer> printers;
    std::string known;
    for (auto& [id, c] : r.channels()) {
      known += (known.empty() ? "" : ", ") + c.topic;
      if (c.topic == topic) printers[id] = printer_for(r, c);
    }
    if (printers.empty()) throw Error(r.path() + ": no topic " + topic + " (topics: " + (known.empty() ? "none" : known) + ")");
    uint64_t n = 0;
    r.for_each({{topic}, {}, {}}, [&](const mcap::MessageView& m) {
      std::string out;
      try {
        out = printers.at(m.channel->id)(m.data, json, full);
      } catch (const std::exception& e) {
        throw Error(r.path() + ": topic " + topic + " message " + std::to_string(n) + " (sequence " +
                    std::to_string(m.sequence) + ", log time " + std::to_string(m.log_time) + "): " + e.what());
      }
      std::fputs(out.c_str(), stdout);
      if (!json) std::fputs("---\n", stdout);
      return ++n < count || count == 0;
    });
    std::fflush(stdout);
    return 0;
  }
  if (sub == "info") {
    a.no_more_options();
    if (a.rest().size() != 1) throw Error("usage: dockline bag info BAG");
    mcap::Bag r(a.rest()[0]);
    auto& st = r.statistics();
    std::set<std::string> comps;
    uint64_t csize = 0, usize = 0;
    for (auto& c : r.chunks()) {
      comps.insert(c.compression.empty() ? "none" : c.compression);
      csize += c.compressed_size;
      usize += c.uncompressed_size;
    }
    std::string comp;
    for (auto& c : comps) comp += (comp.empty() ? "" : ",") + c;
    double dur = st.message_count ? seconds(st.message_end_time - st.message_start_time) : 0;
    std::printf("file:         %s\n", r.path().c_str());
    if (r.files().size() > 1 || r.files().front() != r.path()) {
      std::printf("files:        %zu\n", r.files().size());
      for (auto& f : r.files()) std::printf("  %s\n", f.c_str());
    }
    std::printf("size:         %llu bytes (%.1f MB)\n", (unsigned long long)r.file_size(), static_cast<double>(r.file_size()) / 1e6);
    std::printf("summary:      %s\n", r.has_summary() ? "yes (indexed)" : "no (read by a linear scan)");
    std::printf("duration:     %.3f s\n", dur);
    std::printf("start:        %.9f\nend:          %.9f\n", seconds(st.message_start_time), seconds(st.message_end_time));
    std::printf("messages:     %llu\n", (unsigned long long)st.message_count);
    std::printf("chunks:       %u\n", st.chunk_count);
    std::printf("compression:  %s (%.1f MB in chunks, %.1f MB uncompressed)\n", comp.empty() ? "none" : comp.c_str(),
                static_cast<double>(csize) / 1e6, static_cast<double>(usize) / 1e6);
    std::printf("topics:       %zu\n", r.channels().size());
    for (auto& [id, c] : r.channels()) {
      auto* s = r.schema_of(c);
      uint64_t n = st.channel_message_counts.count(id) ? st.channel_message_counts.at(id) : 0;
      // A rate needs time between messages: a bag whose messages share one timestamp has none.
      char rate[32] = "n/a";
      if (dur > 0) std::snprintf(rate, sizeof rate, "%.2f Hz", static_cast<double>(n) / dur);
      auto q = c.metadata.find("qos");
      std::string qos = q != c.metadata.end() ? q->second : rosbag2_qos(c);
      std::printf("  %s  [%s]  count=%llu  rate=%s  encoding=%s  qos=%s\n", c.topic.c_str(),
                  s ? s->name.c_str() : (c.schema_id == 0 ? "no schema" : "?"), (unsigned long long)n, rate,
                  c.message_encoding.c_str(), qos.c_str());
    }
    std::printf("attachments:  %zu\n", r.attachments().size());
    for (auto& at : r.attachments())
      std::printf("  %s  [%s]  %llu bytes  log_time=%.9f\n", at.name.c_str(), at.media_type.c_str(),
                  (unsigned long long)at.data_size, seconds(at.log_time));
    std::printf("metadata:     %zu\n", r.metadata().size());
    for (auto& md : r.metadata()) {
      std::string kv;
      for (auto& [k, v] : md.metadata) kv += "  " + k + "=" + v;
      std::printf("  %s%s\n", md.name.c_str(), kv.c_str());
    }
    return 0;
  }
  if (sub == "recover") {
    auto out = a.option("-o", "--output");
    a.no_more_options();
    if (a.rest().size() != 1) throw Error("usage: dockline bag recover FILE [-o OUT]");
    std::string in = a.rest()[0];
    std::string dst = out.value_or(std::filesystem::path(in).replace_extension("").string() + ".recovered.mcap");
    if (std::filesystem::exists(dst) && std::filesystem::equivalent(in, dst))
      throw Error("recover: output " + dst + " is the input file");
    auto res = mcap::recover(in, dst);
    if (!res.stopped_because.empty()) std::printf("stopped at: %s\n", res.stopped_because.c_str());
    std::printf("recovered chunks=%llu messages=%llu attachments=%llu metadata=%llu valid_bytes=%llu of %llu into %s\n",
                (unsigned long long)res.chunks, (unsigned long long)res.messages, (unsigned long long)res.attachments,
                (unsigned long long)res.metadata, (unsigned long long)res.valid_until,
                (unsigned long long)std::filesystem::file_size(in), dst.c_str());
    return 0;
  }
  throw Error("unknown bag command '" + sub + "' (info, echo, recover)");
}

// ---- play ----------------------------------------------------------------------

namespace {

// What `play` republishes a channel with: dockline's recorded profile; else rosbag2's
// offered profiles as rosbag2 plays them (reliable only if every recorded publisher was,
// transient-local only if every one was); else reliable, volatile, keep last 10.
QosSpec qos_from_metadata(const mcap::Channel& c) {
  QosSpec q{QosProfile::ReliableState, 0};
  if (auto it = c.metadata.find("qos_profile"); it != c.metadata.end()) {
    parse_profile(it->second, &q.profile);
    if (auto d = c.metadata.find("qos_depth"); d != c.metadata.end()) q.depth = std::max(0, std::atoi(d->second.c_str()));
  } else if (auto o = offered_qos(c)) {
    q.profile = !o->all_reliable        ? QosProfile::SensorData
                : o->all_transient_local ? QosProfile::Latched
                : o->history == "keep_all" ? QosProfile::Command
                                           : QosProfile::ReliableState;
    if (o->history == "keep_last" && o->depth > 0) q.depth = o->depth;
  }
  return q;
}

void progress(double done_s, double total_s, uint64_t n) {
  const int w = 40;
  double f = total_s > 0 ? std::clamp(done_s / total_s, 0.0, 1.0) : 1.0;
  int k = static_cast<int>(f * w);
  std::fprintf(stderr, "\r[%.*s%*s] %6.1f / %.1f s  %llu msgs", k, "========================================", w - k, "",
               done_s, total_s, (unsigned long long)n);
}

}  // namespace

int cmd_play(Args a) {
  double rate = a.number("--rate", 1.0, 1e-3, 1e3);
  bool loop = a.flag("--loop");
  auto topics = list_option(a, "--topics");
  double start = a.number("--start", 0, 0, 1e9);
  double duration = a.number("--duration", 0, 0, 1e9);
  double wait = a.number("--wait-for-readers", 0, 0, 3600);
  bool quiet = a.flag("--no-progress");
  a.no_more_options();
  if (a.rest().size() != 1)
    throw Error("usage: dockline play BAG [--rate R] [--loop] [--topics T ...] [--start S] [--duration S] [--wait-for-readers S]");
  mcap::Bag r(a.rest()[0]);
  for (auto& t : topics) t = ros_topic_name(t);
  init_runtime("play");
  catch_stop();
  std::map<uint16_t, std::unique_ptr<recorder::RawWriter>> writers;
  std::string clock_topic = topics::kClock.name;
  for (auto& [id, c] : r.channels()) {
    if (!topics.empty() && std::find(topics.begin(), topics.end(), c.topic) == topics.end()) continue;
    if (c.topic == clock_topic) continue;  // we publish our own clock from the log time
    auto* s = r.schema_of(c);
    auto it = c.metadata.find("dds_type");
    const std::string type = it != c.metadata.end() ? it->second : (s ? s->name : "");
    const reflect::TypeInfo* t = reflect::find_type(type);
    if (c.message_encoding != "cdr" || type.empty()) {
      std::fprintf(stderr, "warning: %s: %s (encoding %s): only CDR messages of a named type are played\n", c.topic.c_str(),
                   type.empty() ? "no schema" : type.c_str(), c.message_encoding.c_str());
      continue;
    }
    QosSpec q = qos_from_metadata(c);
    try {
      if (t) {
        writers[id] = std::make_unique<recorder::RawWriter>(c.topic, t->desc, q);
      } else {
        // A type dockline does not know (a ROS 2 bag's std_msgs/msg/String): under ROS 2's
        // DDS name for it, the recorded bytes as they are.
        const std::string dds = s && s->encoding == "ros2msg" ? to_dds_type(type) : type;
        writers[id] = std::make_unique<recorder::RawWriter>(c.topic, dds, q);
        std::printf("%s: %s, played as the DDS type %s (not checked by dockline)\n", c.topic.c_str(), type.c_str(), dds.c_str());
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "warning: %s: not played: %s\n", c.topic.c_str(), e.what());
    }
  }
  if (writers.empty()) throw Error(r.path() + ": nothing to play");
  Publisher<topics::m::Clock> clock(clock_topic, topics::kClock.qos);
  if (wait > 0)
    for (auto& [id, w] : writers)
      if (!w->wait_for_readers(1, wait))
        std::fprintf(stderr, "warning: %s: no reader after %.0f s\n", r.channels().at(id).topic.c_str(), wait);
  auto& st = r.statistics();
  mcap::ReadOptions ro;
  ro.topics = topics;
  uint64_t t0 = st.message_start_time + static_cast<uint64_t>(start * 1e9);
  ro.start_ns = t0;
  if (duration > 0) ro.end_ns = t0 + static_cast<uint64_t>(duration * 1e9);
  uint64_t t_end = ro.end_ns ? std::min(*ro.end_ns, st.message_end_time) : st.message_end_time;
  double total_s = t_end > t0 ? seconds(t_end - t0) : 0;
  bool bar = !quiet && isatty(2);
  uint64_t played = 0, failed = 0;
  auto publish_clock = [&](uint64_t t) {
    auto m = make_msg<topics::m::Clock>();
    m->time_ns = static_cast<int64_t>(t);
    m->rate = rate;
    clock.publish(m);
  };
  do {
    int64_t wall0 = Clock::steady_ns();
    int64_t last_bar = 0;
    r.for_each(ro, [&](const mcap::MessageView& m) {
      auto w = writers.find(m.channel->id);
      if (w == writers.end()) return true;
      int64_t due = wall0 + static_cast<int64_t>(static_cast<double>(m.log_time - t0) / rate);
      // Between messages the clock keeps ticking (10 ms of wall time), so sim-time
      // timers of listening components fire on recorded time.
      while (!g_stop) {
        int64_t now = Clock::steady_ns();
        if (now >= due) break;
        publish_clock(t0 + static_cast<uint64_t>(static_cast<double>(now - wall0) * rate));
        std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(due - now, 10'000'000)));
      }
      if (g_stop) return false;
      publish_clock(m.log_time);
      if (w->second->write(m.data)) ++played;
      else ++failed;
      if (bar && Clock::steady_ns() - last_bar > 100'000'000) {
        last_bar = Clock::steady_ns();
        progress(seconds(m.log_time - t0), total_s, played);
      }
      return true;
    });
    if (bar) {
      progress(total_s, total_s, played);
      std::fputc('\n', stderr);
    }
  } while (loop && !g_stop);
  std::printf("played messages=%llu failed=%llu topics=%zu\n", (unsigned long long)played, (unsigned long long)failed,
              writers.size());
  return failed ? 1 : 0;
}

// ---- bench record ----------------------------------------------------------------

namespace {

using Image = topics::m::Image;
using Sonar = topics::m::SonarImage;
constexpr uint32_t kCamW = 3384, kCamH = 2710;  // 9,170,640 bytes mono8

template <class T>
class Pool {
 public:
  explicit Pool(std::vector<std::shared_ptr<T>> m) : msgs_(std::move(m)) {}
  std::shared_ptr<T> next() {
    while (true) {
      for (auto& m : msgs_)
        if (m.use_count() == 1) return m;
      std::this_thread::yield();
    }
  }

 private:
  std::vector<std::shared_ptr<T>> msgs_;
};

std::shared_ptr<Image> camera_frame(int k) {
  auto m = make_msg<Image>();
  set_string(m->header.frame_id, "camera");
  set_string(m->encoding, "mono8");
  m->width = kCamW;
  m->height = kCamH;
  m->step = kCamW;
  auto* d = seq_resize(m->data, static_cast<std::size_t>(kCamW) * kCamH);
  for (std::size_t i = 0; i < m->data._length; i += 64) d[i] = static_cast<uint8_t>(i / 64 + k);
  return m;
}

std::shared_ptr<Sonar> sonar_ping() {
  auto m = make_msg<Sonar>();
  set_string(m->header.frame_id, "fls");
  m->n_beams = 512;
  m->n_bins = 500;
  std::vector<float> az(512), rg(500);
  for (int i = 0; i < 512; ++i) az[i] = static_cast<float>(-0.65 + 1.3 * i / 511);
  for (int i = 0; i < 500; ++i) rg[i] = static_cast<float>(0.5 + 0.1 * i);
  seq_assign(m->beam_azimuths, std::span<const float>(az));
  seq_assign(m->ranges, std::span<const float>(rg));
  auto* d = seq_resize(m->data, 512 * 500);
  for (int i = 0; i < 512 * 500; ++i) d[i] = static_cast<uint8_t>(i * 7);
  return m;
}

// The source process: camera at `cam_hz` and sonar at `sonar_hz` for `duration` s
// (cam_hz 0: camera frames back to back, no sonar). Prints what it sent.
int run_source(const std::string& ns, double duration, double cam_hz, double sonar_hz) {
  init_runtime("bench record source");
  // At the rated load the camera's own QoS (bulk: reliable, keep last 2). Flat out, a
  // keep-last writer would overwrite frames the recorder has not acknowledged yet (Cyclone
  // sends a GAP, which no reader counts as lost), so that phase uses reliable keep-all:
  // the writer then waits for the recorder, and the rate is what the recorder sustains.
  QosSpec cam_qos = cam_hz > 0 ? topics::kCameraImage.qos : QosSpec{QosProfile::Command, 8};
  Publisher<Image> cam(topic_in(ns, topics::kCameraImage), cam_qos);
  Publisher<Sonar> sonar(topic_in(ns, topics::kSonarImage), topics::kSonarImage.qos);
  if (!cam.wait_for_readers(1, 30) || !sonar.wait_for_readers(1, 30)) throw Error("bench record: recorder not matched");
  Pool<Image> frames({camera_frame(0), camera_frame(1), camera_frame(2)});
  Pool<Sonar> pings({sonar_ping(), sonar_ping(), sonar_ping()});
  std::printf("ready\n");
  std::fflush(stdout);
  uint64_t cam_sent = 0, sonar_sent = 0, cam_failed = 0, sonar_failed = 0;
  int64_t start = Clock::steady_ns(), end = start + static_cast<int64_t>(duration * 1e9);
  int64_t cam_next = start, sonar_next = start;
  while (true) {
    int64_t now = Clock::steady_ns();
    if (now >= end) break;
    if (cam_hz <= 0 || now >= cam_next) {
      auto f = frames.next();
      f->frame_count = cam_sent + cam_failed;
      f->header.stamp_ns = dds_time();
      (cam.publish(f) ? cam_sent : cam_failed)++;
      cam_next += cam_hz > 0 ? static_cast<int64_t>(1e9 / cam_hz) : 0;
      continue;
    }
    if (sonar_hz > 0 && now >= sonar_next) {
      auto p = pings.next();
      p->ping_number = sonar_sent + sonar_failed;
      p->header.stamp_ns = dds_time();
      (sonar.publish(p) ? sonar_sent : sonar_failed)++;
      sonar_next += static_cast<int64_t>(1e9 / sonar_hz);
      continue;
    }
    int64_t next = std::min(cam_next, sonar_hz > 0 ? sonar_next : cam_next);
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::max<int64_t>(0, std::min(next, end) - Clock::steady_ns())));
  }
  std::printf("source camera_sent=%llu camera_failed=%llu sonar_sent=%llu sonar_failed=%llu\n",
              (unsigned long long)cam_sent, (unsigned long long)cam_failed, (unsigned long long)sonar_sent,
              (unsigned long long)sonar_failed);
  std::fflush(stdout);
  return 0;
}

struct SourceResult {
  unsigned long long cam_sent = 0, cam_failed = 0, sonar_sent = 0, sonar_failed = 0;
};

// Starts this binary as the source; returns its counts once it has finished.
SourceResult spawn_source(const std::string& ns, double duration, double cam_hz, double sonar_hz) {
  bringup::SpawnOptions so;
  so.argv = {self_exe(), "bench", "record", "--source", "--ns", ns, "--duration", fmt("%g", duration),
             "--camera-rate", fmt("%g", cam_hz), "--sonar-rate", fmt("%g", sonar_hz)};
  so.out = bringup::Stream::Pipe;
  const bringup::Child child = bringup::spawn(so);
  FILE* in = fdopen(child.out_fd, "r");
  char line[512];
  SourceResult r;
  bool got = false;
  while (std::fgets(line, sizeof line, in))
    if (std::sscanf(line, "source camera_sent=%llu camera_failed=%llu sonar_sent=%llu sonar_failed=%llu", &r.cam_sent,
                    &r.cam_failed, &r.sonar_sent, &r.sonar_failed) == 4)
      got = true;
  fclose(in);
  bringup::wait_child(child.pid);
  if (!got) throw Error("bench record: the source process gave no result");
  return r;
}

// The MCAP writer alone: 9 MB frames from memory into a file, compression off, close included.
double writer_mbps(const std::string& path, double seconds_) {
  auto f = camera_frame(0);
  auto bytes = recorder::serialize_sample(MsgTraits<Image>::descriptor(), f.get());
  mcap::WriterOptions o;
  o.compression = mcap::Compression::None;
  int64_t t0 = Clock::steady_ns();
  uint64_t n = 0;
  {
    mcap::Writer w(path, o);
    auto* t = reflect::find_type("Image_");
    uint16_t ch = w.add_channel(w.add_schema(t->dds_name, "omgidl", t->idl_schema), topic_in("bench", topics::kCameraImage), "cdr");
    while (Clock::steady_ns() - t0 < static_cast<int64_t>(seconds_ * 1e9)) {
      w.write(ch, static_cast<uint32_t>(n), static_cast<uint64_t>(dds_time()), static_cast<uint64_t>(dds_time()), bytes);
      ++n;
    }
    w.close();
  }
  double s = static_cast<double>(Clock::steady_ns() - t0) * 1e-9;
  std::filesystem::remove(path);
  return static_cast<double>(n * bytes.size()) / s / 1e6;
}

}  // namespace

int bench_record(Args& a) {
  if (a.flag("--source")) {
    auto ns = a.option("--ns");
    double d = a.number("--duration", 10, 0.1, 3600);
    double c = a.number("--camera-rate", 4, 0, 1000);
    double s = a.number("--sonar-rate", 15, 0, 1000);
    if (!ns) throw Error("--ns needed");
    return run_source(*ns, d, c, s);
  }
  double duration = a.number("--duration", 10, 1, 3600);
  double max_duration = a.number("--max-duration", 5, 1, 3600);
  std::string dir = a.option("--dir").value_or(std::filesystem::temp_directory_path().string());
  a.no_more_options();
  init_runtime("bench record");
  std::string ns = "bench_rec_" + std::to_string(getpid());
  const std::string cam_topic = topic_in(ns, topics::kCameraImage), sonar_topic = topic_in(ns, topics::kSonarImage);
  std::string file = dir + "/" + ns + ".mcap";
  recorder::RecordOptions o;
  o.path = file;
  o.topics = {cam_topic, sonar_topic};
  o.compression = mcap::Compression::None;
  Executor exec("bench-record", Runtime::get().clock());
  recorder::Recording rec(o, exec, [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); });
  exec.start_thread();
  auto counts = [&] {
    std::map<std::string, recorder::TopicStats> m;
    for (auto& s : rec.stats()) m[s.topic] = s;
    return m;
  };
  auto wait_drained = [&](uint64_t cam, uint64_t sonar) {
    for (int i = 0; i < 1000; ++i) {  // at most 10 s after the source finished
      auto c = counts();
      if (c[cam_topic].messages >= cam && c[sonar_topic].messages >= sonar) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  // Phase 1: the rated load, 4 Hz camera + 15 Hz sonar.
  auto r1 = spawn_source(ns, duration, 4, 15);
  wait_drained(r1.cam_sent, r1.sonar_sent);
  auto c1 = counts();
  // Phase 2: camera frames as fast as the source can publish; the recorder must keep up.
  int64_t t2 = Clock::steady_ns();
  auto r2 = spawn_source(ns, max_duration, 0, 0);
  wait_drained(r1.cam_sent + r2.cam_sent, r1.sonar_sent);
  double s2 = static_cast<double>(Clock::steady_ns() - t2) * 1e-9;
  exec.stop();
  rec.close();
  auto c2 = counts();
  uint64_t cam_rec2 = c2[cam_topic].messages - c1[cam_topic].messages;
  uint64_t bytes2 = c2[cam_topic].bytes - c1[cam_topic].bytes;
  // Sustained rate: phase-2 bytes in the file over the phase's log-time span (first to
  // last recorded frame, read back from the file), so start-up and drain do not count.
  double span = 0;
  {
    mcap::Reader rd(file);
    uint64_t first = 0, last = 0, k = 0;
    rd.for_each({{cam_topic}, {}, {}}, [&](const mcap::MessageView& m) {
      if (k++ == c1[cam_topic].messages) first = m.log_time;  // the first frame of phase 2
      last = m.log_time;
      return true;
    });
    if (last > first) span = seconds(last - first);
  }
  std::filesystem::remove(file);
  double mbps = span > 0 && cam_rec2 > 1 ? static_cast<double>(bytes2) * (static_cast<double>(cam_rec2 - 1) / cam_rec2) / span / 1e6 : 0;
  double rated_mbps = c1[cam_topic].bytes / 1e6 / duration + c1[sonar_topic].bytes / 1e6 / duration;
  uint64_t cam_sent = r1.cam_sent + r2.cam_sent, sonar_sent = r1.sonar_sent;
  uint64_t cam_recorded = c2[cam_topic].messages, sonar_recorded = c2[sonar_topic].messages;
  uint64_t lost = (cam_sent > cam_recorded ? cam_sent - cam_recorded : 0) +
                  (sonar_sent > sonar_recorded ? sonar_sent - sonar_recorded : 0) + r1.cam_failed + r1.sonar_failed +
                  r2.cam_failed;
  double wmbps = writer_mbps(dir + "/" + ns + "_writer.mcap", 3);
  std::printf("phase1 rated: camera %llu/%llu sonar %llu/%llu in %.0f s (%.1f MB/s); phase2 max: %llu frames, %.1f s wall\n",
              (unsigned long long)c1[cam_topic].messages, (unsigned long long)r1.cam_sent,
              (unsigned long long)c1[sonar_topic].messages, (unsigned long long)r1.sonar_sent, duration, rated_mbps,
              (unsigned long long)cam_rec2, s2);
  std::printf("bench-record camera_sent=%llu camera_recorded=%llu sonar_sent=%llu sonar_recorded=%llu lost=%llu MBps=%.1f "
              "rated_MBps=%.1f writer_MBps=%.1f recorder_lost=%llu\n",
              (unsigned long long)cam_sent, (unsigned long long)cam_recorded, (unsigned long long)sonar_sent,
              (unsigned long long)sonar_recorded, (unsigned long long)lost, mbps, rated_mbps, wmbps,
              (unsigned long long)rec.lost());
  return lost ? 1 : 0;
}

}  // namespace dockline::cli
