// Recording over real DDS: this process publishes known streams, `dockline record`
// records them in another process; `bag info`, `bag recover` and `play` reproduce them.
#include <catch2/catch.hpp>

#include <signal.h>

#include <cstdlib>
#include <fstream>
#include <mutex>

#include "dockline/core/graph.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "foreign_types.h"
#include "dockline/recorder/mcap.hpp"
#include "dockline/recorder/raw_cdr.hpp"
#include "dockline/recorder/recorder.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
namespace mcap = dockline::recorder::mcap;
using Blob = topics::m::Blob;
using Pressure = topics::m::Pressure;

namespace {

std::shared_ptr<Blob> blob(uint64_t seq, std::size_t size) {
  auto m = make_msg<Blob>();
  set_string(m->header.frame_id, "rec");
  m->header.stamp_ns = 1'700'000'000'000'000'000 + static_cast<int64_t>(seq) * 20'000'000;
  m->seq = seq;
  auto* d = seq_resize(m->data, size);
  for (std::size_t i = 0; i < size; ++i) d[i] = static_cast<uint8_t>(seq * 31 + i);
  return m;
}

std::shared_ptr<Pressure> pressure(int i) {
  auto m = make_msg<Pressure>();
  set_string(m->header.frame_id, "pressure");
  m->header.stamp_ns = 1'700'000'000'000'000'000 + i * 50'000'000ll;
  m->pressure = 101325.0 + i * 100.5;
  m->depth = 0.25 * i;
  m->temperature = 12.5;
  return m;
}

void wait_acked(const PublisherBase& p) { REQUIRE(dds_wait_for_acks(p.writer(), DDS_SECS(10)) == DDS_RETCODE_OK); }

std::vector<std::vector<uint8_t>> payloads(const mcap::Reader& r, const std::string& topic) {
  std::vector<std::vector<uint8_t>> out;
  mcap::ReadOptions o;
  o.topics = {topic};
  r.for_each(o, [&](const mcap::MessageView& m) {
    out.emplace_back(m.data.begin(), m.data.end());
    return true;
  });
  return out;
}

}  // namespace

TEST_CASE("record, bag info and play reproduce a stream from another process", "[record][play]") {
  TempDir dir;
  std::string ns = "/" + unique("rec");
  std::string bt = ns + "/blob", pt = ns + "/pressure", file = dir.path() + "/r.mcap";
  Publisher<Blob> bpub(bt, {QosProfile::ReliableState, 100});
  Publisher<Pressure> ppub(pt, {QosProfile::Latched, 5});
  Child rec({dockline_bin(), "record", "-o", file, bt, pt, "--compression", "lz4"});
  REQUIRE(rec.wait_for("recording " + bt, 20));
  REQUIRE(rec.wait_for("recording " + pt, 20));
  REQUIRE(bpub.wait_for_readers(1, 15));
  REQUIRE(ppub.wait_for_readers(1, 15));
  const int N = 50;
  std::vector<std::shared_ptr<Blob>> sent;
  for (int i = 0; i < N; ++i) {
    sent.push_back(blob(static_cast<uint64_t>(i), 100 + static_cast<std::size_t>(i) * 37));
    REQUIRE(bpub.publish(sent.back()));
    if (i % 5 == 0) REQUIRE(ppub.publish(pressure(i / 5)));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a 50 Hz stream, replayed at its pace
  }
  wait_acked(bpub);
  wait_acked(ppub);
  rec.signal(SIGINT);
  REQUIRE(rec.wait_exit(20) == 0);
  auto out = rec.output();
  CHECK(out.find(bt + "  [dockline_msgs::msg::dds_::Blob_]  messages=50") != std::string::npos);
  CHECK(out.find(pt + "  [dockline_msgs::msg::dds_::Pressure_]  messages=10") != std::string::npos);
  CHECK(out.find("lost=0 files=") != std::string::npos);

  // The file: the CDR bytes as sent, in order, with the channel's QoS and schema.
  mcap::Reader r(file);
  REQUIRE(r.channel(bt));
  CHECK(r.channel(bt)->message_encoding == "cdr");
  CHECK(r.schema_of(*r.channel(bt))->name == "dockline_msgs::msg::dds_::Blob_");
  CHECK(r.schema_of(*r.channel(bt))->encoding == "omgidl");
  CHECK(r.channel(pt)->metadata.at("qos_profile") == "latched");
  CHECK(r.channel(bt)->metadata.at("qos_profile") == "reliable_state");
  auto got = payloads(r, bt);
  REQUIRE(got.size() == N);
  for (int i = 0; i < N; ++i)
    CHECK(got[i] == recorder::serialize_sample(MsgTraits<Blob>::descriptor(), sent[i].get()));
  uint64_t first = 0, last = 0;
  int k = 0;
  r.for_each({{bt}, {}, {}}, [&](const mcap::MessageView& m) {
    CHECK(m.publish_time == static_cast<uint64_t>(sent[k]->header.stamp_ns));  // the header stamp
    CHECK(m.sequence == static_cast<uint32_t>(k));
    if (k == 0) first = m.log_time;
    last = m.log_time;
    ++k;
    return true;
  });
  double recorded_span = static_cast<double>(last - first) * 1e-9;
  CHECK(recorded_span > 0.5);

  Child info({dockline_bin(), "bag", "info", file});
  REQUIRE(info.wait_exit(15) == 0);
  auto io = info.output();
  CHECK(io.find(bt + "  [dockline_msgs::msg::dds_::Blob_]  count=50") != std::string::npos);
  CHECK(io.find(pt + "  [dockline_msgs::msg::dds_::Pressure_]  count=10") != std::string::npos);
  CHECK(io.find("messages:     60") != std::string::npos);
  CHECK(io.find("compression:  lz4") != std::string::npos);

  // Play: the same samples, in order, at the recorded pace, with /clock on recorded time.
  Executor exec("sub", Runtime::get().clock());
  std::mutex m;
  std::vector<std::pair<int64_t, std::vector<uint8_t>>> played;
  std::vector<int64_t> clocks;
  Subscription<Blob> sub(bt, {QosProfile::ReliableState, 100}, exec, [&](const MsgPtr<Blob>& b) {
    auto bytes = recorder::serialize_sample(MsgTraits<Blob>::descriptor(), b.get());
    std::lock_guard lk(m);
    played.emplace_back(Clock::steady_ns(), bytes);
  });
  Subscription<topics::m::Clock> clk(topics::kClock.name, topics::kClock.qos, exec, [&](const MsgPtr<topics::m::Clock>& c) {
    std::lock_guard lk(m);
    clocks.push_back(c->time_ns);
  });
  exec.start_thread();
  Child play({dockline_bin(), "play", file, "--topics", bt, "--wait-for-readers", "15"});
  REQUIRE(play.wait_exit(30) == 0);
  REQUIRE(wait_until([&] { std::lock_guard lk(m); return played.size() >= N; }, 10));
  exec.stop();
  std::lock_guard lk(m);
  REQUIRE(played.size() == N);
  for (int i = 0; i < N; ++i) CHECK(played[i].second == got[i]);
  double played_span = static_cast<double>(played.back().first - played.front().first) * 1e-9;
  CHECK(played_span == Approx(recorded_span).margin(0.3 + 0.2 * recorded_span));
  // /clock runs on recorded time from the file's first message (of any topic: the
  // pressure sample may have been logged before the first blob) to its last.
  REQUIRE(!clocks.empty());
  const auto& st = r.statistics();
  CHECK(st.message_start_time <= first);
  for (auto c : clocks) {
    CHECK(c >= static_cast<int64_t>(st.message_start_time));
    CHECK(c <= static_cast<int64_t>(st.message_end_time));
  }
  CHECK(play.output().find("played messages=50") != std::string::npos);
}

TEST_CASE("a recording killed with SIGKILL is recovered up to its last complete chunk", "[record][recover]") {
  TempDir dir;
  std::string topic = "/" + unique("kill");
  std::string file = dir.path() + "/k.mcap";
  Publisher<Blob> pub(topic, {QosProfile::ReliableState, 50});
  Child rec({dockline_bin(), "record", "-o", file, topic, "--compression", "none"});
  REQUIRE(rec.wait_for("recording " + topic, 20));
  REQUIRE(pub.wait_for_readers(1, 15));
  // 1 MB samples: a 4 MB chunk closes every 4 samples; the fifth chunk stays open.
  for (int i = 0; i < 20; ++i) REQUIRE(pub.publish(blob(static_cast<uint64_t>(i), 1'000'000)));
  wait_acked(pub);
  // Written chunks reach the file as they close; give the last one a moment to land.
  REQUIRE(wait_until([&] { return std::ifstream(file, std::ios::ate).tellg() > 16'000'000; }, 10));
  rec.signal(SIGKILL);
  rec.wait_exit(10);
  Child info({dockline_bin(), "bag", "info", file});
  auto rc = info.wait_exit(15);
  REQUIRE(rc);
  // A cut-off file is either read by a linear scan or refused with a clear error.
  if (*rc == 0) CHECK(info.output().find("summary:      no") != std::string::npos);
  else CHECK(info.output().find(file + ": offset ") != std::string::npos);
  std::string out = dir.path() + "/k_fixed.mcap";
  Child fix({dockline_bin(), "bag", "recover", file, "-o", out});
  REQUIRE(fix.wait_exit(30) == 0);
  mcap::Reader r(out);
  CHECK(r.has_summary());
  auto got = payloads(r, topic);
  CHECK(got.size() == 16);  // four complete chunks
  for (std::size_t i = 0; i < got.size(); ++i)
    CHECK(got[i] == recorder::serialize_sample(MsgTraits<Blob>::descriptor(), blob(i, 1'000'000).get()));
  Child bad({dockline_bin(), "bag", "info", dir.write("x.mcap", "garbage")});
  CHECK(bad.wait_exit(15) == 2);
  CHECK(bad.output().find("x.mcap: offset 0: not an MCAP file") != std::string::npos);
}

TEST_CASE("samples published in this process are recorded without DDS", "[record][intra]") {
  TempDir dir;
  std::string topic = "/" + unique("intra_rec");
  std::string file = dir.path() + "/i.mcap";
  Publisher<Blob> pub(topic, {QosProfile::ReliableState, 10});
  Executor exec("rec", Runtime::get().clock());
  std::vector<std::string> warnings;
  recorder::RecordOptions o;
  o.path = file;
  o.topics = {topic};
  o.compression = mcap::Compression::Zstd;
  recorder::Recording rec(o, exec, [&](const std::string& w) { warnings.push_back(w); });
  exec.start_thread();
  REQUIRE(wait_until([&] { return rec.topics().size() == 1; }, 10));
  CHECK(pub.remote_readers() == 0);  // nothing goes over DDS
  std::vector<std::shared_ptr<Blob>> sent;
  for (int i = 0; i < 10; ++i) {
    sent.push_back(blob(static_cast<uint64_t>(i), 64));
    pub.publish(sent.back());
  }
  REQUIRE(wait_until([&] { return rec.messages() == 10; }, 10));
  exec.stop();
  rec.close();
  CHECK(rec.lost() == 0);
  CHECK(warnings.empty());
  mcap::Reader r(file);
  auto got = payloads(r, topic);
  REQUIRE(got.size() == 10);
  for (int i = 0; i < 10; ++i) CHECK(got[i] == recorder::serialize_sample(MsgTraits<Blob>::descriptor(), sent[i].get()));
}

// Run by tests/npm/run_check.sh (ctest int_record_npm): records real DDS traffic and
// writes what the npm MCAP tools must find in it.
TEST_CASE("a recording for the npm reader check", "[.npm]") {
  const char* outdir = std::getenv("DOCKLINE_NPM_OUT");
  REQUIRE(outdir);
  std::string ns = "/" + unique("npm");
  std::string bt = ns + "/blob", pt = ns + "/pressure";
  std::string file = std::string(outdir) + "/npm.mcap";
  Publisher<Blob> bpub(bt, {QosProfile::ReliableState, 100});
  Publisher<Pressure> ppub(pt, {QosProfile::SensorData, 50});
  Child rec({dockline_bin(), "record", "-o", file, bt, pt, "--compression", "zstd"});
  REQUIRE(rec.wait_for("recording " + bt, 20));
  REQUIRE(rec.wait_for("recording " + pt, 20));
  REQUIRE(bpub.wait_for_readers(1, 15));
  REQUIRE(ppub.wait_for_readers(1, 15));
  for (int i = 0; i < 30; ++i) {
    REQUIRE(bpub.publish(blob(static_cast<uint64_t>(i), 16)));
    REQUIRE(ppub.publish(pressure(i)));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  wait_acked(bpub);
  // Best effort has no acknowledgements: the reliable stream's acks bound the delay.
  rec.signal(SIGINT);
  REQUIRE(rec.wait_exit(20) == 0);
  mcap::Reader r(file);
  uint64_t np = r.statistics().channel_message_counts.at(r.channel(pt)->id);
  std::ofstream e(std::string(outdir) + "/npm_expect.json");
  e << "{\"topics\": {\n"
    << "  \"" << bt << "\": {\"schema\": \"dockline_msgs::msg::dds_::Blob_\", \"count\": 30,\n"
    << "    \"fields\": [{\"index\": 7, \"path\": \"seq\", \"value\": 7}, {\"index\": 7, \"path\": \"header.frame_id\", \"value\": \"rec\"},\n"
    << "               {\"index\": 3, \"path\": \"data.length\", \"value\": 16}, {\"index\": 3, \"path\": \"data.1\", \"value\": "
    << (3 * 31 + 1) % 256 << "}]},\n"
    << "  \"" << pt << "\": {\"schema\": \"dockline_msgs::msg::dds_::Pressure_\", \"count\": " << np << ",\n"
    << "    \"fields\": [{\"index\": 0, \"path\": \"temperature\", \"value\": 12.5}, {\"index\": 0, \"path\": \"header.frame_id\", \"value\": \"pressure\"}]}\n"
    << "}}\n";
  CHECK(np >= 25);
}

// A rosbag2 file of a ROS 2 type dockline does not know: `play` publishes it under ROS 2's
// DDS names (rt/chatter, std_msgs::msg::dds_::String_) with the QoS rosbag2 recorded, and
// a subscriber with ROS 2's own layout of the type (tests/foreign) decodes every message.
TEST_CASE("play publishes a rosbag2 file's ROS 2 types under ROS 2's DDS names and QoS", "[record][play][ros2]") {
  TempDir dir;
  std::string ns = "/" + unique("ros2play");
  const std::string chatter = ns + "/chatter", latched = ns + "/latched", file = dir.path() + "/ros2.mcap";
  auto cdr_string = [](const std::string& s) {
    std::vector<uint8_t> b = {0x00, 0x01, 0x00, 0x00};
    uint32_t n = static_cast<uint32_t>(s.size() + 1);
    b.insert(b.end(), reinterpret_cast<uint8_t*>(&n), reinterpret_cast<uint8_t*>(&n) + 4);
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
    while (b.size() % 4) b.push_back(0);
    return b;
  };
  {
    mcap::WriterOptions wo;
    wo.profile = "ros2";
    wo.library = "rosbag2 (as the test writes it)";
    mcap::Writer w(file, wo);
    uint16_t sid = w.add_schema("std_msgs/msg/String", "ros2msg", "string data\n");
    // rosbag2's profiles: reliability 1 reliable / 2 best effort, durability 1 transient
    // local / 2 volatile, history 3 unknown (discovery does not carry it).
    auto prof = [](int rel, int dur) {
      return "- history: 3\n  depth: 0\n  reliability: " + std::to_string(rel) + "\n  durability: " + std::to_string(dur) +
             "\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n";
    };
    uint16_t c1 = w.add_channel(sid, chatter, "cdr", {{"offered_qos_profiles", prof(1, 2)}});
    uint16_t c2 = w.add_channel(sid, latched, "cdr", {{"offered_qos_profiles", prof(1, 1)}});
    for (uint32_t i = 0; i < 5; ++i) {
      uint64_t t = 1'700'000'000'000'000'000ull + i * 20'000'000ull;
      w.write(c1, i, t, t, cdr_string("hello " + std::to_string(i)));
    }
    w.write(c2, 0, 1'700'000'000'100'000'000ull, 1'700'000'000'100'000'000ull, cdr_string("the last word"));
    w.close();
  }
  // Subscribers of ROS 2's std_msgs/msg/String, as rmw_cyclonedds names and lays it out.
  dds_entity_t pp = Runtime::get().participant();
  auto reader = [&](const std::string& topic, bool tl) {
    dds_entity_t t = dds_create_topic(pp, &std_msgs_msg_dds__String__desc, ("rt" + topic).c_str(), nullptr, nullptr);
    REQUIRE(t > 0);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    if (tl) dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_entity_t r = dds_create_reader(pp, t, q, nullptr);
    dds_delete_qos(q);
    REQUIRE(r > 0);
    return r;
  };
  dds_entity_t rc = reader(chatter, false), rl = reader(latched, true);
  Child play({dockline_bin(), "play", file, "--wait-for-readers", "15"});
  // While it plays: its writers on the graph, with ROS 2's type name and the recorded QoS.
  Graph g;
  auto w1 = g.wait_for_writer(chatter, 15), w2 = g.wait_for_writer(latched, 15);
  REQUIRE(w1);
  REQUIRE(w2);
  CHECK(w1->type == "std_msgs::msg::dds_::String_");
  CHECK(w1->reliable);
  CHECK_FALSE(w1->transient_local);
  CHECK(w2->reliable);
  CHECK(w2->transient_local);
  auto take_all = [](dds_entity_t r, std::vector<std::string>& out, std::size_t want) {
    return wait_until([&] {
      void* ptrs[8] = {};
      dds_sample_info_t si[8];
      int n = dds_take(r, ptrs, si, 8, 8);
      for (int i = 0; i < n; ++i)
        if (si[i].valid_data) out.emplace_back(static_cast<std_msgs_msg_dds__String_*>(ptrs[i])->data);
      if (n > 0) dds_return_loan(r, ptrs, n);
      return out.size() >= want;
    }, 20);
  };
  std::vector<std::string> got, last;
  REQUIRE(take_all(rc, got, 5));
  REQUIRE(take_all(rl, last, 1));
  CHECK(got == std::vector<std::string>{"hello 0", "hello 1", "hello 2", "hello 3", "hello 4"});
  CHECK(last == std::vector<std::string>{"the last word"});
  REQUIRE(play.wait_exit(30) == 0);
  CHECK(play.output().find("played as the DDS type std_msgs::msg::dds_::String_") != std::string::npos);
  CHECK(play.output().find("played messages=6 failed=0 topics=2") != std::string::npos);
  dds_delete(rc);
  dds_delete(rl);
}
