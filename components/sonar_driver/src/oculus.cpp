#include "dockline/sonar_driver/oculus.hpp"

#include <bit>
#include <cstdio>
#include <cstring>

namespace dockline::oculus {

namespace {

// Little-endian reads and writes at an offset (the wire is packed, little-endian).
struct Reader {
  std::span<const uint8_t> b;
  std::size_t at = 0;
  template <class T>
  T get() {
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);  // hosts here are little-endian (static_assert below)
    at += sizeof v;
    return v;
  }
};

struct Writer {
  std::vector<uint8_t>& b;
  template <class T>
  void put(T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof v);
  }
  void zeros(std::size_t n) { b.insert(b.end(), n, 0); }
};

static_assert(std::endian::native == std::endian::little, "the Oculus codec reads little-endian fields in place");

bool fail(std::string* why, std::string s) {
  if (why) *why = std::move(s);
  return false;
}

Header read_header(Reader& r) {
  Header h;
  h.id = r.get<uint16_t>();
  h.src = r.get<uint16_t>();
  h.dst = r.get<uint16_t>();
  h.msg_id = r.get<uint16_t>();
  h.version = r.get<uint16_t>();
  h.payload = r.get<uint32_t>();
  h.spare = r.get<uint16_t>();
  return h;
}

void write_header(Writer& w, const Header& h) {
  w.put(h.id), w.put(h.src), w.put(h.dst), w.put(h.msg_id), w.put(h.version), w.put(h.payload), w.put(h.spare);
}

// The fire message's body after its header (v1: 37 B, v2: 73 B).
Fire read_fire_body(Reader& r, int version) {
  Fire f;
  f.version = version;
  f.master_mode = r.get<uint8_t>();
  f.ping_rate = r.get<uint8_t>();
  f.network_speed = r.get<uint8_t>();
  f.gamma = r.get<uint8_t>();
  f.flags = r.get<uint8_t>();
  f.range = r.get<double>();
  f.gain_percent = r.get<double>();
  f.speed_of_sound = r.get<double>();
  f.salinity = r.get<double>();
  if (version == 2) {
    f.ext_flags = r.get<uint32_t>();
    r.at += 8 * 4;  // reserved
  }
  return f;
}

void write_fire_body(Writer& w, const Fire& f) {
  w.put(f.master_mode), w.put(f.ping_rate), w.put(f.network_speed), w.put(f.gamma), w.put(f.flags);
  w.put(f.range), w.put(f.gain_percent), w.put(f.speed_of_sound), w.put(f.salinity);
  if (f.version == 2) {
    w.put(f.ext_flags);
    w.zeros(8 * 4);
  }
}

// The header's own checks: magic, and a payload that the bytes at hand hold.
std::optional<Header> checked_header(std::span<const uint8_t> msg, std::string* why) {
  if (msg.size() < kHeaderSize) {
    fail(why, "message of " + std::to_string(msg.size()) + " bytes is shorter than the 16-byte header");
    return std::nullopt;
  }
  Reader r{msg};
  Header h = read_header(r);
  if (h.id != kMagic) {
    char b[64];
    std::snprintf(b, sizeof b, "header id 0x%04x is not the Oculus id 0x4f53", h.id);
    fail(why, b);
    return std::nullopt;
  }
  if (kHeaderSize + std::size_t{h.payload} > msg.size()) {
    fail(why, "header announces " + std::to_string(h.payload) + " payload bytes, the message holds " +
                  std::to_string(msg.size() - kHeaderSize));
    return std::nullopt;
  }
  return h;
}

}  // namespace

double ping_rate_hz(uint8_t rate) {
  switch (rate) {
    case kRateNormal: return 10;
    case kRateHigh: return 15;
    case kRateHighest: return 40;
    case kRateLow: return 5;
    case kRateLowest: return 2;
    default: return 0;
  }
}

int sample_bytes(uint8_t data_size) {
  switch (data_size) {
    case kData8: return 1;
    case kData16: return 2;
    case kData24: return 3;
    case kData32: return 4;
    default: return 0;
  }
}

uint32_t Ping::sample(int r, int b) const {
  const int n = bytes_per_sample();
  const uint8_t* p = samples.data() + (static_cast<std::size_t>(r) * n_beams + static_cast<std::size_t>(b)) * n;
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}

std::optional<Header> decode_header(std::span<const uint8_t> msg, std::string* why) {
  return checked_header(msg, why);
}

std::optional<Fire> decode_fire(std::span<const uint8_t> msg, std::string* why) {
  auto h = checked_header(msg, why);
  if (!h) return std::nullopt;
  if (h->msg_id != kSimpleFire) {
    fail(why, "message id " + std::to_string(h->msg_id) + " is not SimpleFire (21)");
    return std::nullopt;
  }
  const int version = h->version == 2 ? 2 : 1;
  const std::size_t need = version == 2 ? kFireV2Size : kFireV1Size;
  if (kHeaderSize + h->payload < need) {
    fail(why, "SimpleFire v" + std::to_string(version) + " needs " + std::to_string(need) + " bytes, has " +
                  std::to_string(kHeaderSize + h->payload));
    return std::nullopt;
  }
  Reader r{msg, kHeaderSize};
  return read_fire_body(r, version);
}

std::optional<Ping> decode_ping(std::span<const uint8_t> msg, std::string* why) {
  auto h = checked_header(msg, why);
  if (!h) return std::nullopt;
  if (h->msg_id != kSimplePingResult) {
    fail(why, "message id " + std::to_string(h->msg_id) + " is not SimplePingResult (35)");
    return std::nullopt;
  }
  Ping p;
  p.header = *h;
  p.version = h->version == 2 ? 2 : 1;
  const std::size_t fixed = p.version == 2 ? kPingV2Size : kPingV1Size;
  const std::size_t size = kHeaderSize + h->payload;
  if (size < fixed) {
    fail(why, "SimplePingResult v" + std::to_string(p.version) + " needs " + std::to_string(fixed) +
                  " bytes before its bearings, the message has " + std::to_string(size));
    return std::nullopt;
  }
  msg = msg.first(size);
  Reader r{msg, kHeaderSize};
  p.fire = read_fire_body(r, p.version);
  p.ping_id = r.get<uint32_t>();
  p.status = r.get<uint32_t>();
  p.frequency = r.get<double>();
  p.temperature = r.get<double>();
  p.pressure = r.get<double>();
  if (p.version == 2) {
    p.heading = r.get<double>();
    p.pitch = r.get<double>();
    p.roll = r.get<double>();
  }
  p.speed_of_sound_used = r.get<double>();
  p.ping_start_time = p.version == 2 ? r.get<double>() : static_cast<double>(r.get<uint32_t>());
  p.data_size = r.get<uint8_t>();
  p.range_resolution = r.get<double>();
  p.n_ranges = r.get<uint16_t>();
  p.n_beams = r.get<uint16_t>();
  if (p.version == 2) r.at += 4 * 4;  // spare
  p.image_offset = r.get<uint32_t>();
  p.image_size = r.get<uint32_t>();
  p.message_size = r.get<uint32_t>();
  const int n = sample_bytes(p.data_size);
  if (n == 0) {
    fail(why, "dataSize " + std::to_string(p.data_size) + " is not 0-3 (8, 16, 24 or 32 bit)");
    return std::nullopt;
  }
  if (p.n_beams == 0 || p.n_ranges == 0) {
    fail(why, "ping " + std::to_string(p.ping_id) + " has " + std::to_string(p.n_beams) + " beams and " +
                  std::to_string(p.n_ranges) + " ranges");
    return std::nullopt;
  }
  const std::size_t bearings_end = fixed + 2u * p.n_beams;
  if (bearings_end > size) {
    fail(why, "ping " + std::to_string(p.ping_id) + ": " + std::to_string(p.n_beams) +
                  " bearings run past the message's end (" + std::to_string(size) + " bytes)");
    return std::nullopt;
  }
  const std::size_t row = static_cast<std::size_t>(p.n_beams) * n + (p.has_gains() ? 4 : 0);
  const std::size_t expect = row * p.n_ranges;
  if (p.image_size != expect) {
    fail(why, "ping " + std::to_string(p.ping_id) + ": imageSize " + std::to_string(p.image_size) + " is not " +
                  std::to_string(p.n_ranges) + " ranges x " + std::to_string(row) + " bytes (" +
                  std::to_string(expect) + ")");
    return std::nullopt;
  }
  if (p.image_offset < bearings_end || std::size_t{p.image_offset} + p.image_size > size) {
    fail(why, "ping " + std::to_string(p.ping_id) + ": image at " + std::to_string(p.image_offset) + "+" +
                  std::to_string(p.image_size) + " is outside the message's data (" + std::to_string(bearings_end) +
                  "-" + std::to_string(size) + ")");
    return std::nullopt;
  }
  p.bearings.resize(p.n_beams);
  std::memcpy(p.bearings.data(), msg.data() + fixed, 2u * p.n_beams);
  const uint8_t* img = msg.data() + p.image_offset;
  const std::size_t data_row = static_cast<std::size_t>(p.n_beams) * n;
  p.samples.resize(data_row * p.n_ranges);
  if (p.has_gains()) {
    p.gains.resize(p.n_ranges);
    for (std::size_t i = 0; i < p.n_ranges; ++i) {
      std::memcpy(&p.gains[i], img + i * row, 4);
      std::memcpy(p.samples.data() + i * data_row, img + i * row + 4, data_row);
    }
  } else {
    std::memcpy(p.samples.data(), img, p.samples.size());
  }
  return p;
}

std::optional<Status> decode_status(std::span<const uint8_t> msg, std::string* why) {
  auto h = checked_header(msg, why);
  if (!h) return std::nullopt;
  if (kHeaderSize + h->payload < kStatusSize) {
    fail(why, "status message of " + std::to_string(kHeaderSize + h->payload) + " bytes, needs " +
                  std::to_string(kStatusSize));
    return std::nullopt;
  }
  Status s;
  Reader r{msg};
  s.header = read_header(r);
  s.device_id = r.get<uint32_t>();
  s.device_type = r.get<uint16_t>();
  s.part_number = r.get<uint16_t>();
  s.status = r.get<uint32_t>();
  for (auto& f : s.firmware) f = r.get<uint32_t>();
  s.ip = r.get<uint32_t>();
  s.mask = r.get<uint32_t>();
  s.connected_ip = r.get<uint32_t>();
  for (auto& m : s.mac) m = r.get<uint8_t>();
  for (auto& t : s.temperature) t = r.get<double>();
  s.pressure = r.get<double>();
  return s;
}

std::vector<uint8_t> encode_fire(const Fire& f, uint16_t src, uint16_t dst) {
  std::vector<uint8_t> b;
  Writer w{b};
  const std::size_t size = f.version == 2 ? kFireV2Size : kFireV1Size;
  write_header(w, {kMagic, src, dst, kSimpleFire, static_cast<uint16_t>(f.version == 2 ? 2 : 0),
                   static_cast<uint32_t>(size - kHeaderSize), 0});
  write_fire_body(w, f);
  return b;
}

std::vector<uint8_t> encode_ping(const Ping& p) {
  const int n = sample_bytes(p.data_size);
  const std::size_t fixed = p.version == 2 ? kPingV2Size : kPingV1Size;
  const std::size_t data_row = static_cast<std::size_t>(p.n_beams) * n;
  const std::size_t row = data_row + (p.has_gains() ? 4 : 0);
  const std::size_t image_offset = (fixed + 2u * p.n_beams + 7) / 8 * 8;
  const std::size_t image_size = row * p.n_ranges;
  const std::size_t total = image_offset + image_size;
  std::vector<uint8_t> b;
  b.reserve(total);
  Writer w{b};
  Header h = p.header;
  h.id = kMagic;
  h.msg_id = kSimplePingResult;
  h.version = static_cast<uint16_t>(p.version == 2 ? 2 : 0);
  h.payload = static_cast<uint32_t>(total - kHeaderSize);
  write_header(w, h);
  Fire f = p.fire;
  f.version = p.version;
  write_fire_body(w, f);
  w.put(p.ping_id), w.put(p.status), w.put(p.frequency), w.put(p.temperature), w.put(p.pressure);
  if (p.version == 2) w.put(p.heading), w.put(p.pitch), w.put(p.roll);
  w.put(p.speed_of_sound_used);
  if (p.version == 2) w.put(p.ping_start_time);
  else w.put(static_cast<uint32_t>(p.ping_start_time));
  w.put(p.data_size), w.put(p.range_resolution), w.put(p.n_ranges), w.put(p.n_beams);
  if (p.version == 2) w.zeros(4 * 4);
  w.put(static_cast<uint32_t>(image_offset)), w.put(static_cast<uint32_t>(image_size)),
      w.put(static_cast<uint32_t>(total));
  for (std::size_t i = 0; i < p.n_beams; ++i) w.put(i < p.bearings.size() ? p.bearings[i] : int16_t{0});
  w.zeros(image_offset - b.size());
  for (std::size_t i = 0; i < p.n_ranges; ++i) {
    if (p.has_gains()) w.put(i < p.gains.size() ? p.gains[i] : 1.0f);
    const std::size_t at = i * data_row;
    if (at + data_row <= p.samples.size())
      b.insert(b.end(), p.samples.begin() + static_cast<std::ptrdiff_t>(at),
               p.samples.begin() + static_cast<std::ptrdiff_t>(at + data_row));
    else
      w.zeros(data_row);
  }
  return b;
}

std::vector<uint8_t> encode_status(const Status& s) {
  std::vector<uint8_t> b;
  Writer w{b};
  Header h = s.header;
  h.id = kMagic;
  h.payload = static_cast<uint32_t>(kStatusSize - kHeaderSize);
  write_header(w, h);
  w.put(s.device_id), w.put(s.device_type), w.put(s.part_number), w.put(s.status);
  for (auto f : s.firmware) w.put(f);
  w.put(s.ip), w.put(s.mask), w.put(s.connected_ip);
  for (auto m : s.mac) w.put(m);
  for (auto t : s.temperature) w.put(t);
  w.put(s.pressure);
  return b;
}

void Framer::feed(std::span<const uint8_t> bytes) {
  if (pos_ > 0 && pos_ >= buf_.size() / 2) {  // drop what was consumed before growing
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

bool Framer::next(std::vector<uint8_t>& msg) {
  for (;;) {
    // Find the magic (0x53 0x4f on the wire).
    std::size_t i = pos_;
    while (i + 1 < buf_.size() && !(buf_[i] == 0x53 && buf_[i + 1] == 0x4f)) ++i;
    if (i + 1 >= buf_.size()) {  // no magic: keep a trailing 0x53, skip the rest
      const std::size_t keep = (!buf_.empty() && i < buf_.size() && buf_[i] == 0x53) ? 1 : 0;
      skipped_ += buf_.size() - pos_ - keep;
      pos_ = buf_.size() - keep;
      return false;
    }
    skipped_ += i - pos_;
    pos_ = i;
    if (buf_.size() - pos_ < kHeaderSize) return false;
    uint32_t payload;
    std::memcpy(&payload, buf_.data() + pos_ + 10, 4);
    if (payload > kMaxPayload) {
      ++bad_headers_;
      skipped_ += 2;
      pos_ += 2;
      continue;
    }
    const std::size_t size = kHeaderSize + payload;
    if (buf_.size() - pos_ < size) return false;
    msg.assign(buf_.begin() + static_cast<std::ptrdiff_t>(pos_),
               buf_.begin() + static_cast<std::ptrdiff_t>(pos_ + size));
    pos_ += size;
    return true;
  }
}

}  // namespace dockline::oculus
