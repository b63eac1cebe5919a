// The Oculus protocol codec on real pings captured from an Oculus (tests/data/oculus,
// BSD-3, University of Washington's liboculus test data), on pings it encodes itself in
// every layout it supports, and on hostile bytes: truncated, corrupted, mis-framed.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "dockline/sonar_driver/oculus.hpp"
#include "test_support.hpp"

using namespace dockline;
namespace oc = dockline::oculus;

namespace {

std::vector<uint8_t> read_file(const std::string& name) {
  std::ifstream in(testing::source_dir() + "/tests/data/oculus/" + name, std::ios::binary);
  REQUIRE(in);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::vector<uint8_t>> frame(const std::vector<uint8_t>& bytes, std::size_t chunk = 0) {
  oc::Framer f;
  std::vector<std::vector<uint8_t>> out;
  std::vector<uint8_t> msg;
  if (chunk == 0) chunk = bytes.size();
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    f.feed({bytes.data() + at, std::min(chunk, bytes.size() - at)});
    while (f.next(msg)) out.push_back(msg);
  }
  return out;
}

oc::Ping synthetic(int version, uint8_t data_size, bool gains) {
  oc::Ping p;
  p.version = version;
  p.fire.version = version;
  p.fire.master_mode = 1;
  p.fire.ping_rate = oc::kRateHigh;
  p.fire.flags = oc::kRangeInMetres | oc::kSimpleReturn | (gains ? oc::kSendGain : 0) |
                 (data_size == oc::kData16 ? oc::kData16Bit : 0);
  p.fire.range = 30;
  p.fire.gain_percent = 40;
  p.fire.ext_flags = version == 2 ? 0x1234u : 0;
  p.ping_id = 77;
  p.frequency = 750e3;
  p.temperature = 12.5;
  p.pressure = 1.3;
  if (version == 2) p.heading = 90, p.pitch = -2, p.roll = 1;
  p.speed_of_sound_used = 1502.5;
  p.ping_start_time = version == 2 ? 1234.5678 : 99999;
  p.data_size = data_size;
  p.n_beams = 64;
  p.n_ranges = 40;
  p.range_resolution = 30.0 / 40;
  for (int b = 0; b < 64; ++b) p.bearings.push_back(static_cast<int16_t>(std::lround(6500 * std::sin((b - 31.5) / 31.5 * 1.1) / std::sin(1.1))));
  const int n = oc::sample_bytes(data_size);
  p.samples.resize(64u * 40u * n);
  for (std::size_t i = 0; i < p.samples.size(); ++i) p.samples[i] = static_cast<uint8_t>(i * 7 + i / 13);
  if (gains)
    for (int r = 0; r < 40; ++r) p.gains.push_back(1.0f + 0.25f * r);
  return p;
}

}  // namespace

TEST_CASE("a ping captured from an Oculus decodes field by field", "[oculus]") {
  const auto bytes = read_file("one_ping_8bit.raw");
  REQUIRE(bytes.size() == 182016);
  std::string why;
  auto h = oc::decode_header(bytes, &why);
  REQUIRE(h);
  CHECK(h->id == oc::kMagic);
  CHECK(h->msg_id == oc::kSimplePingResult);
  CHECK(h->version == 0);  // v1 layout
  CHECK(h->src == 7892);
  CHECK(h->payload == 182000);
  auto p = oc::decode_ping(bytes, &why);
  INFO(why);
  REQUIRE(p);
  CHECK(p->version == 1);
  // The fire message it was pinged with: high frequency, 2 m, 50 % gain, 8-bit, simple return.
  CHECK(p->fire.master_mode == 2);
  CHECK(p->fire.flags == 0x19);
  CHECK((p->fire.flags & oc::kRangeInMetres));
  CHECK_FALSE(p->has_gains());
  CHECK(p->fire.gamma == 127);
  CHECK(p->fire.range == Approx(2.0));
  CHECK(p->fire.gain_percent == Approx(50.0));
  CHECK(p->fire.speed_of_sound == Approx(1490.6586).epsilon(1e-6));
  CHECK(p->fire.salinity == 0.0);
  // The result.
  CHECK(p->ping_id == 415323);
  CHECK(p->status == 0);
  CHECK(p->frequency == Approx(2.0988806e6).epsilon(1e-6));  // M1200d's high-frequency mode
  CHECK(p->speed_of_sound_used == Approx(1490.6586).epsilon(1e-6));
  CHECK(p->ping_start_time == 3103899264.0);
  CHECK(p->data_size == oc::kData8);
  CHECK(p->bytes_per_sample() == 1);
  CHECK(p->n_beams == 256);
  CHECK(p->n_ranges == 703);
  CHECK(p->range_resolution * p->n_ranges == Approx(2.0).epsilon(1e-3));
  CHECK(p->image_offset == 2048);
  CHECK(p->image_size == 256u * 703u);
  CHECK(p->message_size == bytes.size());
  CHECK(p->samples.size() == 256u * 703u);
  // The bearing table: -30 to +30 degrees, strictly increasing, not equally spaced.
  REQUIRE(p->bearings.size() == 256);
  CHECK(p->bearings.front() == -3000);
  CHECK(p->bearings.back() == 3000);
  int min_step = 1 << 20, max_step = 0;
  for (std::size_t i = 1; i < p->bearings.size(); ++i) {
    const int step = p->bearings[i] - p->bearings[i - 1];
    CHECK(step > 0);
    min_step = std::min(min_step, step);
    max_step = std::max(max_step, step);
  }
  CHECK(max_step > min_step + 2);  // wider at the edges than in the middle
  CHECK(p->bearing_rad(255) == Approx(30.0 * M_PI / 180));
  // An echo image, not blank: a spread of intensities.
  std::vector<int> hist(256);
  for (uint8_t v : p->samples) ++hist[v];
  int levels = 0;
  for (int c : hist) levels += c > 0;
  CHECK(levels > 64);
  CHECK(p->sample(0, 0) == p->samples[0]);
  CHECK(p->sample(702, 255) == p->samples.back());
}

TEST_CASE("a capture of three pings frames into three consecutive pings, whatever the chunking", "[oculus]") {
  const auto bytes = read_file("three_pings_8bit.raw");
  for (std::size_t chunk : {std::size_t{0}, std::size_t{1448}, std::size_t{7}, std::size_t{65536}}) {
    auto msgs = frame(bytes, chunk);
    REQUIRE(msgs.size() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
      auto p = oc::decode_ping(msgs[i]);
      REQUIRE(p);
      CHECK(p->ping_id == 415323 + i);
      CHECK(p->n_beams == 256);
    }
  }
  // The first of the three is the single-ping capture.
  CHECK(frame(bytes)[0] == read_file("one_ping_8bit.raw"));
}

TEST_CASE("every layout round-trips: v1 and v2, 8/16/24/32-bit samples, with and without row gains", "[oculus]") {
  for (int version : {1, 2})
    for (uint8_t ds : {oc::kData8, oc::kData16, oc::kData24, oc::kData32})
      for (bool gains : {false, true}) {
        INFO("v" << version << " data size " << int(ds) << " gains " << gains);
        const oc::Ping in = synthetic(version, ds, gains);
        const auto bytes = oc::encode_ping(in);
        std::string why;
        auto out = oc::decode_ping(bytes, &why);
        INFO(why);
        REQUIRE(out);
        CHECK(out->version == version);
        CHECK(out->header.version == (version == 2 ? 2 : 0));
        CHECK(out->fire.version == version);
        CHECK(out->fire.ext_flags == in.fire.ext_flags);
        CHECK(out->fire.range == in.fire.range);
        CHECK(out->fire.flags == in.fire.flags);
        CHECK(out->ping_id == 77);
        CHECK(out->frequency == in.frequency);
        CHECK(out->temperature == in.temperature);
        CHECK(out->pressure == in.pressure);
        CHECK(out->heading == in.heading);
        CHECK(out->pitch == in.pitch);
        CHECK(out->roll == in.roll);
        CHECK(out->speed_of_sound_used == in.speed_of_sound_used);
        CHECK(out->ping_start_time == in.ping_start_time);
        CHECK(out->range_resolution == in.range_resolution);
        CHECK(out->bearings == in.bearings);
        CHECK(out->samples == in.samples);
        CHECK(out->gains == in.gains);
        CHECK(out->message_size == bytes.size());
        CHECK(out->image_offset % 8 == 0);
        CHECK(out->image_offset >= (version == 2 ? oc::kPingV2Size : oc::kPingV1Size) + 2 * 64);
        if (ds == oc::kData24) CHECK(out->sample(1, 2) == (uint32_t(in.samples[3 * 66]) | uint32_t(in.samples[3 * 66 + 1]) << 8 | uint32_t(in.samples[3 * 66 + 2]) << 16));
      }
}

TEST_CASE("fire and status messages round-trip", "[oculus]") {
  for (int version : {1, 2}) {
    oc::Fire f;
    f.version = version;
    f.master_mode = 1;
    f.ping_rate = oc::kRateLow;
    f.flags = oc::kRangeInMetres | oc::kData16Bit | oc::kSendGain;
    f.range = 55.5;
    f.gain_percent = 12.25;
    f.speed_of_sound = 1480;
    f.salinity = 35;
    f.ext_flags = version == 2 ? 7u : 0u;
    const auto b = oc::encode_fire(f, 1, 2);
    CHECK(b.size() == (version == 2 ? oc::kFireV2Size : oc::kFireV1Size));
    auto g = oc::decode_fire(b);
    REQUIRE(g);
    CHECK(g->version == version);
    CHECK(g->master_mode == 1);
    CHECK(g->ping_rate == oc::kRateLow);
    CHECK(g->flags == f.flags);
    CHECK(g->range == 55.5);
    CHECK(g->gain_percent == 12.25);
    CHECK(g->speed_of_sound == 1480);
    CHECK(g->salinity == 35);
    CHECK(g->ext_flags == f.ext_flags);
    CHECK_FALSE(oc::decode_ping(b));  // not a ping
  }
  oc::Status s;
  s.device_id = 4242;
  s.part_number = 1032;
  s.ip = 0x0100007f;
  s.mac[5] = 9;
  s.temperature[7] = 21.5;
  s.pressure = 1.01;
  const auto b = oc::encode_status(s);
  CHECK(b.size() == oc::kStatusSize);
  auto t = oc::decode_status(b);
  REQUIRE(t);
  CHECK(t->device_id == 4242);
  CHECK(t->part_number == 1032);
  CHECK(t->ip == 0x0100007fu);
  CHECK(t->mac[5] == 9);
  CHECK(t->temperature[7] == 21.5);
  CHECK(t->pressure == 1.01);
  CHECK(oc::ping_rate_hz(oc::kRateHighest) == 40);
  CHECK(oc::ping_rate_hz(oc::kRateStandby) == 0);
}

TEST_CASE("truncated and corrupted pings are refused with a reason, never read past their end", "[oculus]") {
  const auto good = read_file("one_ping_8bit.raw");
  std::string why;
  // Every truncation (the header still claims the whole payload).
  for (std::size_t n : {std::size_t{0}, std::size_t{10}, std::size_t{16}, std::size_t{100}, std::size_t{121},
                        std::size_t{122}, std::size_t{600}, std::size_t{2048}, good.size() - 1}) {
    std::vector<uint8_t> t(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    why.clear();
    CHECK_FALSE(oc::decode_ping(t, &why));
    CHECK_FALSE(why.empty());
  }
  // A header whose payload claims less than the fixed part.
  auto shortp = good;
  uint32_t small = 50;
  std::memcpy(shortp.data() + 10, &small, 4);
  CHECK_FALSE(oc::decode_ping(shortp, &why));
  CHECK(why.find("needs 122") != std::string::npos);
  auto set16 = [&](std::vector<uint8_t> b, std::size_t at, uint16_t v) {
    std::memcpy(b.data() + at, &v, 2);
    return b;
  };
  auto set32 = [&](std::vector<uint8_t> b, std::size_t at, uint32_t v) {
    std::memcpy(b.data() + at, &v, 4);
    return b;
  };
  // v1 offsets: dataSize 97, nRanges 106, nBeams 108, imageOffset 110, imageSize 114.
  CHECK_FALSE(oc::decode_ping(set16(good, 0, 0x1234), &why));
  CHECK(why.find("0x4f53") != std::string::npos);
  auto ds = good;
  ds[97] = 9;
  CHECK_FALSE(oc::decode_ping(ds, &why));
  CHECK(why.find("dataSize") != std::string::npos);
  CHECK_FALSE(oc::decode_ping(set16(good, 108, 60000), &why));  // bearings past the end
  CHECK_FALSE(oc::decode_ping(set16(good, 106, 704), &why));    // imageSize disagrees
  CHECK(why.find("imageSize") != std::string::npos);
  CHECK_FALSE(oc::decode_ping(set32(good, 110, 4000), &why));   // image past the end
  CHECK(why.find("outside") != std::string::npos);
  CHECK_FALSE(oc::decode_ping(set32(good, 110, 10), &why));     // image over the bearings
  CHECK_FALSE(oc::decode_ping(set16(good, 108, 0), &why));
  // Random corruption: whatever decodes is self-consistent; nothing crashes.
  std::mt19937 rng(7);
  int decoded = 0;
  for (int i = 0; i < 3000; ++i) {
    auto b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) b[rng() % 130] = static_cast<uint8_t>(rng());
    if (rng() % 4 == 0) b.resize(rng() % b.size());
    auto p = oc::decode_ping(b);
    if (!p) continue;
    ++decoded;
    CHECK(p->samples.size() == std::size_t{p->n_beams} * p->n_ranges * static_cast<std::size_t>(p->bytes_per_sample()));
    CHECK(p->bearings.size() == p->n_beams);
  }
  CHECK(decoded > 0);  // flips in the doubles leave a decodable ping
}

TEST_CASE("the framer skips garbage and impossible headers and resynchronises", "[oculus]") {
  const auto ping = read_file("one_ping_8bit.raw");
  std::vector<uint8_t> stream = {1, 2, 3, 0x53, 9, 0x53};  // garbage, a lone magic byte
  // A header announcing 1 GiB: skipped, not waited for.
  std::vector<uint8_t> bad(16, 0);
  bad[0] = 0x53, bad[1] = 0x4f, bad[13] = 0x40;
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), ping.begin(), ping.end());
  stream.insert(stream.end(), {0xde, 0xad});
  stream.insert(stream.end(), ping.begin(), ping.end());
  oc::Framer f;
  std::vector<uint8_t> msg;
  int n = 0;
  for (std::size_t at = 0; at < stream.size(); at += 1000) {
    f.feed({stream.data() + at, std::min<std::size_t>(1000, stream.size() - at)});
    while (f.next(msg)) {
      CHECK(msg == ping);
      ++n;
    }
  }
  CHECK(n == 2);
  CHECK(f.bad_headers() == 1);
  CHECK(f.skipped_bytes() >= 6 + 2);
  // A stream cut inside a message keeps the partial message buffered, and gives nothing.
  oc::Framer g;
  g.feed({ping.data(), 5000});
  CHECK_FALSE(g.next(msg));
  CHECK(g.buffered() == 5000);
}
