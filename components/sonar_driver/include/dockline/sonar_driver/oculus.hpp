#pragma once
// Blueprint Subsea's Oculus M-series network protocol: the messages a client and the
// sonar exchange, decoded and encoded field by field (little-endian, packed, as the
// sonar sends them; no struct overlays, so any alignment or host is fine). No sockets,
// no DDS: the backend (oculus_backend_component.cpp), the simulator's Oculus server and the tests
// use it.
//
// Layout (the public SDK header Oculus.h; offsets from the start of the message):
//   header            16 B: id 0x4f53, src, dst, msgId, msgVersion, payloadSize (after
//                           the header), spare
//   SimpleFire v1     header + 37 B: masterMode, pingRate, networkSpeed, gamma, flags,
//                           range, gainPercent, speedOfSound, salinity (doubles)  = 53 B
//   SimpleFire v2     v1 + extFlags (u32) + 8 reserved u32                        = 89 B
//   SimplePingResult  v1 (msgVersion != 2): fire v1, pingId, status, frequency,
//                           temperature, pressure, speedOfSoundUsed, pingStartTime (u32),
//                           dataSize, rangeResolution, nRanges, nBeams, imageOffset,
//                           imageSize, messageSize                                = 122 B
//                     v2 (msgVersion == 2): fire v2, pingId, status, frequency,
//                           temperature, pressure, heading, pitch, roll,
//                           speedOfSoundUsed, pingStartTime (double, s since power-up),
//                           dataSize, rangeResolution, nRanges, nBeams, 4 spare u32,
//                           imageOffset, imageSize, messageSize                   = 202 B
//   then nBeams int16 bearings (0.01 deg, the sonar's own table: not equally spaced),
//   and at imageOffset the image: nRanges rows of nBeams samples (1, 2, 3 or 4 bytes),
//   each row led by a float32 gain when the fire flags ask for gains (flag 0x04).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace dockline::oculus {

constexpr uint16_t kMagic = 0x4f53;  // "SO" on the wire
constexpr uint16_t kDataPort = 52100;    // TCP: fire messages in, pings out
constexpr uint16_t kStatusPort = 52102;  // UDP: the sonar's status broadcast
constexpr std::size_t kHeaderSize = 16;
constexpr std::size_t kFireV1Size = 53, kFireV2Size = 89;
constexpr std::size_t kPingV1Size = 122, kPingV2Size = 202;
constexpr std::size_t kStatusSize = 142;
// Larger than any ping an M-series sends (512 beams x 4096 ranges x 4 B + gains): a
// header announcing more is a framing error, not a message to wait for.
constexpr uint32_t kMaxPayload = 16u << 20;

enum MsgId : uint16_t {
  kSimpleFire = 0x15,
  kPingResult = 0x22,
  kSimplePingResult = 0x23,
  kUserConfig = 0x55,
  kLogs = 0x80,
  kDummy = 0xff,
};

// Fire flags (Oculus.h): bits 0-3 as its comments say; 0x10 gain assistance and 0x40
// 512 beams as the M-series SDK's newer firmware reads them.
enum FireFlag : uint8_t {
  kRangeInMetres = 0x01,
  kData16Bit = 0x02,
  kSendGain = 0x04,
  kSimpleReturn = 0x08,
  kGainAssist = 0x10,
  k512Beams = 0x40,
};

enum PingRate : uint8_t { kRateNormal = 0, kRateHigh = 1, kRateHighest = 2, kRateLow = 3, kRateLowest = 4, kRateStandby = 5 };
// The highest ping rate each PingRate setting allows [Hz] (0 for standby).
double ping_rate_hz(uint8_t rate);

enum DataSize : uint8_t { kData8 = 0, kData16 = 1, kData24 = 2, kData32 = 3 };
// Bytes per sample for a DataSize (0 when the value is not one).
int sample_bytes(uint8_t data_size);

struct Header {
  uint16_t id = kMagic, src = 0, dst = 0, msg_id = 0, version = 0;
  uint32_t payload = 0;  // bytes after the header
  uint16_t spare = 0;
};

struct Fire {
  int version = 2;            // 1 or 2 (v2 adds ext_flags and reserved words)
  uint8_t master_mode = 2;    // 1 low frequency (wide, navigation), 2 high frequency (narrow, identification)
  uint8_t ping_rate = kRateNormal;
  uint8_t network_speed = 0xff;  // Mbit/s cap; 0 or 0xff: the link's speed
  uint8_t gamma = 0xff;          // 0 and 0xff: gamma 1.0; 127: 0.5
  uint8_t flags = kRangeInMetres | kSimpleReturn;
  double range = 40;           // m (kRangeInMetres) or percent
  double gain_percent = 50;
  double speed_of_sound = 0;   // m/s; 0: the sonar computes it from salinity
  double salinity = 0;         // ppt (0: fresh water)
  uint32_t ext_flags = 0;      // v2 only
};

struct Ping {
  Header header;
  Fire fire;                   // the settings the ping was fired with (header version = ping version)
  int version = 1;             // 1 or 2: header.version == 2 is v2
  uint32_t ping_id = 0, status = 0;
  double frequency = 0;        // Hz
  double temperature = 0;      // deg C
  double pressure = 0;         // bar
  double heading = 0, pitch = 0, roll = 0;  // deg (v2 only; 0 in v1)
  double speed_of_sound_used = 0;           // m/s
  double ping_start_time = 0;  // v2: s since the sonar's power-up; v1: the raw u32 counter
  uint8_t data_size = kData8;
  double range_resolution = 0; // m per range row
  uint16_t n_ranges = 0, n_beams = 0;
  uint32_t image_offset = 0, image_size = 0, message_size = 0;
  std::vector<int16_t> bearings;  // 0.01 deg, n_beams
  std::vector<float> gains;       // per range row, when fire.flags has kSendGain
  std::vector<uint8_t> samples;   // n_ranges x n_beams samples of sample_bytes(data_size), row-major, little-endian

  int bytes_per_sample() const { return sample_bytes(data_size); }
  bool has_gains() const { return (fire.flags & kSendGain) != 0; }
  // Sample (range row r, beam b), widened.
  uint32_t sample(int r, int b) const;
  // Bearing of beam b [rad].
  double bearing_rad(int b) const { return bearings[static_cast<std::size_t>(b)] * (3.14159265358979323846 / 18000.0); }
};

// The sonar's UDP status message (its address, part number, firmware, temperatures).
struct Status {
  Header header;
  uint32_t device_id = 0;
  uint16_t device_type = 1;    // 1: imaging sonar
  uint16_t part_number = 0;    // e.g. 1042 M1200d, 1032 M750d, 1041 M370s
  uint32_t status = 0;
  uint32_t firmware[6] = {};   // version/date pairs of arm0, arm1, bitfile
  uint32_t ip = 0, mask = 0, connected_ip = 0;  // network byte order as sent (first octet lowest)
  uint8_t mac[6] = {};
  double temperature[8] = {};
  double pressure = 0;
};

// Decoding: nullopt and the reason in *why for anything the message does not hold
// (wrong id, truncated, sizes that disagree, an image outside the message).
std::optional<Header> decode_header(std::span<const uint8_t> msg, std::string* why = nullptr);
std::optional<Fire> decode_fire(std::span<const uint8_t> msg, std::string* why = nullptr);
std::optional<Ping> decode_ping(std::span<const uint8_t> msg, std::string* why = nullptr);
std::optional<Status> decode_status(std::span<const uint8_t> msg, std::string* why = nullptr);

// Encoding: whole messages, header included (payload size, offsets and sizes computed).
std::vector<uint8_t> encode_fire(const Fire& f, uint16_t src = 0, uint16_t dst = 0);
// p.version picks the layout; p.fire.flags's kSendGain whether p.gains (n_ranges) lead the
// rows; the image starts at the first 8-byte boundary after the bearings.
std::vector<uint8_t> encode_ping(const Ping& p);
std::vector<uint8_t> encode_status(const Status& s);

// Cuts a TCP byte stream into messages. Bytes before a header's magic are skipped and
// counted; a header announcing more than kMaxPayload is skipped (its two magic bytes)
// and counted, so one corrupt header cannot stall the stream.
class Framer {
 public:
  void feed(std::span<const uint8_t> bytes);
  // The next whole message (header + payload), false when none is complete yet.
  bool next(std::vector<uint8_t>& msg);
  uint64_t skipped_bytes() const { return skipped_; }
  uint64_t bad_headers() const { return bad_headers_; }
  std::size_t buffered() const { return buf_.size() - pos_; }
  void clear() { buf_.clear(), pos_ = 0; }

 private:
  std::vector<uint8_t> buf_;
  std::size_t pos_ = 0;
  uint64_t skipped_ = 0, bad_headers_ = 0;
};

}  // namespace dockline::oculus
