#pragma once
// Byte-level pieces of the MCAP format shared by the writer, the reader and recovery:
// opcodes, little-endian encoding, a bounds-checked cursor and chunk (de)compression.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "dockline/recorder/mcap.hpp"

namespace dockline::recorder::mcap::detail {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
// opcode + u64 length
inline constexpr std::size_t kRecordPrefix = 9;
// Footer: prefix + summary_start + summary_offset_start + summary_crc
inline constexpr std::size_t kFooterSize = kRecordPrefix + 8 + 8 + 4;
// Message record fields before the payload: channel u16, sequence u32, log u64, publish u64
inline constexpr std::size_t kMessageHeader = 2 + 4 + 8 + 8;

uint32_t crc32(uint32_t crc, const void* data, std::size_t n);

// Appends little-endian fields to a byte buffer.
struct Out {
  std::vector<uint8_t>& b;
  void u8(uint8_t v) { b.push_back(v); }
  void u16(uint16_t v) { raw(&v, 2); }
  void u32(uint32_t v) { raw(&v, 4); }
  void u64(uint64_t v) { raw(&v, 8); }
  void raw(const void* p, std::size_t n) {
    auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  }
  void str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  // Starts a record; returns the position of its length field (patched by end_record).
  std::size_t begin_record(uint8_t op) {
    u8(op);
    std::size_t at = b.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) {
    uint64_t len = b.size() - at - 8;
    std::memcpy(b.data() + at, &len, 8);
  }
  void map(const std::map<std::string, std::string>& m) {
    std::size_t at = b.size();
    u32(0);
    for (auto& [k, v] : m) {
      str(k);
      str(v);
    }
    uint32_t len = static_cast<uint32_t>(b.size() - at - 4);
    std::memcpy(b.data() + at, &len, 4);
  }
};

// Reads little-endian fields from [p, end); every overrun throws FormatError naming
// the file and the absolute offset.
class Cursor {
 public:
  Cursor(const std::string& file, const uint8_t* base, uint64_t begin, uint64_t end, uint64_t file_offset_of_base = 0)
      : file_(file), base_(base), pos_(begin), end_(end), off_(file_offset_of_base) {}
  uint64_t pos() const { return pos_; }
  uint64_t end() const { return end_; }
  uint64_t left() const { return end_ - pos_; }
  uint64_t abs() const { return off_ + pos_; }
  [[noreturn]] void fail(const std::string& what) const { throw FormatError(file_, abs(), what); }
  const uint8_t* take(uint64_t n, const char* what) {
    if (n > left()) fail(std::string(what) + ": needs " + std::to_string(n) + " bytes, " + std::to_string(left()) + " left");
    const uint8_t* p = base_ + pos_;
    pos_ += n;
    return p;
  }
  template <class T>
  T get(const char* what) {
    T v;
    std::memcpy(&v, take(sizeof(T), what), sizeof(T));
    return v;
  }
  uint8_t u8(const char* w) { return get<uint8_t>(w); }
  uint16_t u16(const char* w) { return get<uint16_t>(w); }
  uint32_t u32(const char* w) { return get<uint32_t>(w); }
  uint64_t u64(const char* w) { return get<uint64_t>(w); }
  std::string str(const char* w) {
    uint32_t n = u32(w);
    auto* p = take(n, w);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  std::map<std::string, std::string> map(const char* w) {
    uint32_t n = u32(w);
    Cursor sub(file_, base_, pos_, pos_ + n, off_);
    take(n, w);
    std::map<std::string, std::string> m;
    while (sub.left() > 0) {
      std::string k = sub.str(w);
      m[k] = sub.str(w);
    }
    return m;
  }
  void seek(uint64_t p) { pos_ = p; }

 private:
  const std::string& file_;
  const uint8_t* base_;
  uint64_t pos_, end_, off_;
};

// Compresses `in` with the chunk compression; `out` is resized to the result.
class Compressor {
 public:
  Compressor(Compression c, int zstd_level);
  ~Compressor();
  void compress(const uint8_t* in, std::size_t n, std::vector<uint8_t>& out);

 private:
  Compression c_;
  int level_;
  void* zctx_ = nullptr;
};

// Decompresses a chunk's records; `what` is set and false returned on failure.
bool decompress(const std::string& compression, const uint8_t* in, std::size_t n, std::vector<uint8_t>& out,
                uint64_t uncompressed_size, std::string* what);

}  // namespace dockline::recorder::mcap::detail
