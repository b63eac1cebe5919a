// dockline_msgs reflection: tables match the idlc C structs and descriptors, names follow
// the ROS 2 conventions, lookup accepts every name form, printers produce valid JSON /
// YAML, schemas are self-contained.
#include <catch2/catch.hpp>

#include "dockline/msgs.hpp"
#include "dockline/reflect.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/version.h>

#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

namespace r = dockline::reflect;

namespace {

// Minimal JSON syntax check (RFC 8259), enough to tell valid output from invalid.
class JsonChecker {
 public:
  explicit JsonChecker(std::string_view s) : s_(s) {}
  bool valid() {
    ws();
    if (!value()) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  bool value() {
    if (i_ >= s_.size()) return false;
    char c = s_[i_];
    if (c == '{') return object();
    if (c == '[') return array();
    if (c == '"') return string();
    if (c == '-' || (c >= '0' && c <= '9')) return number();
    return literal("true") || literal("false") || literal("null");
  }
  bool object() {
    ++i_;
    ws();
    if (peek('}')) return ++i_, true;
    while (true) {
      ws();
      if (!string()) return false;
      ws();
      if (!peek(':')) return false;
      ++i_;
      ws();
      if (!value()) return false;
      ws();
      if (peek('}')) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool array() {
    ++i_;
    ws();
    if (peek(']')) return ++i_, true;
    while (true) {
      ws();
      if (!value()) return false;
      ws();
      if (peek(']')) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool string() {
    if (!peek('"')) return false;
    ++i_;
    while (i_ < s_.size()) {
      auto c = static_cast<unsigned char>(s_[i_]);
      if (c == '"') return ++i_, true;
      if (c < 0x20) return false;
      if (c == '\\') {
        ++i_;
        if (i_ >= s_.size()) return false;
        char e = s_[i_];
        if (e == 'u') {
          for (int k = 1; k <= 4; ++k)
            if (i_ + k >= s_.size() || !std::isxdigit(static_cast<unsigned char>(s_[i_ + k]))) return false;
          i_ += 4;
        } else if (std::string_view("\"\\/bfnrt").find(e) == std::string_view::npos) {
          return false;
        }
      }
      ++i_;
    }
    return false;
  }
  bool number() {
    static const std::regex re(R"(^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
    std::match_results<std::string_view::const_iterator> m;
    if (!std::regex_search(s_.begin() + static_cast<std::ptrdiff_t>(i_), s_.end(), m, re)) return false;
    i_ += static_cast<std::size_t>(m.length(0));
    return true;
  }
  bool literal(std::string_view w) {
    if (s_.substr(i_, w.size()) != w) return false;
    i_ += w.size();
    return true;
  }
  bool peek(char c) const { return i_ < s_.size() && s_[i_] == c; }
  void ws() {
    while (i_ < s_.size() && std::string_view(" \t\r\n").find(s_[i_]) != std::string_view::npos) ++i_;
  }
  std::string_view s_;
  std::size_t i_ = 0;
};

bool is_valid_json(std::string_view s) { return JsonChecker(s).valid(); }

char* str(const char* s) { return const_cast<char*>(s); }

template <typename Seq, typename T, std::size_t N>
void point_at(Seq& seq, T (&data)[N]) {
  seq._maximum = static_cast<uint32_t>(N);
  seq._length = static_cast<uint32_t>(N);
  seq._buffer = data;
  seq._release = false;
}

const r::Field* field(const r::TypeInfo& t, std::string_view name) {
  for (const auto& f : t.fields)
    if (name == f.name) return &f;
  return nullptr;
}

const r::TypeInfo& type(std::string_view name) {
  const r::TypeInfo* t = r::find_type(name);
  REQUIRE(t != nullptr);
  return *t;
}

}  // namespace

TEST_CASE("every type has a topic descriptor named like its DDS type", "[msgs][reflect]") {
  REQUIRE(r::all_types().size() >= 30);
  for (const r::TypeInfo* t : r::all_types()) {
    INFO(t->dds_name);
    REQUIRE(t->desc != nullptr);
    CHECK(std::string_view(t->desc->m_typename) == t->dds_name);
    CHECK(t->desc->m_size == t->size);
  }
}

TEST_CASE("type names follow the ROS 2 dds_ convention", "[msgs][reflect]") {
  const std::regex dds(R"(^dockline_msgs::msg::dds_::([A-Z][A-Za-z0-9]*)_$)");
  for (const r::TypeInfo* t : r::all_types()) {
    INFO(t->dds_name);
    std::cmatch m;
    REQUIRE(std::regex_match(t->dds_name, m, dds));
    const std::string base = m[1].str();
    CHECK(std::string(t->ros_name) == "dockline_msgs/msg/" + base);
    CHECK(std::string(t->c_name) == "dockline_msgs_msg_dds__" + base + "_");
  }
}

TEST_CASE("field tables match the idlc C structs", "[msgs][reflect]") {
  const auto& header = type("Header_");
  REQUIRE(header.fields.size() == 2);
  CHECK(std::string_view(header.fields[0].name) == "stamp_ns");
  CHECK(header.fields[0].kind == r::Kind::Int64);
  CHECK(header.fields[0].offset == offsetof(dockline_msgs_msg_dds__Header_, stamp_ns));
  CHECK(std::string_view(header.fields[0].unit) == "ns");
  CHECK(std::string_view(header.fields[1].name) == "frame_id");
  CHECK(header.fields[1].kind == r::Kind::String);
  CHECK(header.fields[1].offset == offsetof(dockline_msgs_msg_dds__Header_, frame_id));
  CHECK(header.size == sizeof(dockline_msgs_msg_dds__Header_));

  const auto& sonar = type("SonarImage_");
  CHECK(sonar.size == sizeof(dockline_msgs_msg_dds__SonarImage_));
  const auto* data = field(sonar, "data");
  REQUIRE(data != nullptr);
  CHECK(data->is_sequence);
  CHECK(data->kind == r::Kind::Octet);
  CHECK(data->offset == offsetof(dockline_msgs_msg_dds__SonarImage_, data));
  const auto* az = field(sonar, "beam_azimuths");
  REQUIRE(az != nullptr);
  CHECK(az->kind == r::Kind::Float);
  CHECK(std::string_view(az->unit) == "rad");
  const auto* hdr = field(sonar, "header");
  REQUIRE(hdr != nullptr);
  CHECK(hdr->kind == r::Kind::Struct);
  CHECK(hdr->struct_type == &header);

  const auto& info = type("CameraInfo");
  const auto* k = field(info, "k");
  REQUIRE(k != nullptr);
  CHECK(k->array_len == 9);
  CHECK(k->kind == r::Kind::Double);
  CHECK(!k->is_sequence);
  CHECK(k->offset == offsetof(dockline_msgs_msg_dds__CameraInfo_, k));

  const auto& hb = type("Heartbeat_");
  const auto* subs = field(hb, "subscriptions");
  REQUIRE(subs != nullptr);
  CHECK(subs->is_sequence);
  CHECK(subs->kind == r::Kind::Struct);
  CHECK(subs->struct_type == r::find_type("TopicCounters_"));
  CHECK(r::element_size(*subs) == sizeof(dockline_msgs_msg_dds__TopicCounters_));
}

TEST_CASE("every type's fields lie inside the struct in declaration order", "[msgs][reflect]") {
  for (const r::TypeInfo* t : r::all_types()) {
    INFO(t->dds_name);
    REQUIRE(!t->fields.empty());
    std::size_t end = 0;
    for (const auto& f : t->fields) {
      INFO(f.name);
      CHECK(f.offset >= end);
      const std::size_t one = f.is_sequence ? sizeof(dds_sequence_t) : r::element_size(f);
      end = f.offset + one * (f.array_len ? f.array_len : 1);
      CHECK(end <= t->size);
      if (f.kind == r::Kind::Struct) CHECK(f.struct_type != nullptr);
      else CHECK(std::string_view(f.unit) != "");  // units on every non-struct field
    }
  }
}

TEST_CASE("find_type accepts every name form", "[msgs][reflect]") {
  const r::TypeInfo* t = r::find_type("dockline_msgs::msg::dds_::SonarImage_");
  REQUIRE(t != nullptr);
  CHECK(std::string_view(t->c_name) == "dockline_msgs_msg_dds__SonarImage_");
  CHECK(r::find_type("dockline_msgs/msg/SonarImage") == t);
  CHECK(r::find_type("dockline_msgs_msg_dds__SonarImage_") == t);
  CHECK(r::find_type("SonarImage") == t);
  CHECK(r::find_type("SonarImage_") == t);
  CHECK(r::find_type("::dockline_msgs::msg::dds_::SonarImage_") == t);
  CHECK(r::find_type("SonarDetection") != r::find_type("SonarDetections"));
  CHECK(r::find_type("NoSuchType") == nullptr);
  CHECK(r::find_type("") == nullptr);
}

TEST_CASE("constants belong to the struct named in their prefix", "[msgs][reflect]") {
  const auto& hb = type("Heartbeat_");
  REQUIRE(hb.constants.size() == 4);
  bool found = false;
  for (const auto& c : hb.constants) {
    if (std::string_view(c.name) == "Heartbeat__STATE_ACTIVE") {
      found = true;
      CHECK(std::string_view(c.type) == "uint8");
      CHECK(std::string_view(c.value) == "1");
    }
  }
  CHECK(found);
  CHECK(type("GuidanceState_").constants.size() == 14);
  CHECK(type("SonarDetection_").constants.empty());
  for (const auto& c : type("NavState_").constants) CHECK(std::string_view(c.name).starts_with("NavState__"));
}

TEST_CASE("to_json of a Heartbeat_ is valid JSON with the values", "[msgs][reflect]") {
  dockline_msgs_msg_dds__TopicCounters_ subs[2] = {{str("sonar/image"), 3, 0}, {str("nav/state"), 18446744073709551615ull, 2}};
  dockline_msgs_msg_dds__Heartbeat_ hb{};
  hb.header.stamp_ns = -1234567890123;
  hb.header.frame_id = str("");
  hb.node = str("/vehicle/sonar_driver");
  hb.type = str("dockline::sonar_driver::SonarDriver");
  hb.host = str("auv");
  hb.pid = 4242;
  hb.state = dockline_msgs_msg_dds__Heartbeat__STATE_ACTIVE;
  hb.reason = str("");
  hb.callbacks = 7;
  hb.callback_time_mean_s = 0.1 + 0.2;
  hb.callback_time_max_s = 0.25;
  point_at(hb.subscriptions, subs);

  const std::string json = r::to_json(type("Heartbeat_"), &hb);
  INFO(json);
  CHECK(is_valid_json(json));
  CHECK(json.find('\n') == std::string::npos);
  CHECK(json.find(R"("header":{"stamp_ns":-1234567890123,"frame_id":""})") != std::string::npos);
  CHECK(json.find(R"("node":"/vehicle/sonar_driver")") != std::string::npos);
  CHECK(json.find(R"("pid":4242)") != std::string::npos);
  CHECK(json.find(R"("state":1)") != std::string::npos);
  CHECK(json.find(R"("callback_time_max_s":0.25)") != std::string::npos);
  CHECK(json.find(R"("subscriptions":[{"topic":"sonar/image","count":3,"dropped":0,"queued":0},{"topic":"nav/state","count":18446744073709551615,"dropped":2,"queued":0}])") != std::string::npos);
  CHECK(json.find(R"("publications":[])") != std::string::npos);

  // doubles read back exactly
  const auto pos = json.find(R"("callback_time_mean_s":)");
  REQUIRE(pos != std::string::npos);
  CHECK(std::strtod(json.c_str() + pos + 23, nullptr) == hb.callback_time_mean_s);
}

TEST_CASE("to_json of a SonarImage_ prints sequences, arrays and NaN as null", "[msgs][reflect]") {
  float az[3] = {-0.5f, 0.0f, 0.1f};
  float ranges[2] = {1.0f, 1.25f};
  uint8_t data[6] = {1, 2, 3, 4, 5, 255};
  dockline_msgs_msg_dds__SonarImage_ img{};
  img.header.stamp_ns = 5;
  img.header.frame_id = str("fls");
  img.ping_number = 42;
  img.n_beams = 3;
  img.n_bins = 2;
  point_at(img.beam_azimuths, az);
  point_at(img.ranges, ranges);
  point_at(img.data, data);
  img.dtype = dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8;
  img.gain = std::numeric_limits<double>::quiet_NaN();
  img.frequency = std::numeric_limits<double>::infinity();
  img.max_range = 25;

  const std::string json = r::to_json(type("SonarImage_"), &img);
  INFO(json);
  CHECK(is_valid_json(json));
  CHECK(json.find(R"("ping_number":42)") != std::string::npos);
  CHECK(json.find(R"("beam_azimuths":[-0.5,0.0,0.1])") != std::string::npos);  // floats print as floats
  CHECK(json.find(R"("ranges":[1.0,1.25])") != std::string::npos);
  CHECK(json.find(R"("data":[1,2,3,4,5,255])") != std::string::npos);
  CHECK(json.find(R"("gain":null)") != std::string::npos);
  CHECK(json.find(R"("frequency":null)") != std::string::npos);
  CHECK(json.find(R"("max_range":25.0)") != std::string::npos);

  dockline_msgs_msg_dds__CameraInfo_ info{};
  info.header.frame_id = str("cam");
  info.distortion_model = str("plumb_bob");
  info.k[0] = 1000.5;
  info.k[8] = 1;
  const std::string ij = r::to_json(type("CameraInfo_"), &info);
  INFO(ij);
  CHECK(is_valid_json(ij));
  CHECK(ij.find(R"("k":[1000.5,0.0,0.0,0.0,0.0,0.0,0.0,0.0,1.0])") != std::string::npos);
  CHECK(ij.find(R"("d":[])") != std::string::npos);
}

TEST_CASE("to_json escapes strings and keeps invalid UTF-8 valid", "[msgs][reflect]") {
  dockline_msgs_msg_dds__Header_ h{};
  h.stamp_ns = 0;
  h.frame_id = str("a\"b\\c\nd\x01 \xff \xc3\xa9");
  const std::string json = r::to_json(type("Header_"), &h);
  INFO(json);
  CHECK(is_valid_json(json));
  CHECK(json == "{\"stamp_ns\":0,\"frame_id\":\"a\\\"b\\\\c\\nd\\u0001 \\u00ff \xc3\xa9\"}");

  h.frame_id = nullptr;  // never from DDS, but a zeroed sample must still print
  CHECK(r::to_json(type("Header_"), &h) == R"({"stamp_ns":0,"frame_id":""})");
}

TEST_CASE("to_yaml prints like ros2 topic echo and elides long sequences", "[msgs][reflect]") {
  float az[2] = {-0.5f, 0.5f};
  uint8_t data[100] = {};
  dockline_msgs_msg_dds__SonarImage_ img{};
  img.header.stamp_ns = 5;
  img.header.frame_id = str("fls");
  point_at(img.beam_azimuths, az);
  point_at(img.data, data);
  img.gain = std::numeric_limits<double>::quiet_NaN();

  const std::string yaml = r::to_yaml(type("SonarImage_"), &img);
  INFO(yaml);
  CHECK(yaml.starts_with("header:\n  stamp_ns: 5\n  frame_id: fls\nping_number: 0\n"));
  CHECK(yaml.find("\nbeam_azimuths:\n- -0.5\n- 0.5\n") != std::string::npos);
  CHECK(yaml.find("\nranges: []\n") != std::string::npos);
  CHECK(yaml.find("\ndata: '[100 elements]'\n") != std::string::npos);
  CHECK(yaml.find("\ngain: .nan\n") != std::string::npos);
  CHECK(yaml.back() == '\n');

  const std::string full = r::to_yaml(type("SonarImage_"), &img, 0);
  CHECK(full.find("elements]") == std::string::npos);
  CHECK(full.find("\ndata:\n- 0\n") != std::string::npos);

  dockline_msgs_msg_dds__TopicCounters_ subs[1] = {{str("sonar/image"), 3, 0}};
  dockline_msgs_msg_dds__Heartbeat_ hb{};
  hb.header.frame_id = str("");
  hb.node = str("/vehicle/x");
  hb.type = str("true");
  hb.host = str("it's");
  hb.reason = str("line\nbreak");
  point_at(hb.subscriptions, subs);
  const std::string hy = r::to_yaml(type("Heartbeat_"), &hb);
  INFO(hy);
  CHECK(hy.find("\n  frame_id: ''\n") != std::string::npos);
  CHECK(hy.find("\nnode: /vehicle/x\n") != std::string::npos);
  CHECK(hy.find("\ntype: 'true'\n") != std::string::npos);
  CHECK(hy.find("\nhost: 'it''s'\n") != std::string::npos);
  CHECK(hy.find("\nreason: \"line\\nbreak\"\n") != std::string::npos);
  CHECK(hy.find("\nsubscriptions:\n- topic: sonar/image\n  count: 3\n  dropped: 0\n  queued: 0\npublications: []\n") != std::string::npos);
}

TEST_CASE("idl_schema is self-contained IDL of the type and its dependencies", "[msgs][reflect]") {
  const std::string schema = type("SonarImage_").idl_schema;
  INFO(schema);
  const auto header = schema.find("struct Header_");
  const auto sonar = schema.find("struct SonarImage_");
  REQUIRE(header != std::string::npos);
  REQUIRE(sonar != std::string::npos);
  CHECK(header < sonar);
  CHECK(schema.find("#include") == std::string::npos);
  CHECK(schema.find("module dockline_msgs {") != std::string::npos);
  CHECK(schema.find("module dds_ {") != std::string::npos);
  CHECK(schema.find("@final struct SonarImage_ {") != std::string::npos);
  CHECK(schema.find("const uint8 SonarImage__DTYPE_UINT8 = 0;") != std::string::npos);
  CHECK(schema.find("sequence<octet> data;") != std::string::npos);
  CHECK(schema.find("struct Heartbeat_") == std::string::npos);

  const std::string hb = type("Heartbeat_").idl_schema;
  CHECK(hb.find("struct TopicCounters_") < hb.find("struct Heartbeat_"));
}

// The reflect fuzz target's finding (issue 16): Cyclone 0.10.2's normaliser checks an
// XCDR2 8-byte member against 4 bytes and an array of N against 4N, so it accepts these
// truncated samples and swaps bytes past their end. normalize_cdr refuses them.
TEST_CASE("normalize_cdr refuses XCDR2 samples cut inside their last 8-byte members", "[msgs][reflect][fuzz]") {
  auto serialize = [](const dds_topic_descriptor_t& d, const void* sample, uint32_t xcdr) {
    dds_ostream_t os;
    dds_ostream_init(&os, 0, xcdr);
    dds_stream_write(&os, static_cast<const char*>(sample), d.m_ops);
    std::vector<char> out(os.m_buffer, os.m_buffer + os.m_index);
    dds_ostream_fini(&os);
    return out;
  };
  dockline_msgs_msg_dds__Clock_ clock{123456789, 2.5};
  dockline_msgs_msg_dds__MagneticField_ mag{};
  mag.header.frame_id = const_cast<char*>("mag");
  for (int i = 0; i < 9; ++i) mag.covariance[i] = i;
  struct Case { const dds_topic_descriptor_t* desc; const void* sample; uint32_t cut; };
  int cyclone_accepted = 0;  // cut samples Cyclone's normaliser alone accepts
  for (const Case& c : {Case{&dockline_msgs_msg_dds__Clock__desc, &clock, 4},
                        Case{&dockline_msgs_msg_dds__MagneticField__desc, &mag, 36}}) {
    for (uint32_t xcdr : {1u, 2u}) {
      for (bool swap : {false, true}) {
        CAPTURE(c.desc->m_typename, xcdr, swap);
        auto full = serialize(*c.desc, c.sample, xcdr);
        auto whole = full;
        if (!swap) CHECK(r::normalize_cdr(*c.desc, whole, swap, xcdr));  // native order: valid as written
        CHECK(whole.size() == full.size());
        for (uint32_t k = 1; k <= c.cut; ++k) {
          std::vector<char> cut(full.begin(), full.end() - k);
          // What Cyclone alone says (with room to overrun into): XCDR2 accepts the cut one.
          std::vector<char> room(cut);
          room.resize(2 * room.size() + 8);
          uint32_t off = 0;
          const bool cyclone = dds_stream_normalize_data(room.data(), &off, static_cast<uint32_t>(cut.size()), swap, xcdr,
                                                         c.desc->m_ops) != nullptr;
          if (xcdr == 1) CHECK_FALSE(cyclone);
          if (cyclone) CHECK(off > cut.size());
          cyclone_accepted += cyclone;
          CHECK_FALSE(r::normalize_cdr(*c.desc, cut, swap, xcdr));
          CHECK(cut.size() == full.size() - k);
        }
      }
    }
  }
  // On the Cyclone this was found with, the guard is what refuses them: every XCDR2 cut in
  // native order (4 + 36) and Clock_'s byte-swapped too (4; swapped, MagneticField_'s
  // frame_id length is nonsense and refused first). A later Cyclone may refuse them itself.
  if (std::string_view(DDS_VERSION) == "0.10.2") CHECK(cyclone_accepted == 44);
  std::vector<char> empty;
  CHECK_FALSE(r::normalize_cdr(dockline_msgs_msg_dds__Clock__desc, empty, false, 2));
}

// Run by tests/npm/run_ros2_msgs.sh (ctest ros2_msgs_npm): one sample of every dockline
// type with every field set (sequences of two, strings with a non-ASCII letter), as CDR
// bytes and as dockline's own decoding (reflect::to_json), with the type's constants, for
// @foxglove/rosmsg2-serialization to decode through the generated ROS 2 .msg files.
namespace {
void fill_element(const dockline::reflect::Field& f, unsigned char* p, uint64_t& k) {
  using dockline::reflect::Kind;
  const uint64_t v = ++k;
  switch (f.kind) {
    case Kind::Bool: *reinterpret_cast<bool*>(p) = v % 2; break;
    case Kind::Char: *reinterpret_cast<char*>(p) = static_cast<char>('a' + v % 26); break;
    case Kind::Octet:
    case Kind::UInt8: *p = static_cast<unsigned char>(v % 200 + 1); break;
    case Kind::Int8: *reinterpret_cast<int8_t*>(p) = static_cast<int8_t>(-static_cast<int>(v % 100)); break;
    case Kind::Int16: *reinterpret_cast<int16_t*>(p) = static_cast<int16_t>(-static_cast<int>(v * 7)); break;
    case Kind::UInt16: *reinterpret_cast<uint16_t*>(p) = static_cast<uint16_t>(v * 11); break;
    case Kind::Int32: *reinterpret_cast<int32_t*>(p) = -static_cast<int32_t>(v * 1001); break;
    case Kind::UInt32: *reinterpret_cast<uint32_t*>(p) = static_cast<uint32_t>(v * 70001); break;
    case Kind::Int64: *reinterpret_cast<int64_t*>(p) = -static_cast<int64_t>(v * 1000000007); break;  // below 2^53: exact in JSON
    case Kind::UInt64: *reinterpret_cast<uint64_t*>(p) = v * 1000000009; break;
    case Kind::Float: *reinterpret_cast<float*>(p) = static_cast<float>(v % 64) + 0.25f; break;  // exact in float32
    case Kind::Double: *reinterpret_cast<double*>(p) = static_cast<double>(v) / 3.0; break;
    case Kind::String: *reinterpret_cast<char**>(p) = dds_string_dup(("s" + std::to_string(v) + " \xc3\xa9").c_str()); break;
    case Kind::BoundedString: std::snprintf(reinterpret_cast<char*>(p), f.bound + 1, "b%llu", (unsigned long long)v); break;
    case Kind::Struct: break;  // filled by the caller
  }
}

void fill_sample(const dockline::reflect::TypeInfo& t, unsigned char* base, uint64_t& k);

void fill_one(const dockline::reflect::Field& f, unsigned char* p, uint64_t& k) {
  if (f.kind == dockline::reflect::Kind::Struct) fill_sample(*f.struct_type, p, k);
  else fill_element(f, p, k);
}

void fill_sample(const dockline::reflect::TypeInfo& t, unsigned char* base, uint64_t& k) {
  for (const auto& f : t.fields) {
    const std::size_t n = f.array_len ? f.array_len : 1;
    const std::size_t stride = f.is_sequence ? sizeof(dds_sequence_t) : dockline::reflect::element_size(f);
    for (std::size_t i = 0; i < n; ++i) {
      unsigned char* p = base + f.offset + i * stride;
      if (!f.is_sequence) {
        fill_one(f, p, k);
        continue;
      }
      auto* seq = reinterpret_cast<dds_sequence_t*>(p);
      const std::size_t es = dockline::reflect::element_size(f);
      seq->_buffer = static_cast<uint8_t*>(dds_alloc(2 * es));
      std::memset(seq->_buffer, 0, 2 * es);
      seq->_length = seq->_maximum = 2;
      seq->_release = true;
      for (std::size_t j = 0; j < 2; ++j) fill_one(f, seq->_buffer + j * es, k);
    }
  }
}
}  // namespace

TEST_CASE("samples of every type for the ROS 2 message check", "[.npm_ros2_msgs]") {
  const char* out = std::getenv("DOCKLINE_NPM_OUT");
  REQUIRE(out);
  std::string json = "{\"types\": [\n";
  uint64_t k = 0;
  bool first = true;
  for (const auto* t : dockline::reflect::all_types()) {
    auto s = dockline::reflect::make_sample(*t);
    fill_sample(*t, static_cast<unsigned char*>(s.get()), k);
    dds_ostream_t os;
    dds_ostream_init(&os, 0, 1);
    dds_stream_write(&os, static_cast<const char*>(s.get()), t->desc->m_ops);
    std::string hex = "00010000";
    char b[3];
    for (uint32_t i = 0; i < os.m_index; ++i) {
      std::snprintf(b, sizeof b, "%02x", static_cast<unsigned char*>(os.m_buffer)[i]);
      hex += b;
    }
    dds_ostream_fini(&os);
    std::string consts = "[";
    for (const auto& c : t->constants) {
      if (consts.size() > 1) consts += ",";
      consts += "{\"name\":";
      dockline::reflect::write_json_string(consts, c.name);
      consts += ",\"value\":";
      dockline::reflect::write_json_string(consts, c.value);
      consts += "}";
    }
    consts += "]";
    json += std::string(first ? "" : ",\n") + "{\"ros_name\": \"" + t->ros_name + "\", \"cdr\": \"" + hex +
            "\", \"constants\": " + consts + ", \"value\": " + dockline::reflect::to_json(*t, s.get()) + "}";
    first = false;
  }
  json += "\n]}\n";
  std::FILE* f = std::fopen((std::string(out) + "/samples.json").c_str(), "w");
  REQUIRE(f);
  std::fputs(json.c_str(), f);
  std::fclose(f);
  CHECK(k > 300);
}
