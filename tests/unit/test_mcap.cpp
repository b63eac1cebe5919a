// The MCAP writer, reader and recovery, on files in a temporary folder (no DDS).
#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <span>
#include <sstream>

#include "dockline/recorder/mcap.hpp"
#include "test_support.hpp"

using namespace dockline::recorder::mcap;
using dockline::testing::TempDir;

namespace {

struct Msg {
  uint16_t ch;
  uint32_t seq;
  uint64_t log, pub;
  std::vector<uint8_t> data;
};

std::vector<uint8_t> payload(std::mt19937& rng, std::size_t n) {
  std::vector<uint8_t> v(n);
  // Compressible but not trivial: runs of random bytes.
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>((i / 7) ^ (rng() & 0x3));
  return v;
}

// Three channels on two schemas; sizes from a few bytes to over a chunk; seeded.
std::vector<Msg> write_file(const std::string& path, Compression c, std::size_t chunk_size, int n = 300,
                            bool shuffle_times = false) {
  std::mt19937 rng(42);
  WriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  Writer w(path, o);
  uint16_t s1 = w.add_schema("pkg::A_", "omgidl", "module pkg { struct A_ { long x; }; };");
  uint16_t s2 = w.add_schema("pkg::B_", "omgidl", "module pkg { struct B_ { string s; }; };");
  uint16_t a = w.add_channel(s1, "/a", "cdr", {{"qos", "reliable volatile keep_last(10)"}});
  uint16_t b = w.add_channel(s2, "/b", "cdr");
  uint16_t cc = w.add_channel(s1, "/c", "cdr", {{"k", "v"}});
  std::vector<Msg> msgs;
  for (int i = 0; i < n; ++i) {
    uint16_t ch = i % 3 == 0 ? a : i % 3 == 1 ? b : cc;
    std::size_t size = i % 50 == 49 ? chunk_size + 1000 : 1 + rng() % 3000;
    uint64_t t = 1'000'000'000ull + static_cast<uint64_t>(i) * 1'000'000;
    if (shuffle_times && i % 10 == 5) t -= 40'000'000;  // late arrivals, earlier than the chunk before
    msgs.push_back({ch, static_cast<uint32_t>(i), t, t + 7, payload(rng, size)});
    w.write(ch, msgs.back().seq, msgs.back().log, msgs.back().pub, msgs.back().data);
  }
  w.close();
  return msgs;
}

std::vector<Msg> read_all(const Reader& r, const ReadOptions& o = {}) {
  std::vector<Msg> out;
  r.for_each(o, [&](const MessageView& m) {
    out.push_back({m.channel->id, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
    return true;
  });
  return out;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
void spit(const std::string& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
}

}  // namespace

TEST_CASE("every compression mode round-trips messages, channels and schemas", "[mcap]") {
  TempDir d;
  for (auto c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    std::string path = d.path() + "/rt_" + std::to_string(static_cast<int>(c)) + ".mcap";
    auto msgs = write_file(path, c, 64 * 1024);
    Reader r(path);
    CHECK(r.has_summary());
    REQUIRE(r.schemas().size() == 2);
    CHECK(r.schemas().at(1).name == "pkg::A_");
    CHECK(r.schemas().at(2).data == "module pkg { struct B_ { string s; }; };");
    REQUIRE(r.channels().size() == 3);
    CHECK(r.channel("/a")->metadata.at("qos") == "reliable volatile keep_last(10)");
    CHECK(r.channel("/c")->schema_id == 1);
    CHECK(r.channel("/nope") == nullptr);
    auto got = read_all(r);
    REQUIRE(got.size() == msgs.size());
    for (std::size_t i = 0; i < msgs.size(); ++i) {
      CHECK(got[i].ch == msgs[i].ch);
      CHECK(got[i].seq == msgs[i].seq);
      CHECK(got[i].log == msgs[i].log);
      CHECK(got[i].pub == msgs[i].pub);
      CHECK(got[i].data == msgs[i].data);
    }
    for (auto& ch : r.chunks()) CHECK(ch.compression == compression_name(c));
  }
}

TEST_CASE("the summary's statistics and chunk indexes describe the file", "[mcap]") {
  TempDir d;
  std::string path = d.path() + "/s.mcap";
  auto msgs = write_file(path, Compression::Zstd, 32 * 1024);
  Reader r(path);
  auto& st = r.statistics();
  CHECK(st.message_count == msgs.size());
  CHECK(st.schema_count == 2);
  CHECK(st.channel_count == 3);
  CHECK(st.message_start_time == msgs.front().log);
  CHECK(st.message_end_time == msgs.back().log);
  CHECK(st.channel_message_counts.at(1) == 100);
  CHECK(st.channel_message_counts.at(2) == 100);
  CHECK(st.chunk_count == r.chunks().size());
  CHECK(r.chunks().size() > 10);
  std::string bytes = slurp(path);
  uint64_t prev_end = 0;
  for (auto& c : r.chunks()) {
    REQUIRE(c.offset + c.length <= bytes.size());
    CHECK(static_cast<uint8_t>(bytes[c.offset]) == 0x06);  // a Chunk record starts there
    uint64_t len;
    std::memcpy(&len, bytes.data() + c.offset + 1, 8);
    CHECK(len + 9 == c.length);
    CHECK(c.offset >= prev_end);
    CHECK(static_cast<uint8_t>(bytes[c.offset + c.length]) == 0x07);  // its message indexes follow
    prev_end = c.offset + c.length;
  }
  CHECK(bytes.substr(0, 8) == std::string("\x89MCAP0\r\n", 8));
  CHECK(bytes.substr(bytes.size() - 8) == std::string("\x89MCAP0\r\n", 8));
}

TEST_CASE("messages come in log-time order across chunks, filtered by topic and time", "[mcap]") {
  TempDir d;
  std::string path = d.path() + "/o.mcap";
  auto msgs = write_file(path, Compression::Lz4, 16 * 1024, 300, true);
  Reader r(path);
  auto got = read_all(r);
  REQUIRE(got.size() == msgs.size());
  for (std::size_t i = 1; i < got.size(); ++i) CHECK(got[i - 1].log <= got[i].log);
  ReadOptions o;
  o.topics = {"/b"};
  o.start_ns = 1'100'000'000;
  o.end_ns = 1'200'000'000;
  auto some = read_all(r, o);
  std::size_t want = 0;
  for (auto& m : msgs) want += m.ch == 2 && m.log >= *o.start_ns && m.log < *o.end_ns;
  CHECK(some.size() == want);
  CHECK(want > 10);
  for (auto& m : some) {
    CHECK(m.ch == 2);
    CHECK(m.log >= *o.start_ns);
    CHECK(m.log < *o.end_ns);
  }
  int n = 0;
  r.for_each([&](const MessageView&) { return ++n < 5; });
  CHECK(n == 5);
}

TEST_CASE("a file cut at any point is recovered up to its last complete chunk", "[mcap][recover]") {
  TempDir d;
  std::string path = d.path() + "/full.mcap";
  auto msgs = write_file(path, Compression::Zstd, 8 * 1024, 200);
  std::string bytes = slurp(path);
  Reader full(path);
  std::vector<ChunkInfo> chunks = full.chunks();
  REQUIRE(chunks.size() > 10);
  uint64_t data_end = chunks.back().offset + chunks.back().length;
  std::mt19937 rng(7);
  std::vector<uint64_t> cuts = {9, 20, chunks.front().offset, chunks.front().offset + 1, data_end, bytes.size() - 1};
  for (auto& c : chunks) cuts.push_back(c.offset + c.length), cuts.push_back(c.offset + c.length / 2);
  for (int i = 0; i < 60; ++i) cuts.push_back(rng() % bytes.size());
  uint64_t previous = 0;
  std::sort(cuts.begin(), cuts.end());
  for (uint64_t cut : cuts) {
    CAPTURE(cut);
    std::string in = d.path() + "/cut.mcap", out = d.path() + "/rec.mcap";
    spit(in, bytes.substr(0, cut));
    // The last complete chunk before the cut bounds what can be recovered.
    uint64_t last_time = 0;
    bool any = false;
    for (auto& c : chunks)
      if (c.offset + c.length <= cut) last_time = c.message_end_time, any = true;
    std::size_t want = 0;
    for (auto& m : msgs) want += any && m.log <= last_time;
    uint64_t header_len;
    std::memcpy(&header_len, bytes.data() + 9, 8);
    if (cut < 8 + 9 + header_len) {
      CHECK_THROWS_AS(recover(in, out), FormatError);  // not even a complete header: not MCAP
      continue;
    }
    auto res = recover(in, out);
    CHECK(res.messages == want);
    Reader r(out);
    CHECK(r.has_summary());
    auto got = read_all(r);
    REQUIRE(got.size() == want);
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].data == msgs[i].data);
      CHECK(got[i].log == msgs[i].log);
    }
    if (want) CHECK(r.channel("/a") != nullptr);
    CHECK(want >= previous);
    previous = want;
    // The strict reader refuses a partial record, naming the file and an offset.
    if (cut < data_end && res.valid_until < cut) {
      try {
        Reader strict(in);
        (void)read_all(strict);
        FAIL("a cut-off file was read without error");
      } catch (const FormatError& e) {
        CHECK(std::string(e.what()).find(in) == 0);
        CHECK(e.offset() <= cut);
      }
    }
  }
}

TEST_CASE("corrupt and non-MCAP files give an error naming the file, offset and what", "[mcap][corrupt]") {
  TempDir d;
  std::string text = d.write("notes.mcap", "this is not a recording\n");
  try {
    Reader r(text);
    FAIL("read a text file");
  } catch (const FormatError& e) {
    CHECK(e.offset() == 0);
    CHECK(std::string(e.what()).find("not an MCAP file") != std::string::npos);
    CHECK(std::string(e.what()).find(text) == 0);
  }
  std::string empty = d.write("empty.mcap", "");
  CHECK_THROWS_AS(Reader(empty), FormatError);
  CHECK_THROWS_AS(recover(empty, d.path() + "/x.mcap"), FormatError);

  std::string path = d.path() + "/good.mcap";
  write_file(path, Compression::None, 8 * 1024, 100);
  std::string bytes = slurp(path);
  Reader good(path);
  auto chunk = good.chunks().at(3);

  // A flipped payload byte inside a chunk: its CRC no longer matches.
  std::string bad = bytes;
  bad[chunk.offset + chunk.length - 10] ^= 0x5a;
  spit(d.path() + "/crc.mcap", bad);
  Reader r1(d.path() + "/crc.mcap");
  try {
    (void)read_all(r1);
    FAIL("corrupt chunk read");
  } catch (const FormatError& e) {
    CHECK(e.offset() == chunk.offset);
    CHECK(std::string(e.what()).find("CRC") != std::string::npos);
  }
  auto res = recover(d.path() + "/crc.mcap", d.path() + "/crc_rec.mcap");
  CHECK(res.chunks == 3);
  CHECK(res.stopped_because.find("CRC") != std::string::npos);

  // A record length pointing past the end of the file.
  bad = bytes;
  uint64_t huge = 1ull << 40;
  std::memcpy(bad.data() + chunk.offset + 1, &huge, 8);
  spit(d.path() + "/len.mcap", bad);
  Reader r2(d.path() + "/len.mcap");  // the summary still indexes it
  CHECK_THROWS_AS(read_all(r2), FormatError);

  // A flipped byte in the summary.
  bad = bytes;
  bad[bytes.size() - 8 - 29 - 20] ^= 0x01;
  spit(d.path() + "/sum.mcap", bad);
  try {
    Reader r3(d.path() + "/sum.mcap");
    FAIL("corrupt summary accepted");
  } catch (const FormatError& e) {
    CHECK(std::string(e.what()).find("summary") != std::string::npos);
  }
}

TEST_CASE("a file without a summary is read by a linear scan", "[mcap]") {
  TempDir d;
  std::string path = d.path() + "/f.mcap";
  auto msgs = write_file(path, Compression::Zstd, 16 * 1024, 90);
  std::string bytes = slurp(path);
  Reader full(path);
  uint64_t end = full.chunks().back().offset + full.chunks().back().length;
  // Cut right after the last chunk's message indexes: a clean record boundary.
  std::size_t cut = bytes.find(std::string("\x0f\x04\x00\x00\x00\x00\x00\x00\x00", 9), end);
  REQUIRE(cut != std::string::npos);
  spit(d.path() + "/nosum.mcap", bytes.substr(0, cut));
  Reader r(d.path() + "/nosum.mcap");
  CHECK_FALSE(r.has_summary());
  CHECK(r.statistics().message_count == msgs.size());
  CHECK(r.channels().size() == 3);
  CHECK(read_all(r).size() == msgs.size());
}

namespace {

std::string to_hex(std::span<const uint8_t> d) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : d) s += {digits[b >> 4], digits[b & 15]};
  return s;
}

}  // namespace

// Files written by another MCAP writer (@mcap/core, tests/npm/write_variants.mjs): every
// combination of its options, the same recording in each. Run by ctest
// unit_mcap_npm_variants (tests/npm/run_variants.sh), which writes them first.
TEST_CASE("every MCAP variant of @mcap/core's writer is read with the right counts and content", "[.npm_variants]") {
  const char* dir_env = std::getenv("DOCKLINE_NPM_VARIANTS");
  REQUIRE(dir_env);
  const std::string dir = dir_env;
  YAML::Node e = YAML::LoadFile(dir + "/expect.json");
  struct Expected { std::string topic; uint32_t seq; uint64_t log, pub; std::string data; };
  std::vector<Expected> want;
  std::map<std::string, uint64_t> per_topic;
  for (const auto& m : e["messages"]) {
    want.push_back({m["topic"].as<std::string>(), m["sequence"].as<uint32_t>(), m["log_time"].as<uint64_t>(),
                    m["publish_time"].as<uint64_t>(), m["data"].IsNull() ? "" : m["data"].as<std::string>()});
    per_topic[want.back().topic]++;
  }
  REQUIRE(want.size() == 60);
  std::size_t files = 0;
  for (const auto& f : e["files"]) {
    const std::string file = dir + "/" + f["file"].as<std::string>();
    YAML::Emitter opts;
    opts << YAML::Flow << f["options"];
    CAPTURE(file, std::string(opts.c_str()));
    Reader r(file);
    // Channels with their schemas (none for the json channel), metadata and ids.
    CHECK(r.channels().size() == 4);
    for (const auto& kv : e["channels"]) {
      const auto topic = kv.first.as<std::string>();
      const auto schema = kv.second.IsNull() ? std::string() : kv.second.as<std::string>();
      const Channel* c = r.channel(topic);
      REQUIRE(c);
      const Schema* s = r.schema_of(*c);
      if (schema.empty()) {
        CHECK(c->schema_id == 0);
        CHECK(s == nullptr);
      } else {
        REQUIRE(s);
        CHECK(s->name == schema);
      }
    }
    CHECK(r.channel("/a")->metadata == std::map<std::string, std::string>{{"k", "v"}});
    const uint16_t first_id = f["options"]["startChannelId"].as<uint16_t>();
    CHECK(r.channels().begin()->first == first_id);
    // Statistics: read from the file or counted.
    const Statistics& st = r.statistics();
    CHECK(st.message_count == 60);
    CHECK(st.message_start_time == want.front().log);
    CHECK(st.message_end_time == want.back().log);
    for (auto& [topic, n] : per_topic) {
      auto it = st.channel_message_counts.find(r.channel(topic)->id);
      CHECK((it != st.channel_message_counts.end() ? it->second : 0) == n);
    }
    // Every message, in log-time order (ties in file order), with its bytes.
    std::vector<Expected> got;
    r.for_each([&](const MessageView& m) {
      got.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time, to_hex(m.data)});
      return true;
    });
    REQUIRE(got.size() == want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      CHECK(got[i].topic == want[i].topic);
      CHECK(got[i].seq == want[i].seq);
      CHECK(got[i].log == want[i].log);
      CHECK(got[i].pub == want[i].pub);
      CHECK(got[i].data == want[i].data);
    }
    // The channel registered half-way, alone, and a window of time.
    std::size_t late = 0, window = 0;
    r.for_each({{"/late"}, {}, {}}, [&](const MessageView&) { return ++late, true; });
    CHECK(late == per_topic["/late"]);
    const uint64_t lo = want[30].log, hi = want[45].log;
    r.for_each({{}, lo, hi}, [&](const MessageView& m) { CHECK((m.log_time >= lo && m.log_time < hi)); return ++window, true; });
    CHECK(window == static_cast<std::size_t>(std::count_if(want.begin(), want.end(), [&](auto& w) { return w.log >= lo && w.log < hi; })));
    // Attachments and metadata, from their indexes or found in the data section.
    REQUIRE(r.attachments().size() == e["attachments"].size());
    for (std::size_t i = 0; i < r.attachments().size(); ++i) {
      const auto& a = r.attachments()[i];
      const auto& x = e["attachments"][i];
      CHECK(a.name == x["name"].as<std::string>());
      CHECK(a.media_type == x["media_type"].as<std::string>());
      CHECK(a.log_time == x["log_time"].as<uint64_t>());
      CHECK(a.create_time == x["create_time"].as<uint64_t>());
      CHECK(to_hex(r.attachment_data(a)) == (x["data"].IsNull() ? "" : x["data"].as<std::string>()));
    }
    REQUIRE(r.metadata().size() == e["metadata"].size());
    for (std::size_t i = 0; i < r.metadata().size(); ++i) {
      const auto& m = r.metadata()[i];
      CHECK(m.name == e["metadata"][i]["name"].as<std::string>());
      std::map<std::string, std::string> kv;
      for (const auto& p : e["metadata"][i]["metadata"]) kv[p.first.as<std::string>()] = p.second.as<std::string>();
      CHECK(m.metadata == kv);
    }
    ++files;
  }
  CHECK(files == e["files"].size());
  CHECK(files >= 1000);
  // bag info lists them too (the first file: unchunked, no summary records at all).
  dockline::testing::Child info({dockline::testing::dockline_bin(), "bag", "info", dir + "/" + e["files"][0]["file"].as<std::string>()});
  REQUIRE(info.wait_exit(30) == 0);
  const std::string out = info.output();
  CHECK(out.find("messages:     60") != std::string::npos);
  CHECK(out.find("/json  [no schema]  count=18") != std::string::npos);
  CHECK(out.find("/late  [test::Point]  count=8") != std::string::npos);
  CHECK(out.find("attachments:  2\n  calib.yaml  [application/yaml]  8 bytes") != std::string::npos);
  CHECK(out.find("metadata:     2\n  run  seed=7  who=npm\n  empty\n") != std::string::npos);
}

namespace {

// Equal as JSON values: the same keys and lengths; numbers by value (64-bit integers by
// their digits, doubles within 1e-12 relative); `path` names the first difference.
bool same_json(const YAML::Node& a, const YAML::Node& b, const std::string& path, std::string* diff) {
  auto differ = [&](const std::string& what) { return *diff = path + ": " + what, false; };
  if (a.IsMap() != b.IsMap() || a.IsSequence() != b.IsSequence()) return differ("different kinds");
  if (a.IsMap()) {
    if (a.size() != b.size()) return differ(std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " fields");
    for (const auto& kv : a) {
      const auto k = kv.first.as<std::string>();
      if (!b[k]) return differ("no field " + k);
      if (!same_json(kv.second, b[k], path + "." + k, diff)) return false;
    }
    return true;
  }
  if (a.IsSequence()) {
    if (a.size() != b.size()) return differ(std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " elements");
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!same_json(a[i], b[i], path + "[" + std::to_string(i) + "]", diff)) return false;
    return true;
  }
  const auto x = a.Scalar(), y = b.Scalar();
  if (x == y) return true;
  char* ex = nullptr;
  char* ey = nullptr;
  const double dx = std::strtod(x.c_str(), &ex), dy = std::strtod(y.c_str(), &ey);
  const bool numbers = !x.empty() && !y.empty() && *ex == 0 && *ey == 0;
  if (numbers && x.find_first_of(".eE") == std::string::npos && y.find_first_of(".eE") == std::string::npos)
    return differ(x + " vs " + y);  // integers: digit for digit
  if (numbers && std::abs(dx - dy) <= 1e-12 * std::max(std::abs(dx), std::abs(dy))) return true;
  return differ("'" + x + "' vs '" + y + "'");
}

}  // namespace

// A rosbag2-style file of ROS 2 types written by @foxglove/rosmsg2-serialization
// (tests/npm/write_ros2_bag.mjs), and a file of a foreign omgidl type written by
// @foxglove/omgidl-serialization: `bag echo` decodes both from their schemas alone.
TEST_CASE("bag echo prints the values of ROS 2 messages from ros2msg schemas and of another writer's omgidl types", "[.npm_ros2]") {
  const char* dir_env = std::getenv("DOCKLINE_NPM_VARIANTS");
  REQUIRE(dir_env);
  const std::string file = std::string(dir_env) + "/ros2.mcap";
  YAML::Node expect = YAML::LoadFile(std::string(dir_env) + "/ros2.json");
  // `bag echo --json` of a topic prints one line per message, each the value written.
  auto check_echo = [](const std::string& f, const std::string& topic, const YAML::Node& want) {
    CAPTURE(f, topic);
    dockline::testing::Child echo({dockline::testing::dockline_bin(), "bag", "echo", f, topic, "--json"});
    REQUIRE(echo.wait_exit(30) == 0);
    std::istringstream lines(echo.output());
    std::string line;
    std::size_t i = 0;
    while (std::getline(lines, line)) {
      if (line.empty()) continue;
      REQUIRE(i < want.size());
      std::string diff;
      CAPTURE(line);
      CHECK(same_json(want[i], YAML::Load(line), topic, &diff));
      if (!diff.empty()) FAIL_CHECK(diff);
      ++i;
    }
    CHECK(i == want.size());
  };
  for (const char* topic : {"/chatter", "/everything", "/empty"}) check_echo(file, topic, expect[topic]);
  // Another writer's omgidl schema (tests/npm/write_omgidl_bag.mjs): decoded from the IDL text.
  const std::string omg = std::string(dir_env) + "/omgidl.mcap";
  check_echo(omg, "/pose", YAML::LoadFile(std::string(dir_env) + "/omgidl.json")["/pose"]);
  // YAML, and -n.
  dockline::testing::Child yaml({dockline::testing::dockline_bin(), "bag", "echo", file, "/chatter", "-n", "2"});
  REQUIRE(yaml.wait_exit(30) == 0);
  CHECK(yaml.output() == "data: hello 0\n---\ndata: ''\n---\n");
  // Bad requests say what and where.
  dockline::testing::Child none({dockline::testing::dockline_bin(), "bag", "echo", file, "/nope"});
  REQUIRE(none.wait_exit(30) == 2);
  CHECK(none.output().find("no topic /nope (topics: /chatter, /everything, /empty)") != std::string::npos);
  // rosbag2's QoS, summarised by bag info.
  dockline::testing::Child info({dockline::testing::dockline_bin(), "bag", "info", file});
  REQUIRE(info.wait_exit(30) == 0);
  CHECK(info.output().find("/chatter  [std_msgs/msg/String]  count=12") != std::string::npos);
  CHECK(info.output().find("count=12  rate=10.91 Hz  encoding=cdr  qos=reliable volatile\n") != std::string::npos);
}

// A recording over several files: a rosbag2 bag (metadata.yaml), dockline's own split
// files, files whose times interleave, and the errors.
TEST_CASE("a bag of split files opens as one: joined channels, added counts, messages in order", "[mcap][bag]") {
  TempDir d;
  // Three files, each numbering its own schemas and channels (file 1 adds /c first, so
  // its /a has another id), times in sequence: 0-9, 10-19, 20-29 (ms).
  auto write = [&](const std::string& name, int from, bool c_first) {
    Writer w(d.path() + "/" + name, {});
    uint16_t sc = 0, chc = 0;
    if (c_first) {
      sc = w.add_schema("pkg::C_", "omgidl", "module pkg { struct C_ { long c; }; };");
      chc = w.add_channel(sc, "/c", "cdr");
    }
    uint16_t sa = w.add_schema("pkg::A_", "omgidl", "module pkg { struct A_ { long x; }; };");
    uint16_t cha = w.add_channel(sa, "/a", "cdr", {{"qos", "q"}});
    for (int i = from; i < from + 10; ++i) {
      std::vector<uint8_t> b{static_cast<uint8_t>(i)};
      w.write(cha, static_cast<uint32_t>(i), static_cast<uint64_t>(i) * 1'000'000, 0, b);
      if (chc && i % 2) w.write(chc, static_cast<uint32_t>(i), static_cast<uint64_t>(i) * 1'000'000, 0, b);
    }
    w.close();
  };
  write("bag_0.mcap", 0, false);
  write("bag_1.mcap", 10, true);
  write("bag_2.mcap", 20, false);
  auto check = [&](const Bag& b) {
    CHECK(b.files().size() == 3);
    CHECK(b.channels().size() == 2);
    CHECK(b.schemas().size() == 2);
    const Channel* a = b.channel("/a");
    REQUIRE(a);
    CHECK(b.schema_of(*a)->name == "pkg::A_");
    CHECK(a->metadata.at("qos") == "q");
    CHECK(b.statistics().message_count == 35);
    CHECK(b.statistics().channel_message_counts.at(a->id) == 30);
    CHECK(b.statistics().channel_message_counts.at(b.channel("/c")->id) == 5);
    CHECK(b.statistics().message_start_time == 0);
    CHECK(b.statistics().message_end_time == 29'000'000);
    std::vector<std::pair<std::string, uint32_t>> got;
    b.for_each([&](const MessageView& m) { return got.emplace_back(m.channel->topic, m.sequence), true; });
    REQUIRE(got.size() == 35);
    for (std::size_t i = 1; i < got.size(); ++i) CHECK(got[i - 1].second <= got[i].second);
    std::size_t n = 0;
    b.for_each({{"/c"}, {}, {}}, [&](const MessageView& m) { CHECK(m.channel->topic == "/c"); return ++n, true; });
    CHECK(n == 5);
  };
  // dockline's own split files: the directory.
  check(Bag(d.path()));
  // rosbag2: metadata.yaml lists them (here out of time order: read in time order anyway).
  d.write("metadata.yaml",
          "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  relative_file_paths:\n"
          "    - bag_1.mcap\n    - bag_0.mcap\n    - bag_2.mcap\n");
  check(Bag(d.path()));
  check(Bag(d.path() + "/metadata.yaml"));
  Bag one(d.path() + "/bag_1.mcap");
  CHECK(one.files().size() == 1);
  CHECK(one.statistics().message_count == 15);
  // Files whose times interleave: merged.
  TempDir o;
  Writer w1(o.path() + "/x_0.mcap", {}), w2(o.path() + "/x_1.mcap", {});
  uint16_t c1 = w1.add_channel(0, "/t", "json"), c2 = w2.add_channel(0, "/t", "json");
  for (uint32_t i = 0; i < 20; ++i) {
    std::vector<uint8_t> b{'1'};
    (i % 2 ? w2 : w1).write(i % 2 ? c2 : c1, i, i * 1000, 0, b);
  }
  w1.close();
  w2.close();
  Bag mixed(o.path());
  std::vector<uint32_t> seqs;
  mixed.for_each([&](const MessageView& m) { return seqs.push_back(m.sequence), true; });
  REQUIRE(seqs.size() == 20);
  for (uint32_t i = 0; i < 20; ++i) CHECK(seqs[i] == i);
  CHECK(mixed.channels().size() == 1);
  CHECK(mixed.schema_of(mixed.channels().begin()->second) == nullptr);
  // Errors name the file and what.
  auto error_of = [](const std::string& p) {
    try {
      Bag b(p);
    } catch (const dockline::Error& e) {
      return std::string(e.what());
    }
    return std::string("opened");
  };
  TempDir e;
  CHECK(error_of(e.path()) == e.path() + ": no metadata.yaml and no split files (NAME_0.mcap, NAME_1.mcap, ...)");
  e.write("metadata.yaml", "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths: [gone_0.mcap]\n");
  CHECK(error_of(e.path()) == e.path() + "/metadata.yaml: lists gone_0.mcap, which is not a file in " + e.path());
  e.write("metadata.yaml", "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: [a.db3]\n");
  CHECK(error_of(e.path()) == e.path() + "/metadata.yaml: storage 'sqlite3' (only mcap bags are read; sqlite3 bags are not)");
  e.write("metadata.yaml", "just: text\n");
  CHECK(error_of(e.path()) == e.path() + "/metadata.yaml: no rosbag2_bagfile_information: not a rosbag2 metadata.yaml");
  e.write("metadata.yaml", "a: [\n");
  CHECK(error_of(e.path()).find(e.path() + "/metadata.yaml:") == 0);
}

TEST_CASE("attachments and metadata are written, indexed and carried through recovery", "[mcap][recover]") {
  TempDir d;
  const std::string path = d.path() + "/att.mcap";
  const std::string calib = "camera_matrix: [1, 0, 0]\n";
  {
    WriterOptions o;
    o.compression = Compression::Zstd;
    o.chunk_size = 1024;
    Writer w(path, o);
    uint16_t sid = w.add_schema("S", "jsonschema", "{}");
    uint16_t ch = w.add_channel(sid, "/t", "json");
    std::vector<uint8_t> msg(300, 'x');
    for (uint32_t i = 0; i < 10; ++i) w.write(ch, i, 1000 + i, 1000 + i, msg);
    w.add_attachment("calibration.yaml", "application/yaml", 1005, 999, std::span(reinterpret_cast<const uint8_t*>(calib.data()), calib.size()));
    w.add_metadata("mission", {{"scenario", "default.yaml"}, {"seed", "12"}});
    for (uint32_t i = 10; i < 20; ++i) w.write(ch, i, 1000 + i, 1000 + i, msg);
    w.close();
  }
  auto check = [&](const std::string& file, bool summary) {
    Reader r(file);
    CHECK(r.has_summary() == summary);
    REQUIRE(r.attachments().size() == 1);
    const auto& a = r.attachments()[0];
    CHECK(a.name == "calibration.yaml");
    CHECK(a.media_type == "application/yaml");
    CHECK(a.log_time == 1005);
    CHECK(a.create_time == 999);
    auto data = r.attachment_data(a);  // CRC-checked
    CHECK(std::string(reinterpret_cast<const char*>(data.data()), data.size()) == calib);
    REQUIRE(r.metadata().size() == 1);
    CHECK(r.metadata()[0].name == "mission");
    CHECK(r.metadata()[0].metadata.at("seed") == "12");
    CHECK(r.statistics().attachment_count == 1);
    CHECK(r.statistics().metadata_count == 1);
    CHECK(r.statistics().message_count == 20);
    // The index points at the record itself: an Attachment opcode at its offset.
    std::string bytes = slurp(file);
    CHECK(static_cast<uint8_t>(bytes.at(a.offset)) == 0x09);
    CHECK(static_cast<uint8_t>(bytes.at(r.metadata()[0].offset)) == 0x0C);
  };
  check(path, true);
  // Cut off before the summary (a recorder killed after the attachment): recovery carries
  // the attachment and the metadata into the rebuilt file.
  std::string bytes = slurp(path);
  Reader full(path);
  spit(d.path() + "/cut.mcap", bytes.substr(0, full.chunks().back().offset + full.chunks().back().length));
  auto res = recover(d.path() + "/cut.mcap", d.path() + "/rec.mcap");
  CHECK(res.attachments == 1);
  CHECK(res.metadata == 1);
  CHECK(res.messages == 20);
  check(d.path() + "/rec.mcap", true);
  // For tests/npm/run_variants.sh: @mcap/core reads these through their summary indexes.
  if (const char* keep = std::getenv("DOCKLINE_NPM_VARIANTS")) {
    spit(std::string(keep) + "/dockline_attachments.mcap", bytes);
    spit(std::string(keep) + "/dockline_attachments_recovered.mcap", slurp(d.path() + "/rec.mcap"));
  }
  // A damaged attachment ends the recovery there, named.
  std::string bad = bytes;
  bad[full.attachments()[0].offset + full.attachments()[0].length - 8] ^= 0x20;  // a byte of the data
  spit(d.path() + "/badatt.mcap", bad.substr(0, full.chunks().back().offset + full.chunks().back().length));
  auto res2 = recover(d.path() + "/badatt.mcap", d.path() + "/rec2.mcap");
  CHECK(res2.attachments == 0);
  CHECK(res2.stopped_because.find("attachment 'calibration.yaml': CRC mismatch") != std::string::npos);
}
