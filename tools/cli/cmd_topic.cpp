// topic list/info/echo/hz and node list: introspection from the DDS built-in
// topics and from heartbeats, with no daemon and no cache.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/graph.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/introspection/discovered_topic.hpp"
#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/recorder/raw_cdr.hpp"
#include "dockline/reflect.hpp"
#include "dockline/topics.hpp"
#include "topic_pub.hpp"

namespace dockline::cli {

namespace {

std::atomic<bool> g_stop{false};
void on_stop(int) { g_stop = true; }
void catch_stop() {
  signal(SIGINT, on_stop);
  signal(SIGTERM, on_stop);
}

// Discovery is asynchronous: give it a moment (SPDP + SEDP on loopback are fast).
constexpr double kSettle = 1.5;

std::string where(const EndpointInfo& e) {
  return e.participant.host + "/" + e.participant.process + "[" + std::to_string(e.participant.pid) + "]";
}

// Finds a writer of the topic and, when dockline is compiled with its type (and
// `discovered` is not asked for), that type's reflection; errors if there is no writer.
std::pair<EndpointInfo, const reflect::TypeInfo*> resolve_topic(Graph& g, const std::string& topic, double wait,
                                                                bool discovered = false) {
  auto w = g.wait_for_writer(topic, wait);
  if (!w) throw Error("no writer of " + topic + " seen within " + std::to_string(static_cast<int>(wait)) +
                      " s (check ROS_DOMAIN_ID and CYCLONEDDS_URI; `dockline topic list`)");
  return {*w, discovered ? nullptr : reflect::find_type(w->type)};
}

// A reader for a type dockline is not compiled with, from the writer's announced type
// information (see components/introspection).
std::unique_ptr<introspection::DiscoveredReader> discovered_reader(const std::string& topic, const EndpointInfo& w,
                                                                   double wait) {
  auto qos = make_qos(reader_qos_for(w));
  return std::make_unique<introspection::DiscoveredReader>(Runtime::get().participant(), to_dds_topic(topic),
                                                           qos.get(), wait, topic);
}

// echo through the discovered type: takes serialized samples and decodes them.
int echo_discovered(const std::string& topic, const EndpointInfo& w, long count, bool json, bool full, double wait) {
  auto rd = discovered_reader(topic, w, wait);
  catch_stop();
  long got = 0;
  while (!g_stop && !(count && got >= count)) {
    for (const auto& bytes : rd->take(0.1)) {
      if (count && got >= count) break;
      introspection::Value v;
      try {
        v = introspection::decode(rd->type(), bytes);
      } catch (const std::exception& e) {
        // Cyclone has already checked the sample against the same type: a failure here is a
        // limit of the decoder, and every further sample would fail alike.
        throw Error(topic + " (type " + rd->type_name() + "): cannot decode a sample: " + e.what());
      }
      std::string out = json ? introspection::to_json(v) : introspection::to_yaml(v, full ? 0 : 16);
      std::fputs(out.c_str(), stdout);
      std::fputs(json ? "\n" : "---\n", stdout);
      std::fflush(stdout);
      ++got;
    }
  }
  return 0;
}

}  // namespace

int cmd_topic(Args a) {
  if (a.rest().empty()) throw Error("usage: dockline topic list|info|echo|hz|pub ...");
  std::string sub = a.rest()[0];
  a.rest().erase(a.rest().begin());
  init_runtime("topic " + sub);
  Graph g;
  if (sub == "list") {
    bool verbose = a.flag("-v");
    bool all = a.flag("--all");
    a.no_more_options();
    g.refresh(kSettle);
    struct Row {
      std::string type;
      int w = 0, r = 0;
      std::set<std::string> qos, hosts;
    };
    std::map<std::string, Row> rows;
    for (auto& e : g.endpoints()) {
      if (!all && !e.topic.starts_with("rt/")) continue;  // like `ros2 topic list`
      auto& r = rows[e.topic];
      r.type = e.type;
      (e.writer ? r.w : r.r)++;
      r.qos.insert(std::string(e.writer ? "W " : "R ") + e.qos);
      r.hosts.insert(where(e));
    }
    for (auto& [t, r] : rows) {
      if (!verbose) {
        std::printf("%s\n", from_dds_topic(t).c_str());
        continue;
      }
      std::printf("%s  [%s]  writers=%d readers=%d\n", from_dds_topic(t).c_str(), r.type.c_str(), r.w, r.r);
      for (auto& q : r.qos) std::printf("    qos %s\n", q.c_str());
      for (auto& h : r.hosts) std::printf("    on  %s\n", h.c_str());
    }
    return 0;
  }
  if (sub == "info") {
    a.no_more_options();
    if (a.rest().size() != 1) throw Error("usage: dockline topic info TOPIC");
    std::string topic = ros_topic_name(a.rest()[0]);
    g.refresh(kSettle);
    std::string dds = to_dds_topic(topic);
    int n = 0;
    for (auto& e : g.endpoints()) {
      if (e.topic != dds) continue;
      if (n++ == 0) {
        std::printf("topic: %s (DDS %s)\ntype:  %s\n", topic.c_str(), dds.c_str(), e.type.c_str());
        if (auto* t = reflect::find_type(e.type)) std::printf("       %s\n", t->ros_name);
      }
      std::printf("  %s  %s  qos: %s\n", e.writer ? "writer" : "reader", where(e).c_str(), e.qos.c_str());
    }
    if (n == 0) {
      std::printf("%s: no writers or readers\n", topic.c_str());
      return 1;
    }
    return 0;
  }
  if (sub == "echo") {
    bool json = a.flag("--json");
    long count = static_cast<long>(a.number("-n", 0, 0, 1e9));
    double wait = a.number("--wait", 10, 0, 3600);
    bool full = a.flag("--full");
    // Decode from the discovered type even for dockline's own types (prints the same).
    bool discovered = a.flag("--discovered");
    a.no_more_options();
    if (a.rest().size() != 1)
      throw Error("usage: dockline topic echo TOPIC [-n N] [--json] [--full] [--wait S] [--discovered]");
    std::string topic = ros_topic_name(a.rest()[0]);
    auto [w, type] = resolve_topic(g, topic, wait, discovered);
    // dockline's own types go through the compiled reflection: no type lookup round trip,
    // and it works with peers that do not answer type lookups. Any other type is decoded
    // from the type information its writer announces.
    if (!type) return echo_discovered(topic, w, count, json, full, wait);
    catch_stop();
    std::mutex m;
    std::condition_variable cv;
    long got = 0;
    Executor exec("echo", Runtime::get().clock());
    GenericSubscription s(topic, type->desc, reader_qos_for(w), exec, [&](const std::shared_ptr<const void>& p) {
      std::string out = json ? reflect::to_json(*type, p.get()) : reflect::to_yaml(*type, p.get(), full ? 0 : 16);
      std::lock_guard lk(m);
      if (count && got >= count) return;
      std::fputs(out.c_str(), stdout);
      std::fputs(json ? "\n" : "---\n", stdout);
      std::fflush(stdout);
      ++got;
      cv.notify_all();
    });
    exec.start_thread();
    std::unique_lock lk(m);
    while (!g_stop && !(count && got >= count)) cv.wait_for(lk, std::chrono::milliseconds(100));
    lk.unlock();
    exec.stop();
    return 0;
  }
  if (sub == "pub") {
    const double rate = a.number("--rate", 1.0, 1e-3, 1e4);
    const auto count = static_cast<long>(a.number("-n", 0, 0, 1e12));
    const bool once = a.flag("--once");
    const double wait = a.number("--wait", 2.0, 0, 3600);
    auto type_name = a.option("--type");
    auto qos_name = a.option("--qos");
    a.no_more_options();
    const char* usage =
        "usage: dockline topic pub TOPIC 'YAML' [--type T] [--rate HZ] [-n N | --once] [--qos PROFILE] [--wait S]";
    if (a.rest().size() != 2) throw Error(usage);
    const std::string topic = ros_topic_name(a.rest()[0]);
    // The type: given, or that of a reader or writer of the topic already on the graph.
    const reflect::TypeInfo* type = nullptr;
    if (type_name) {
      type = reflect::find_type(*type_name);
      if (!type) throw Error("topic pub: '" + *type_name + "' is not a dockline type (dockline_msgs: idl/dockline_msgs/*.idl)");
    } else {
      g.refresh(wait);
      for (const auto& e : g.endpoints())
        if (e.topic == to_dds_topic(topic)) type = reflect::find_type(e.type);
      if (!type)
        throw Error("topic pub: no reader or writer of " + topic + " of a dockline type seen within " +
                    std::to_string(static_cast<int>(wait)) + " s; give its type with --type");
    }
    YAML::Node y;
    try {
      y = YAML::Load(a.rest()[1]);
    } catch (const YAML::Exception& e) {
      throw Error("topic pub: the message is not YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ", column " +
                  std::to_string(e.mark.column + 1) + ")");
    }
    auto sample = sample_from_yaml(*type, y);
    const auto bytes = recorder::serialize_sample(type->desc, sample.get());
    QosSpec q{QosProfile::ReliableState, 10};
    if (qos_name && !parse_profile(*qos_name, &q.profile)) throw Error("topic pub: unknown QoS profile '" + *qos_name + "'");
    recorder::RawWriter w(topic, type->desc, q);
    // Like `ros2 topic pub --wait-matching-subscriptions`: a reader matched first, if one comes.
    if (wait > 0 && !w.wait_for_readers(1, wait))
      std::fprintf(stderr, "topic pub: no reader of %s after %.1f s; publishing anyway\n", topic.c_str(), wait);
    catch_stop();
    const long n = once ? 1 : count;
    long sent = 0;
    const std::string text = reflect::to_yaml(*type, sample.get());
    auto next = std::chrono::steady_clock::now();
    while (!g_stop && (n == 0 || sent < n)) {
      if (!w.write(bytes)) throw Error("topic pub: DDS refused the sample on " + topic);
      ++sent;
      std::printf("publishing #%ld: %s\n%s", sent, type->ros_name, text.c_str());
      std::fflush(stdout);
      if (n != 0 && sent >= n) break;
      next += std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate));
      while (!g_stop && std::chrono::steady_clock::now() < next) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // Reliable samples are delivered before the writer goes, or we say they were not: on
    // a lossy link a command that no reader acknowledged is a failure, not "published".
    const dds_return_t acked = dds_wait_for_acks(w.writer(), DDS_SECS(5));
    std::printf("published %ld\n", sent);
    dds_publication_matched_status_t ms{};
    dds_get_publication_matched_status(w.writer(), &ms);
    if (ms.total_count == 0) {
      // No reader matched at any time (no subscriber, or a link that is down): say so, as a
      // failure. (A reader that matched and has gone since, having taken its samples, is fine.)
      std::fprintf(stderr, "topic pub: %s: no reader matched: the %ld sample(s) reached no one\n", topic.c_str(), sent);
      return 1;
    }
    if (acked == DDS_RETCODE_TIMEOUT) {
      std::fprintf(stderr, "topic pub: %s: not every sample was acknowledged by the %u matched reader(s) within 5 s\n",
                   topic.c_str(), w.matched_readers());
      return 1;
    }
    return 0;
  }
  if (sub == "hz") {
    double window = a.number("--window", 0, 0, 3600);
    long count = static_cast<long>(a.number("-n", 0, 0, 1e9));
    double wait = a.number("--wait", 10, 0, 3600);
    a.no_more_options();
    if (a.rest().size() != 1) throw Error("usage: dockline topic hz TOPIC [--window S] [-n REPORTS]");
    std::string topic = ros_topic_name(a.rest()[0]);
    auto [w, type] = resolve_topic(g, topic, wait);
    catch_stop();
    // Measured in C++ at arrival (ros2 topic hz under-reports camera rates in Python).
    std::mutex m;
    std::vector<int64_t> stamps;
    Executor exec("hz", Runtime::get().clock());
    std::unique_ptr<GenericSubscription> s;
    std::unique_ptr<introspection::DiscoveredReader> rd;
    std::thread taker;
    std::atomic<bool> done{false};
    if (type) {
      s = std::make_unique<GenericSubscription>(topic, type->desc, reader_qos_for(w), exec,
                                                [&](const std::shared_ptr<const void>&) {
                                                  std::lock_guard lk(m);
                                                  stamps.push_back(Clock::steady_ns());
                                                });
      exec.start_thread();
    } else {  // a type dockline does not know: count its serialized samples
      rd = discovered_reader(topic, w, wait);
      taker = std::thread([&] {
        while (!done)
          for (std::size_t i = rd->take(0.1).size(); i > 0; --i) {
            std::lock_guard lk(m);
            stamps.push_back(Clock::steady_ns());
          }
      });
    }
    long reports = 0;
    while (!g_stop && !(count && reports >= count)) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      std::lock_guard lk(m);
      if (window > 0) {
        int64_t cut = Clock::steady_ns() - static_cast<int64_t>(window * 1e9);
        stamps.erase(stamps.begin(), std::lower_bound(stamps.begin(), stamps.end(), cut));
      }
      if (stamps.size() < 2) {
        std::printf("%s: no new messages\n", topic.c_str());
        std::fflush(stdout);
        ++reports;
        continue;
      }
      std::vector<double> dt;
      for (std::size_t i = 1; i < stamps.size(); ++i) dt.push_back(static_cast<double>(stamps[i] - stamps[i - 1]) * 1e-9);
      double mean = 0;
      for (double d : dt) mean += d;
      mean /= static_cast<double>(dt.size());
      double var = 0;
      for (double d : dt) var += (d - mean) * (d - mean);
      double sd = std::sqrt(var / static_cast<double>(dt.size()));
      auto [mn, mx] = std::minmax_element(dt.begin(), dt.end());
      std::printf("%s: rate=%.3f Hz min=%.4f s max=%.4f s std=%.5f s window=%zu lost=%llu\n", topic.c_str(),
                  1.0 / mean, *mn, *mx, sd, stamps.size(),
                  static_cast<unsigned long long>(s ? s->counters().dropped.load() : 0));
      std::fflush(stdout);
      ++reports;
    }
    exec.stop();
    done = true;
    if (taker.joinable()) taker.join();
    return 0;
  }
  throw Error("unknown topic command '" + sub + "' (list, info, echo, hz, pub)");
}

int cmd_node(Args a) {
  bool verbose = a.flag("-v");
  a.no_more_options();
  if (a.rest().empty() || a.rest()[0] != "list") throw Error("usage: dockline node list [-v]");
  init_runtime("node list");
  std::mutex m;
  std::map<std::string, std::shared_ptr<const topics::m::Heartbeat>> nodes;
  Executor exec("node", Runtime::get().clock());
  Subscription<topics::m::Heartbeat> s(topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec,
                                       [&](const MsgPtr<topics::m::Heartbeat>& h) {
                                         std::lock_guard lk(m);
                                         nodes[std::string(get_string(h->node))] = h;
                                       });
  // Heartbeats are latched (last one per component) and sent at 1 Hz: 1.5 s sees everyone.
  auto end = Clock::steady_ns() + 1'500'000'000;
  while (Clock::steady_ns() < end) exec.spin_once(0.1);
  static const char* states[] = {"configuring", "active", "error", "finished"};
  for (auto& [name, h] : nodes) {
    if (h->state == dockline_msgs_msg_dds__Heartbeat__STATE_FINISHED && !verbose) continue;
    const char* st = h->state < 4 ? states[h->state] : "?";
    std::printf("%s  %s  %s", name.c_str(), st, get_string(h->type).data());
    if (!std::string_view(get_string(h->reason)).empty()) std::printf("  (%s)", get_string(h->reason).data());
    std::printf("\n");
    if (!verbose) continue;
    double age = static_cast<double>(Clock::wall_ns() - h->header.stamp_ns) * 1e-9;
    std::printf("    on %s pid %d, heartbeat %.1f s ago; received=%llu published=%llu dropped=%llu callbacks=%llu "
                "exceptions=%llu mean=%.3f ms max=%.3f ms backlog=%llu",
                get_string(h->host).data(), h->pid, age, (unsigned long long)h->received,
                (unsigned long long)h->published, (unsigned long long)h->dropped, (unsigned long long)h->callbacks,
                (unsigned long long)h->exceptions, h->callback_time_mean_s * 1e3, h->callback_time_max_s * 1e3,
                (unsigned long long)h->backlog);
    // A callback that has run for a second or more: busy (or stuck), not dead.
    if (h->busy_s >= 1.0) std::printf(" busy=%.1f s in one callback", h->busy_s);
    std::printf("\n");
    for (auto& c : seq_view(h->subscriptions))
      std::printf("    sub %s count=%llu dropped=%llu queued=%llu\n", c.topic, (unsigned long long)c.count,
                  (unsigned long long)c.dropped, (unsigned long long)c.queued);
    for (auto& c : seq_view(h->publications))
      std::printf("    pub %s count=%llu dropped=%llu\n", c.topic, (unsigned long long)c.count,
                  (unsigned long long)c.dropped);
  }
  if (nodes.empty()) std::printf("no components seen (check ROS_DOMAIN_ID and CYCLONEDDS_URI)\n");
  return 0;
}

}  // namespace dockline::cli
