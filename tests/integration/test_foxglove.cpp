// Foxglove over real DDS: `dockline record --foxglove` writes camera frames, sonar fans and
// poses from another process in Foxglove's schemas beside dockline's own; the bridge
// refuses what it cannot do by name. The "[.npm]" case (ctest int_foxglove_npm, through
// tests/npm/run_foxglove.sh) runs a SIL, connects Foxglove's own WebSocket client to
// `dockline foxglove-bridge` and reads a SIL recording with Foxglove's libraries.
#include <catch2/catch.hpp>

#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/foxglove/images.hpp"
#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/omgidl.hpp"
#include "dockline/recorder/mcap.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
namespace mcap = dockline::recorder::mcap;
namespace m = topics::m;
namespace is = dockline::introspection;

namespace {

std::shared_ptr<m::Image> frame(int i) {
  auto f = make_msg<m::Image>();
  set_string(f->header.frame_id, "camera_optical");
  f->header.stamp_ns = 1'700'000'000'000'000'000 + i * 250'000'000ll;
  f->frame_count = static_cast<uint64_t>(i);
  f->width = 64, f->height = 48, f->step = 64;
  set_string(f->encoding, "mono8");
  auto* d = seq_resize(f->data, 64 * 48);
  for (int k = 0; k < 64 * 48; ++k) d[k] = static_cast<uint8_t>(k * 3 + i);
  return f;
}

std::shared_ptr<m::SonarImage> ping(int i) {
  auto p = make_msg<m::SonarImage>();
  set_string(p->header.frame_id, "fls");
  p->header.stamp_ns = 1'700'000'000'000'000'000 + i * 100'000'000ll;
  p->ping_number = static_cast<uint64_t>(i);
  p->n_beams = 16, p->n_bins = 20, p->dtype = dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8;
  auto* az = seq_resize(p->beam_azimuths, 16);
  for (int b = 0; b < 16; ++b) az[b] = static_cast<float>((b - 7.5) * 0.06);
  auto* rg = seq_resize(p->ranges, 20);
  for (int r = 0; r < 20; ++r) rg[r] = 0.5f + r;
  auto* d = seq_resize(p->data, 16 * 20);
  for (int k = 0; k < 16 * 20; ++k) d[k] = static_cast<uint8_t>(k % 250 + 1);
  return p;
}

std::shared_ptr<m::NavState> nav(int i) {
  auto n = make_msg<m::NavState>();
  set_string(n->header.frame_id, "ned");
  n->header.stamp_ns = 1'700'000'000'000'000'000 + i * 100'000'000ll;
  n->north = i * 0.5, n->east = -1.0, n->down = 2.0, n->yaw = 0.1 * i;
  return n;
}

struct Stored {
  uint64_t publish_time;
  std::vector<uint8_t> data;
};
std::vector<Stored> messages(const mcap::Reader& r, const std::string& topic) {
  std::vector<Stored> out;
  mcap::ReadOptions o;
  o.topics = {topic};
  r.for_each(o, [&](const mcap::MessageView& v) {
    out.push_back({v.publish_time, {v.data.begin(), v.data.end()}});
    return true;
  });
  return out;
}

// The URL a `foxglove-bridge --port 0` prints once it listens: ws://127.0.0.1:PORT.
std::string bridge_url(Child& bridge) {
  auto line = bridge.wait_for("foxglove bridge on ws://127.0.0.1:", 30);
  REQUIRE(line);
  std::smatch mt;
  REQUIRE(std::regex_search(*line, mt, std::regex("(ws://127\\.0\\.0\\.1:[0-9]+) ")));
  return mt[1];
}

}  // namespace

TEST_CASE("record --foxglove writes each frame, ping and pose also in Foxglove's schemas", "[foxglove][record]") {
  TempDir dir;
  std::string ns = "/" + unique("fox");
  std::string it = ns + "/camera/image", st = ns + "/sonar/image", nt = ns + "/nav/state", file = dir.path() + "/f.mcap";
  Publisher<m::Image> ipub(it, {QosProfile::ReliableState, 10});
  Publisher<m::SonarImage> spub(st, {QosProfile::ReliableState, 10});
  Publisher<m::NavState> npub(nt, {QosProfile::ReliableState, 10});
  Child rec({dockline_bin(), "record", "-o", file, it, st, nt, "--foxglove"});
  for (auto& t : {it, st, nt}) REQUIRE(rec.wait_for("recording /foxglove" + t, 20));
  REQUIRE(ipub.wait_for_readers(1, 15));
  REQUIRE(spub.wait_for_readers(1, 15));
  REQUIRE(npub.wait_for_readers(1, 15));
  std::vector<std::shared_ptr<m::Image>> sent;
  for (int i = 0; i < 5; ++i) {
    sent.push_back(frame(i));
    REQUIRE(ipub.publish(sent.back()));
    REQUIRE(spub.publish(ping(i)));
    REQUIRE(npub.publish(nav(i)));
  }
  for (auto* p : {static_cast<PublisherBase*>(&ipub), static_cast<PublisherBase*>(&spub), static_cast<PublisherBase*>(&npub)})
    REQUIRE(dds_wait_for_acks(p->writer(), DDS_SECS(10)) == DDS_RETCODE_OK);
  rec.signal(SIGINT);
  REQUIRE(rec.wait_exit(20) == 0);
  CHECK(rec.output().find("foxglove=5 foxglove_failed=0") != std::string::npos);

  mcap::Reader r(file);
  for (auto& [t, schema] : std::vector<std::pair<std::string, std::string>>{
           {it, "foxglove::RawImage"}, {st, "foxglove::RawImage"}, {nt, "foxglove::FrameTransform"}}) {
    const auto* c = r.channel("/foxglove" + t);
    REQUIRE(c);
    REQUIRE(r.schema_of(*c));
    CHECK(r.schema_of(*c)->name == schema);
    CHECK(r.schema_of(*c)->encoding == "omgidl");
    CHECK(c->metadata.at("source_topic") == t);
    CHECK(r.statistics().channel_message_counts.at(c->id) == 5);
  }
  // The frames read back, through the schema text in the file, with the pixels sent.
  auto fox = messages(r, "/foxglove" + it);
  REQUIRE(fox.size() == 5);
  const auto* sch = r.schema_of(*r.channel("/foxglove" + it));
  is::TypeSet ts;
  const auto* t = is::parse_omgidl(ts, sch->name, sch->data);
  for (std::size_t i = 0; i < fox.size(); ++i) {
    auto v = is::decode(*t, fox[i].data);
    CHECK(v.field("width")->u == 64);
    CHECK(v.field("encoding")->s == "mono8");
    CHECK(v.field("timestamp")->field("nsec")->u == static_cast<uint64_t>(sent[i]->header.stamp_ns % 1'000'000'000));
    const auto& px = v.field("data")->items;
    REQUIRE(px.size() == 64 * 48);
    bool same = true;
    for (std::size_t k = 0; k < px.size(); ++k) same = same && px[k].u == sent[i]->data._buffer[k];
    CHECK(same);
    CHECK(fox[i].publish_time == static_cast<uint64_t>(sent[i]->header.stamp_ns));
  }
  // The fan: mono8, as wide as the 16 beams of 0.06 rad reach, lit inside.
  auto fans = messages(r, "/foxglove" + st);
  const auto* fs = r.schema_of(*r.channel("/foxglove" + st));
  is::TypeSet ts2;
  auto fv = is::decode(*is::parse_omgidl(ts2, fs->name, fs->data), fans.at(0).data);
  CHECK(fv.field("height")->u == 512);
  CHECK(fv.field("width")->u == 2 * static_cast<uint64_t>(std::ceil(512 * std::sin(8 * 0.06))));
  std::size_t lit = 0;
  for (auto& p : fv.field("data")->items) lit += p.u > 0;
  CHECK(lit > fv.field("data")->items.size() / 4);
}

TEST_CASE("the bridge says which address and port it cannot listen on", "[foxglove]") {
  Child first({dockline_bin(), "foxglove-bridge", "--port", "0"});
  const std::string port = bridge_url(first).substr(std::string("ws://127.0.0.1:").size());
  Child second({dockline_bin(), "foxglove-bridge", "--port", port});
  CHECK(second.wait_exit(20) == 2);
  CHECK(second.output().find("cannot listen on 127.0.0.1:" + port) != std::string::npos);
  Child bad({dockline_bin(), "foxglove-bridge", "--port", "70000"});
  CHECK(bad.wait_exit(20) == 2);
  CHECK(bad.output().find("--port: 70000 is out of range") != std::string::npos);
  first.signal(SIGINT);
  CHECK(first.wait_exit(20) == 0);
}

// Run by tests/npm/run_foxglove.sh (ctest int_foxglove_npm): a SIL seen live through the
// bridge by Foxglove's client, and recorded with --foxglove for Foxglove's libraries.
TEST_CASE("a SIL through the Foxglove bridge and in a Foxglove recording", "[.npm]") {
  const char* outdir = std::getenv("DOCKLINE_NPM_OUT");
  const char* npm = std::getenv("DOCKLINE_NPM_DIR");
  REQUIRE(outdir);
  REQUIRE(npm);
  CameraLock lock;
  std::string vns = unique("veh"), file = std::string(outdir) + "/sil.mcap";
  std::remove(file.c_str());
  Child sil({dockline_bin(), "launch", source_dir() + "/tests/data/perception.launch.yaml", "vehicle_ns:=" + vns,
             "dock_depth:=2.8", "last_known_dock:=[2.0, -2.2, 2.8]"},
            product_plugin_env());
  Child bridge({dockline_bin(), "foxglove-bridge", "--port", "0"});
  const std::string url = bridge_url(bridge);
  const std::string v = "/" + vns;
  Child rec({dockline_bin(), "record", "-o", file, "--foxglove", v + "/camera/image", v + "/sonar/image", v + "/nav/state",
             v + "/dock/estimate", v + "/guidance/state"});
  REQUIRE(rec.wait_for("recording /foxglove" + v + "/camera/image", 90));
  // Foxglove's client: the camera (as dockline's Image_ and as foxglove::RawImage, pixel
  // for pixel), the sonar fan, the pose and the guidance state, decoded.
  Child ws({"node", std::string(npm) + "/check_foxglove_ws.mjs", url, vns, "180"});
  auto rc = ws.wait_exit(200);
  INFO(ws.output());
  REQUIRE(rc == 0);
  CHECK(ws.output().find("foxglove ws ok:") != std::string::npos);
  std::printf("%s", ws.output().c_str());
  // The recorder ran through all of the client's frames.
  rec.signal(SIGINT);
  REQUIRE(rec.wait_exit(30) == 0);
  INFO(rec.output());
  CHECK(rec.output().find("foxglove_failed=0") != std::string::npos);
  bridge.signal(SIGINT);
  CHECK(bridge.wait_exit(20) == 0);
  sil.signal(SIGINT);
  sil.wait_exit(30);
  // The recording through Foxglove's libraries (@mcap/core, @foxglove/schemas' IDL), and
  // the repository's layout against its channels.
  Child mc({"node", std::string(npm) + "/check_foxglove_mcap.mjs", file, vns, source_dir() + "/config/foxglove/sil.layout.json"});
  auto rc2 = mc.wait_exit(120);
  INFO(mc.output());
  REQUIRE(rc2 == 0);
  CHECK(mc.output().find("foxglove mcap ok:") != std::string::npos);
  std::printf("%s", mc.output().c_str());
}
