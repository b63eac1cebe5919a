// Pub/sub over real Cyclone DDS on loopback, between processes and within one.
#include <catch2/catch.hpp>

#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <atomic>
#include <chrono>

#include "dockline/core/graph.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
using Blob = topics::m::Blob;

namespace {
std::shared_ptr<Blob> blob(uint64_t seq, std::size_t size) {
  auto m = make_msg<Blob>();
  set_string(m->header.frame_id, "test");
  m->seq = seq;
  auto* d = seq_resize(m->data, size);
  for (std::size_t i = 0; i < size; ++i) d[i] = static_cast<uint8_t>(seq + i);
  return m;
}
int count_lines(const std::string& s, const std::string& needle) {
  int n = 0;
  for (std::size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("samples published here reach a reader in another process", "[pubsub][inter]") {
  std::string topic = "/" + unique("inter_out");
  Publisher<Blob> pub(topic, {QosProfile::ReliableState, 10});
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "3", "--json"});
  REQUIRE(pub.wait_for_readers(1, 15));
  for (uint64_t i = 0; i < 3; ++i) REQUIRE(pub.publish(blob(100 + i, 8)));
  REQUIRE(echo.wait_exit(15) == 0);
  auto out = echo.output();
  CHECK(count_lines(out, "\"seq\":") == 3);
  CHECK(out.find("\"seq\":100") != std::string::npos);
  CHECK(out.find("\"seq\":102") != std::string::npos);
}

TEST_CASE("samples from a component in another process reach us", "[pubsub][inter]") {
  std::string ns = unique("ns");
  Child talker({dockline_bin(), "run", "test::Talker", "--ns", ns, "-p", "rate:=50", "-p", "payload_size:=64"});
  Executor exec("t", Runtime::get().clock());
  std::mutex m;
  std::vector<uint64_t> seqs;
  std::vector<uint32_t> sizes;
  Subscription<Blob> sub("/" + ns + "/chatter", {QosProfile::ReliableState, 10}, exec, [&](const MsgPtr<Blob>& b) {
    std::lock_guard lk(m);
    seqs.push_back(b->seq);
    sizes.push_back(b->data._length);
  });
  exec.start_thread();
  REQUIRE(wait_until([&] { std::lock_guard lk(m); return seqs.size() >= 5; }, 20));
  exec.stop();
  std::lock_guard lk(m);
  for (std::size_t i = 1; i < seqs.size(); ++i) CHECK(seqs[i] > seqs[i - 1]);
  for (auto s : sizes) CHECK(s == 64);
}

TEST_CASE("in-process delivery shares one object, exactly once, while another process reads over DDS",
          "[pubsub][intra]") {
  const int N = 50;
  std::string topic = "/" + unique("intra");
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", std::to_string(N), "--json"});
  Executor e1("a", Runtime::get().clock()), e2("b", Runtime::get().clock());
  std::mutex m;
  std::map<uint64_t, const void*> published;
  std::map<uint64_t, std::vector<const void*>> got1, got2;
  QosSpec q{QosProfile::ReliableState, N};
  Subscription<Blob> s1(topic, q, e1, [&](const MsgPtr<Blob>& b) { std::lock_guard lk(m); got1[b->seq].push_back(b.get()); });
  Subscription<Blob> s2(topic, q, e2, [&](const MsgPtr<Blob>& b) { std::lock_guard lk(m); got2[b->seq].push_back(b.get()); });
  Publisher<Blob> pub(topic, q);
  e1.start_thread();
  e2.start_thread();
  REQUIRE(pub.wait_for_readers(1, 15));  // the other process; local readers never match over DDS
  CHECK(pub.remote_readers() == 1);
  for (uint64_t i = 0; i < N; ++i) {
    auto b = blob(i, 256);
    {
      std::lock_guard lk(m);
      published[i] = b.get();
    }
    REQUIRE(pub.publish(b));
  }
  REQUIRE(wait_until([&] { std::lock_guard lk(m); return got1.size() == N && got2.size() == N; }, 10));
  REQUIRE(echo.wait_exit(20) == 0);
  e1.stop();
  e2.stop();
  std::lock_guard lk(m);
  for (uint64_t i = 0; i < N; ++i) {
    REQUIRE(got1[i].size() == 1);
    REQUIRE(got2[i].size() == 1);
    CHECK(got1[i][0] == published[i]);  // the very object: no copy
    CHECK(got2[i][0] == published[i]);
  }
  CHECK(count_lines(echo.output(), "\"seq\":") == N);
  CHECK(s1.counters().count == N);
  CHECK(s1.counters().dropped == 0);
}

TEST_CASE("a local publisher with no remote reader skips DDS but still delivers locally", "[pubsub][intra]") {
  std::string topic = "/" + unique("local_only");
  Executor e("a", Runtime::get().clock());
  int got = 0;
  Subscription<Blob> s(topic, {}, e, [&](const MsgPtr<Blob>&) { ++got; });
  Publisher<Blob> pub(topic, {});
  CHECK(pub.remote_readers() == 0);
  REQUIRE(pub.publish(blob(1, 4)));
  e.spin_once(1.0);
  CHECK(got == 1);
}

TEST_CASE("a stream of samples slower to handle than to arrive never starves the executor's timers",
          "[pubsub][intra][executor]") {
  // A component's heartbeat is a timer on its executor: a camera detector that took each
  // frame longer than the next took to come once never got to it (issue 16).
  std::string topic = "/" + unique("flood");
  Executor e("busy", Runtime::get().clock());
  std::atomic<int> handled{0}, ticks{0};
  Subscription<Blob> s(topic, {QosProfile::SensorData, 5}, e, [&](const MsgPtr<Blob>&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ++handled;
  });
  auto t = e.add_timer(0.1, [&] { ++ticks; }, true);
  Publisher<Blob> pub(topic, {QosProfile::SensorData, 5});
  std::atomic<bool> stop{false};
  std::thread flood([&] {
    for (uint64_t i = 0; !stop; ++i) {
      pub.publish(blob(i, 16));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  e.start_thread();
  const bool ticking = wait_until([&] { return ticks >= 5 && handled >= 20; }, 30, 0.01);
  stop = true;
  flood.join();
  e.stop();
  INFO("timer fired " << ticks << " times while " << handled << " samples were handled, "
                      << s.counters().dropped << " dropped (keep last 5)");
  CHECK(ticking);
  CHECK(s.counters().dropped > 0);  // the stream really outran the callback
}

TEST_CASE("a late latched subscriber gets the last sample, in-process and across processes", "[pubsub][latched]") {
  std::string topic = "/" + unique("latched");
  QosSpec q{QosProfile::Latched, 1};
  Publisher<Blob> pub(topic, q);
  REQUIRE(pub.publish(blob(7, 4)));
  REQUIRE(pub.publish(blob(8, 4)));
  Executor e("a", Runtime::get().clock());
  std::vector<uint64_t> got;
  Subscription<Blob> s(topic, q, e, [&](const MsgPtr<Blob>& b) { got.push_back(b->seq); });
  e.spin_once(1.0);
  REQUIRE(got == std::vector<uint64_t>{8});
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "1", "--json"});
  REQUIRE(echo.wait_exit(15) == 0);
  CHECK(echo.output().find("\"seq\":8") != std::string::npos);
}

TEST_CASE("a best-effort writer does not feed a reliable local reader", "[pubsub][intra]") {
  std::string topic = "/" + unique("qos_rule");
  Executor e("a", Runtime::get().clock());
  int got = 0;
  Subscription<Blob> s(topic, {QosProfile::ReliableState}, e, [&](const MsgPtr<Blob>&) { ++got; });
  Publisher<Blob> pub(topic, {QosProfile::SensorData});
  pub.publish(blob(1, 4));
  e.spin_once(0.2);
  CHECK(got == 0);
}

TEST_CASE("a plain Cyclone reader sees rt/ topic names and ROS 2 type names", "[pubsub][wire]") {
  std::string topic = "/" + unique("wire");
  Publisher<Blob> pub(topic, {});
  // A second participant that uses only the Cyclone C API and knows nothing of dockline.
  dds_entity_t pp = dds_create_participant(static_cast<dds_domainid_t>(Runtime::get().domain_id()), nullptr, nullptr);
  REQUIRE(pp > 0);
  dds_entity_t rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  REQUIRE(rd > 0);
  std::string want_topic = "rt" + topic;
  std::string seen_type;
  bool found = wait_until([&] {
    void* buf[64] = {nullptr};
    dds_sample_info_t info[64];
    int n = dds_read(rd, buf, info, 64, 64);
    for (int i = 0; i < n; ++i) {
      auto* ep = static_cast<dds_builtintopic_endpoint_t*>(buf[i]);
      if (info[i].valid_data && want_topic == ep->topic_name) seen_type = ep->type_name;
    }
    if (n > 0) dds_return_loan(rd, buf, n);
    return !seen_type.empty();
  }, 10);
  dds_delete(pp);
  REQUIRE(found);
  CHECK(seen_type == "dockline_msgs::msg::dds_::Blob_");
}

TEST_CASE("topic list and info show our endpoints with types and QoS", "[pubsub][cli]") {
  std::string topic = "/" + unique("listed");
  Publisher<Blob> pub(topic, {QosProfile::Latched, 1});
  Child list({dockline_bin(), "topic", "list", "-v"});
  REQUIRE(list.wait_exit(15) == 0);
  auto out = list.output();
  auto line = out.find(topic + "  [dockline_msgs::msg::dds_::Blob_]  writers=1");
  CHECK(line != std::string::npos);
  CHECK(out.find("W reliable transient_local keep_last(1)") != std::string::npos);
  Child info({dockline_bin(), "topic", "info", topic});
  REQUIRE(info.wait_exit(15) == 0);
  CHECK(info.output().find("dockline_msgs/msg/Blob") != std::string::npos);
  Child none({dockline_bin(), "topic", "echo", "/" + unique("nobody"), "--wait", "1"});
  CHECK(none.wait_exit(15) == 2);
  CHECK(none.output().find("no writer of") != std::string::npos);
}

TEST_CASE("topic pub publishes a dockline sample from YAML with the field names echo prints, and refuses bad fields by name",
          "[pubsub][cli]") {
  std::string topic = "/" + unique("pub");
  Executor exec("sub", Runtime::get().clock());
  std::mutex m;
  std::vector<MsgPtr<Blob>> got;
  Subscription<Blob> sub(topic, {QosProfile::ReliableState, 10}, exec, [&](const MsgPtr<Blob>& b) {
    std::lock_guard lk(m);
    got.push_back(b);
  });
  exec.start_thread();
  // The type comes from the graph (our reader); three samples at 20 Hz.
  Child pub({dockline_bin(), "topic", "pub", topic,
             "{header: {stamp_ns: 5, frame_id: cam}, seq: 18446744073709551615, data: [1, 2, 255]}", "-n", "3", "--rate", "20"});
  REQUIRE(pub.wait_exit(30) == 0);
  REQUIRE(wait_until([&] { std::lock_guard lk(m); return got.size() >= 3; }, 10));
  exec.stop();
  {
    std::lock_guard lk(m);
    REQUIRE(got.size() == 3);
    for (auto& b : got) {
      CHECK(b->header.stamp_ns == 5);
      CHECK(std::string(b->header.frame_id) == "cam");
      CHECK(b->seq == UINT64_MAX);
      CHECK(b->send_time_ns == 0);  // not given: zero
      REQUIRE(b->data._length == 3);
      CHECK(b->data._buffer[2] == 255);
    }
  }
  CHECK(pub.output().find("publishing #3: dockline_msgs/msg/Blob") != std::string::npos);
  CHECK(pub.output().find("published 3") != std::string::npos);
  // Mistakes name the field and what is wrong.
  auto error_of = [&](std::vector<std::string> args) {
    std::vector<std::string> argv{dockline_bin(), "topic", "pub"};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c(argv);
    auto rc = c.wait_exit(30);
    CHECK(rc == 2);
    return c.output();
  };
  CHECK(error_of({topic, "{nope: 1}", "--once", "--type", "Blob"}).find(
            "topic pub: field 'nope': no such field in Blob_ (fields: header, seq, send_time_ns, data)") != std::string::npos);
  CHECK(error_of({topic, "{seq: -1}", "--once", "--type", "Blob"}).find(
            "topic pub: field 'seq': '-1' is not an integer in [0, 18446744073709551615]") != std::string::npos);
  CHECK(error_of({topic, "{header: {frame_id: [a]}}", "--once", "--type", "Blob"}).find(
            "topic pub: field 'header.frame_id': expected a string") != std::string::npos);
  CHECK(error_of({"/" + unique("mag"), "{covariance: [1, 2]}", "--once", "--type", "MagneticField_"}).find(
            "topic pub: field 'covariance': expected a list of 9 elements") != std::string::npos);
  CHECK(error_of({topic, "{seq: [", "--once", "--type", "Blob"}).find("topic pub: the message is not YAML") != std::string::npos);
  CHECK(error_of({topic, "{}", "--once", "--type", "NoSuchType"}).find("'NoSuchType' is not a dockline type") != std::string::npos);
  CHECK(error_of({"/" + unique("nobody"), "{}", "--once", "--wait", "0.5"}).find("give its type with --type") != std::string::npos);
}
