// MCAP reader: the file is mapped read-only; the index comes from the summary as far as
// its Statistics show it complete, and the rest from a scan of the data section (record
// headers only; chunk contents only when schemas, channels or counts are still missing).
// Messages are merged across chunks in log-time order, decompressing a chunk only when
// its first message is due.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <queue>
#include <set>
#include <span>

#include "mcap_format.hpp"

namespace dockline::recorder::mcap {

using namespace detail;

namespace {

class Mapping {
 public:
  explicit Mapping(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw Error("cannot open " + path + ": " + std::strerror(errno));
    struct stat st{};
    if (fstat(fd_, &st) != 0) throw Error("cannot stat " + path + ": " + std::strerror(errno));
    size_ = static_cast<uint64_t>(st.st_size);
    if (size_ > 0) {
      void* p = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
      if (p == MAP_FAILED) throw Error("cannot map " + path + ": " + std::strerror(errno));
      data_ = static_cast<const uint8_t*>(p);
    }
  }
  ~Mapping() {
    if (data_) munmap(const_cast<uint8_t*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  const uint8_t* data() const { return data_; }
  uint64_t size() const { return size_; }

 private:
  int fd_ = -1;
  const uint8_t* data_ = nullptr;
  uint64_t size_ = 0;
};

struct RecordRef {
  uint8_t op;
  uint64_t start;       // of the opcode
  uint64_t body, body_len;
};

// Reads the record at c.pos(); throws when it runs past the end.
RecordRef next_record(Cursor& c) {
  uint64_t start = c.pos();
  uint8_t op = c.u8("record opcode");
  uint64_t len = c.u64("record length");
  if (len > c.left())
    c.fail("record (opcode 0x" + std::to_string(op) + ") at offset " + std::to_string(start) + " has length " +
           std::to_string(len) + " but only " + std::to_string(c.left()) + " bytes follow: the file is cut off (try `dockline bag recover`)");
  RecordRef r{op, start, c.pos(), len};
  c.take(len, "record body");
  return r;
}

void check_magic_and_header(const std::string& file, const Mapping& m, uint64_t* after_header) {
  if (m.size() < sizeof kMagic || std::memcmp(m.data(), kMagic, sizeof kMagic) != 0)
    throw FormatError(file, 0, "not an MCAP file (no MCAP magic at the start)");
  Cursor c(file, m.data(), sizeof kMagic, m.size());
  auto r = next_record(c);
  if (r.op != kHeader) throw FormatError(file, r.start, "expected a Header record, found opcode " + std::to_string(r.op));
  *after_header = c.pos();
}

Schema parse_schema(Cursor c) {
  Schema s;
  s.id = c.u16("schema id");
  s.name = c.str("schema name");
  s.encoding = c.str("schema encoding");
  s.data = c.str("schema data");
  return s;
}

// An Attachment record's fields (`base`: where the record's offsets count from); `data`
// and `crc_ok` for the bytes, when asked for.
AttachmentInfo parse_attachment_record(const std::string& path, const uint8_t* base, const RecordRef& r,
                                       std::span<const uint8_t>* data = nullptr, bool* crc_ok = nullptr) {
  Cursor b(path, base, r.body, r.body + r.body_len);
  AttachmentInfo a;
  a.log_time = b.u64("attachment log time");
  a.create_time = b.u64("attachment create time");
  a.name = b.str("attachment name");
  a.media_type = b.str("attachment media type");
  a.data_size = b.u64("attachment data size");
  const uint8_t* bytes = b.take(a.data_size, "attachment data");
  const uint64_t crc_to = b.pos();  // the CRC covers every field before it
  const uint32_t crc = b.u32("attachment crc");
  a.offset = r.start;
  a.length = kRecordPrefix + r.body_len;
  if (data) *data = {bytes, a.data_size};
  if (crc_ok) *crc_ok = crc == 0 || crc32(0, base + r.body, crc_to - r.body) == crc;
  return a;
}

MetadataInfo parse_metadata_record(const std::string& path, const uint8_t* base, const RecordRef& r) {
  Cursor b(path, base, r.body, r.body + r.body_len);
  MetadataInfo m;
  m.name = b.str("metadata name");
  m.metadata = b.map("metadata");
  m.offset = r.start;
  m.length = kRecordPrefix + r.body_len;
  return m;
}

Channel parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.u16("channel id");
  ch.schema_id = c.u16("channel schema id");
  ch.topic = c.str("channel topic");
  ch.message_encoding = c.str("channel message encoding");
  ch.metadata = c.map("channel metadata");
  return ch;
}

struct ChunkHeader {
  uint64_t start, end, uncompressed_size;
  uint32_t crc;
  std::string compression;
  uint64_t records_at, records_len;  // absolute
};

ChunkHeader parse_chunk(Cursor c) {
  ChunkHeader h;
  h.start = c.u64("chunk start time");
  h.end = c.u64("chunk end time");
  h.uncompressed_size = c.u64("chunk uncompressed size");
  h.crc = c.u32("chunk crc");
  h.compression = c.str("chunk compression");
  h.records_len = c.u64("chunk records length");
  h.records_at = c.pos();
  c.take(h.records_len, "chunk records");
  return h;
}

struct Block {
  bool chunk;  // else one Message record outside chunks
  uint64_t offset, length, start, end;
};

}  // namespace

struct Reader::Impl {
  std::string path;
  Mapping map;
  bool has_summary = false;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  Statistics stats;
  std::vector<ChunkInfo> chunks;
  std::vector<Block> blocks;

  explicit Impl(const std::string& p) : path(p), map(p) {}

  // Decompresses (or maps) a chunk's records and checks its CRC.
  std::shared_ptr<std::vector<uint8_t>> load_chunk(const ChunkHeader& h, uint64_t chunk_offset,
                                                   const uint8_t** data) const {
    std::shared_ptr<std::vector<uint8_t>> buf;
    const uint8_t* raw = map.data() + h.records_at;
    if (h.compression.empty()) {
      if (h.records_len != h.uncompressed_size)
        throw FormatError(path, chunk_offset, "uncompressed chunk of " + std::to_string(h.records_len) +
                                                  " bytes says it holds " + std::to_string(h.uncompressed_size));
      *data = raw;
    } else {
      buf = std::make_shared<std::vector<uint8_t>>();
      std::string what;
      if (!decompress(h.compression, raw, h.records_len, *buf, h.uncompressed_size, &what))
        throw FormatError(path, chunk_offset, "chunk: " + what);
      *data = buf->data();
    }
    if (h.crc != 0 && crc32(0, *data, h.uncompressed_size) != h.crc)
      throw FormatError(path, chunk_offset, "chunk CRC mismatch (corrupt data)");
    return buf;
  }

  // What the summary said, so the scan of the data section adds only what it left out.
  bool have_stats = false;
  std::set<uint64_t> indexed_chunks, indexed_attachments, indexed_metadata;
  std::vector<AttachmentInfo> attachments;
  std::vector<MetadataInfo> metadata;

  void read_summary(uint64_t summary_start, uint64_t footer_at, uint32_t summary_crc) {
    if (summary_start < sizeof kMagic || summary_start > footer_at)
      throw FormatError(path, footer_at, "footer points to a summary at offset " + std::to_string(summary_start) +
                                             " outside the file");
    if (summary_crc != 0) {
      uint32_t crc = crc32(0, map.data() + summary_start, footer_at + kRecordPrefix + 16 - summary_start);
      if (crc != summary_crc) throw FormatError(path, footer_at, "summary CRC mismatch (corrupt summary)");
    }
    Cursor c(path, map.data(), summary_start, footer_at);
    while (c.left() > 0) {
      auto r = next_record(c);
      Cursor b(path, map.data(), r.body, r.body + r.body_len);
      switch (r.op) {
        case kSchema: { auto s = parse_schema(b); schemas[s.id] = s; break; }
        case kChannel: { auto ch = parse_channel(b); channels[ch.id] = ch; break; }
        case kStatistics: {
          have_stats = true;
          stats.message_count = b.u64("message count");
          stats.schema_count = b.u16("schema count");
          stats.channel_count = b.u32("channel count");
          stats.attachment_count = b.u32("attachment count");
          stats.metadata_count = b.u32("metadata count");
          stats.chunk_count = b.u32("chunk count");
          stats.message_start_time = b.u64("message start time");
          stats.message_end_time = b.u64("message end time");
          uint32_t n = b.u32("channel message counts");
          Cursor m(path, map.data(), b.pos(), b.pos() + n);
          b.take(n, "channel message counts");
          while (m.left() > 0) {
            uint16_t ch = m.u16("channel id");
            stats.channel_message_counts[ch] = m.u64("count");
          }
          break;
        }
        case kChunkIndex: {
          ChunkInfo ci;
          ci.message_start_time = b.u64("chunk index start");
          ci.message_end_time = b.u64("chunk index end");
          ci.offset = b.u64("chunk offset");
          ci.length = b.u64("chunk length");
          b.take(b.u32("message index offsets"), "message index offsets");
          b.u64("message index length");
          ci.compression = b.str("compression");
          ci.compressed_size = b.u64("compressed size");
          ci.uncompressed_size = b.u64("uncompressed size");
          if (ci.offset + ci.length > map.size() || ci.length < kRecordPrefix || ci.offset < sizeof kMagic)
            throw FormatError(path, r.start, "chunk index points outside the file");
          if (indexed_chunks.insert(ci.offset).second) chunks.push_back(ci);
          break;
        }
        case kAttachmentIndex: {
          AttachmentInfo a;
          a.offset = b.u64("attachment offset");
          a.length = b.u64("attachment length");
          a.log_time = b.u64("attachment log time");
          a.create_time = b.u64("attachment create time");
          a.data_size = b.u64("attachment data size");
          a.name = b.str("attachment name");
          a.media_type = b.str("attachment media type");
          // An index entry must point at its record: @mcap/core 2.1's writer, for one,
          // gives unchunked files attachment and metadata offsets that miss it (it does
          // not count the records it still buffers). Such an entry is dropped, and the
          // scan of the data section finds the record itself.
          if (record_at(a.offset, a.length, kAttachment) && indexed_attachments.insert(a.offset).second) attachments.push_back(a);
          break;
        }
        case kMetadataIndex: {
          uint64_t off = b.u64("metadata offset"), len = b.u64("metadata length");
          b.str("metadata name");
          if (auto mr = record_at(off, len, kMetadata); mr && indexed_metadata.insert(off).second) metadata.push_back(parse_metadata(*mr));
          break;
        }
        default: break;  // summary offsets, and opcodes this reader does not know
      }
    }
  }

  // The record an index entry points at, if it is one of `op` and exactly `len` long.
  std::optional<RecordRef> record_at(uint64_t off, uint64_t len, uint8_t op) const {
    if (off < sizeof kMagic || len < kRecordPrefix || off > map.size() || len > map.size() - off) return std::nullopt;
    if (map.data()[off] != op) return std::nullopt;
    uint64_t body_len = 0;
    std::memcpy(&body_len, map.data() + off + 1, 8);
    if (body_len != len - kRecordPrefix) return std::nullopt;
    return RecordRef{op, off, off + kRecordPrefix, body_len};
  }

  AttachmentInfo parse_attachment(const RecordRef& r, std::span<const uint8_t>* data = nullptr, bool* crc_ok = nullptr) const {
    return parse_attachment_record(path, map.data(), r, data, crc_ok);
  }
  MetadataInfo parse_metadata(const RecordRef& r) const { return parse_metadata_record(path, map.data(), r); }

  // Does the summary say all the file holds? Its Statistics count schemas, channels,
  // chunks, attachments and metadata; a file with messages but no chunks keeps them
  // outside any index.
  bool summary_complete() const {
    if (!has_summary || !have_stats) return false;
    if (stats.message_count > 0 && stats.chunk_count == 0) return false;
    return chunks.size() >= stats.chunk_count && schemas.size() >= stats.schema_count &&
           channels.size() >= stats.channel_count && attachments.size() >= stats.attachment_count &&
           metadata.size() >= stats.metadata_count;
  }

  // The data section, record by record (chunk bodies are skipped, not decompressed):
  // schemas, channels, chunks, loose messages, attachments and metadata that the summary
  // did not index. Then, when schemas, channels or the message counts are still missing,
  // the chunks' contents.
  void scan_data(uint64_t from, uint64_t to) {
    Cursor c(path, map.data(), from, to);
    std::vector<std::pair<uint64_t, ChunkHeader>> chunk_headers;  // of every chunk, by offset
    while (c.left() > 0) {
      // Trailing magic after a footer ends the file.
      if (c.left() == sizeof kMagic && std::memcmp(map.data() + c.pos(), kMagic, sizeof kMagic) == 0) break;
      auto r = next_record(c);
      Cursor b(path, map.data(), r.body, r.body + r.body_len);
      if (r.op == kSchema) {
        auto s = parse_schema(b);
        schemas.emplace(s.id, s);
      } else if (r.op == kChannel) {
        auto ch = parse_channel(b);
        channels.emplace(ch.id, ch);
      } else if (r.op == kMessage) {
        b.u16("channel id");
        b.u32("sequence");
        uint64_t t = b.u64("log time");
        b.u64("publish time");
        blocks.push_back({false, r.start, kRecordPrefix + r.body_len, t, t});
      } else if (r.op == kChunk) {
        auto h = parse_chunk(b);
        chunk_headers.emplace_back(r.start, h);
        if (indexed_chunks.insert(r.start).second)
          chunks.push_back({h.start, h.end, r.start, kRecordPrefix + r.body_len, h.compression, h.records_len, h.uncompressed_size});
      } else if (r.op == kAttachment) {
        if (indexed_attachments.insert(r.start).second) attachments.push_back(parse_attachment(r));
      } else if (r.op == kMetadata) {
        if (indexed_metadata.insert(r.start).second) metadata.push_back(parse_metadata(r));
      } else if (r.op == kDataEnd || r.op == kFooter) {
        break;  // a summary (or the footer) follows
      }
      // Message indexes, and opcodes this reader does not know, are skipped.
    }
    const bool need_names = !have_stats || schemas.size() < stats.schema_count || channels.size() < stats.channel_count;
    if (!need_names) return;
    for (auto& [offset, h] : chunk_headers) {
      const uint8_t* data = nullptr;
      auto keep = load_chunk(h, offset, &data);
      Cursor in(path, data, 0, h.uncompressed_size, h.compression.empty() ? h.records_at : 0);
      while (in.left() > 0) {
        auto rr = next_record(in);
        Cursor rb(path, data, rr.body, rr.body + rr.body_len, h.compression.empty() ? h.records_at : 0);
        if (rr.op == kSchema) { auto s = parse_schema(rb); schemas.emplace(s.id, s); }
        else if (rr.op == kChannel) { auto ch = parse_channel(rb); channels.emplace(ch.id, ch); }
      }
    }
  }

  // Blocks (chunks and loose messages) in file order, for iterate().
  void make_blocks() {
    std::sort(chunks.begin(), chunks.end(), [](auto& a, auto& b) { return a.offset < b.offset; });
    for (auto& ci : chunks) blocks.push_back({true, ci.offset, ci.length, ci.message_start_time, ci.message_end_time});
    std::stable_sort(blocks.begin(), blocks.end(), [](auto& a, auto& b) { return a.offset < b.offset; });
  }

  // Statistics the hard way (no Statistics record): every message is read.
  void count_messages() {
    stats = {};
    stats.schema_count = static_cast<uint16_t>(schemas.size());
    stats.channel_count = static_cast<uint32_t>(channels.size());
    stats.chunk_count = static_cast<uint32_t>(chunks.size());
    stats.attachment_count = static_cast<uint32_t>(attachments.size());
    stats.metadata_count = static_cast<uint32_t>(metadata.size());
    bool first = true;
    iterate({}, [&](const MessageView& m) {
      if (first) stats.message_start_time = stats.message_end_time = m.log_time;
      first = false;
      stats.message_count++;
      stats.channel_message_counts[m.channel->id]++;
      stats.message_start_time = std::min(stats.message_start_time, m.log_time);
      stats.message_end_time = std::max(stats.message_end_time, m.log_time);
      return true;
    });
  }

  struct Pending {
    uint64_t log_time;
    uint64_t order;  // file order for ties
    const uint8_t* rec;  // message record body
    uint64_t len;
    std::shared_ptr<std::vector<uint8_t>> keep;
    bool operator>(const Pending& o) const { return log_time != o.log_time ? log_time > o.log_time : order > o.order; }
  };

  void iterate(const ReadOptions& o, const std::function<bool(const MessageView&)>& fn) const {
    std::set<uint16_t> want;
    for (auto& t : o.topics)
      for (auto& [id, ch] : channels)
        if (ch.topic == t) want.insert(id);
    if (!o.topics.empty() && want.empty()) return;
    uint64_t lo = o.start_ns.value_or(0), hi = o.end_ns.value_or(UINT64_MAX);
    std::vector<const Block*> order;
    for (auto& b : blocks)
      if (b.end >= lo && b.start < hi) order.push_back(&b);
    std::stable_sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->start < b->start; });
    std::priority_queue<Pending, std::vector<Pending>, std::greater<>> heap;
    uint64_t seq = 0;
    auto push_msg = [&](const uint8_t* body, uint64_t len, uint64_t abs, const std::shared_ptr<std::vector<uint8_t>>& keep) {
      Cursor m(path, body, 0, len, abs);
      uint16_t ch = m.u16("channel id");
      m.u32("sequence");
      uint64_t t = m.u64("log time");
      m.u64("publish time");
      if (!want.empty() && !want.count(ch)) return;
      if (t < lo || t >= hi) return;
      if (!channels.count(ch)) throw FormatError(path, abs, "message for channel " + std::to_string(ch) + ", which has no Channel record");
      heap.push({t, seq++, body, len, keep});
    };
    auto load = [&](const Block& b) {
      Cursor c(path, map.data(), b.offset, b.offset + b.length);
      auto r = next_record(c);
      if (!b.chunk) {
        push_msg(map.data() + r.body, r.body_len, r.body, nullptr);
        return;
      }
      if (r.op != kChunk) throw FormatError(path, b.offset, "chunk index points to a record that is not a chunk");
      auto h = parse_chunk(Cursor(path, map.data(), r.body, r.body + r.body_len));
      const uint8_t* data = nullptr;
      auto keep = load_chunk(h, b.offset, &data);
      Cursor in(path, data, 0, h.uncompressed_size, 0);
      while (in.left() > 0) {
        auto rr = next_record(in);
        if (rr.op == kMessage) push_msg(data + rr.body, rr.body_len, h.compression.empty() ? h.records_at + rr.body : rr.body, keep);
      }
    };
    std::size_t next = 0;
    while (true) {
      while (next < order.size() && (heap.empty() || order[next]->start <= heap.top().log_time)) load(*order[next++]);
      if (heap.empty()) break;
      Pending p = heap.top();
      heap.pop();
      Cursor m(path, p.rec, 0, p.len);
      MessageView v{};
      v.channel = &channels.at(m.u16("channel id"));
      v.sequence = m.u32("sequence");
      v.log_time = m.u64("log time");
      v.publish_time = m.u64("publish time");
      v.data = std::span<const uint8_t>(p.rec + m.pos(), p.len - m.pos());
      if (!fn(v)) return;
    }
  }
};

Reader::Reader(const std::string& path) : p_(std::make_unique<Impl>(path)) {
  auto& p = *p_;
  uint64_t after_header = 0;
  check_magic_and_header(path, p.map, &after_header);
  uint64_t n = p.map.size();
  bool footer = n >= sizeof kMagic + kFooterSize + after_header &&
                std::memcmp(p.map.data() + n - sizeof kMagic, kMagic, sizeof kMagic) == 0 &&
                p.map.data()[n - sizeof kMagic - kFooterSize] == kFooter;
  uint64_t data_end = n;
  if (footer) {
    uint64_t at = n - sizeof kMagic - kFooterSize;
    Cursor c(path, p.map.data(), at + 1, n - sizeof kMagic);
    if (c.u64("footer length") != 20) throw FormatError(path, at, "footer record has a bad length");
    uint64_t summary_start = c.u64("summary start");
    c.u64("summary offset start");
    uint32_t crc = c.u32("summary crc");
    data_end = at;
    if (summary_start != 0) {
      p.read_summary(summary_start, at, crc);
      p.has_summary = true;
      data_end = summary_start;
    }
  }
  if (!p.summary_complete()) p.scan_data(after_header, data_end);
  p.make_blocks();
  std::sort(p.attachments.begin(), p.attachments.end(), [](auto& a, auto& b) { return a.offset < b.offset; });
  std::sort(p.metadata.begin(), p.metadata.end(), [](auto& a, auto& b) { return a.offset < b.offset; });
  if (!p.have_stats) p.count_messages();
}

Reader::~Reader() = default;
const std::string& Reader::path() const { return p_->path; }
uint64_t Reader::file_size() const { return p_->map.size(); }
bool Reader::has_summary() const { return p_->has_summary; }
const std::map<uint16_t, Schema>& Reader::schemas() const { return p_->schemas; }
const std::map<uint16_t, Channel>& Reader::channels() const { return p_->channels; }
const Statistics& Reader::statistics() const { return p_->stats; }
const std::vector<ChunkInfo>& Reader::chunks() const { return p_->chunks; }
const std::vector<AttachmentInfo>& Reader::attachments() const { return p_->attachments; }
const std::vector<MetadataInfo>& Reader::metadata() const { return p_->metadata; }

std::span<const uint8_t> Reader::attachment_data(const AttachmentInfo& a) const {
  auto& p = *p_;
  auto r = p.record_at(a.offset, a.length, kAttachment);
  if (!r) throw FormatError(p.path, a.offset, "attachment '" + a.name + "': no Attachment record there");
  std::span<const uint8_t> data;
  bool crc_ok = false;
  p.parse_attachment(*r, &data, &crc_ok);
  if (!crc_ok) throw FormatError(p.path, a.offset, "attachment '" + a.name + "': CRC mismatch (corrupt data)");
  return data;
}

const Channel* Reader::channel(std::string_view topic) const {
  for (auto& [id, c] : p_->channels)
    if (c.topic == topic) return &c;
  return nullptr;
}

const Schema* Reader::schema_of(const Channel& c) const {
  auto it = p_->schemas.find(c.schema_id);
  return it == p_->schemas.end() ? nullptr : &it->second;
}

void Reader::for_each(const ReadOptions& o, const std::function<bool(const MessageView&)>& fn) const {
  p_->iterate(o, fn);
}

// ---- recovery ------------------------------------------------------------------

RecoverResult recover(const std::string& in, const std::string& out) {
  Mapping m(in);
  uint64_t pos = 0;
  check_magic_and_header(in, m, &pos);
  RecoverResult res;
  std::unique_ptr<Writer> w;
  std::map<uint16_t, uint16_t> schema_ids, channel_ids;  // input id -> output id
  std::map<uint16_t, Schema> pending_schemas;
  std::map<uint16_t, Channel> pending_channels;
  auto writer = [&](const std::string& compression) -> Writer& {
    if (!w) {
      WriterOptions o;
      o.compression = compression.empty() ? Compression::None : parse_compression(compression);
      w = std::make_unique<Writer>(out, o);
    }
    return *w;
  };
  // Schemas and channels are written on first use, so the output's ids stay dense.
  auto channel_id = [&](uint16_t in_ch, const std::string& comp) -> uint16_t {
    if (auto it = channel_ids.find(in_ch); it != channel_ids.end()) return it->second;
    auto c = pending_channels.find(in_ch);
    if (c == pending_channels.end()) return 0;
    uint16_t sid = 0;
    if (c->second.schema_id != 0) {
      if (auto it = schema_ids.find(c->second.schema_id); it != schema_ids.end()) sid = it->second;
      else if (auto s = pending_schemas.find(c->second.schema_id); s != pending_schemas.end())
        sid = schema_ids[s->first] = writer(comp).add_schema(s->second.name, s->second.encoding, s->second.data);
      else return 0;
    }
    return channel_ids[in_ch] = writer(comp).add_channel(sid, c->second.topic, c->second.message_encoding, c->second.metadata);
  };
  auto emit = [&](const uint8_t* body, uint64_t len, const std::string& comp) {
    Cursor c(in, body, 0, len);
    uint16_t ch = c.u16("channel id");
    uint32_t seq = c.u32("sequence");
    uint64_t lt = c.u64("log time"), pt = c.u64("publish time");
    uint16_t oc = channel_id(ch, comp);
    if (oc == 0) return;  // no channel record survived for it
    writer(comp).write(oc, seq, lt, pt, std::span<const uint8_t>(body + c.pos(), len - c.pos()));
    res.messages++;
  };
  std::string comp;  // the compression of the first chunk is kept
  bool comp_known = false;
  Cursor c(in, m.data(), pos, m.size());
  res.valid_until = pos;
  try {
    while (c.left() > 0) {
      uint64_t start = c.pos();
      auto r = next_record(c);
      Cursor b(in, m.data(), r.body, r.body + r.body_len);
      if (r.op == kSchema) {
        auto s = parse_schema(b);
        pending_schemas[s.id] = s;
      } else if (r.op == kChannel) {
        auto ch = parse_channel(b);
        pending_channels[ch.id] = ch;
      } else if (r.op == kMessage) {
        emit(m.data() + r.body, r.body_len, comp);
      } else if (r.op == kAttachment) {
        std::span<const uint8_t> data;
        bool ok = false;
        auto a = parse_attachment_record(in, m.data(), r, &data, &ok);
        if (!ok) throw FormatError(in, start, "attachment '" + a.name + "': CRC mismatch");
        writer(comp).add_attachment(a.name, a.media_type, a.log_time, a.create_time, data);
        res.attachments++;
      } else if (r.op == kMetadata) {
        auto md = parse_metadata_record(in, m.data(), r);
        writer(comp).add_metadata(md.name, md.metadata);
        res.metadata++;
      } else if (r.op == kChunk) {
        auto h = parse_chunk(b);
        if (!comp_known) comp = h.compression, comp_known = true;
        std::vector<uint8_t> buf;
        const uint8_t* data = m.data() + h.records_at;
        if (!h.compression.empty()) {
          std::string what;
          if (!decompress(h.compression, data, h.records_len, buf, h.uncompressed_size, &what))
            throw FormatError(in, start, "chunk: " + what);
          data = buf.data();
        } else if (h.records_len != h.uncompressed_size) {
          throw FormatError(in, start, "uncompressed chunk size mismatch");
        }
        if (h.crc != 0 && crc32(0, data, h.uncompressed_size) != h.crc) throw FormatError(in, start, "chunk CRC mismatch");
        // Parse everything first: a chunk is recovered whole or not at all.
        Cursor cc(in, data, 0, h.uncompressed_size);
        std::vector<RecordRef> recs;
        while (cc.left() > 0) recs.push_back(next_record(cc));
        for (auto& rr : recs) {
          Cursor rb(in, data, rr.body, rr.body + rr.body_len);
          if (rr.op == kSchema) { auto s = parse_schema(rb); pending_schemas.emplace(s.id, s); }
          else if (rr.op == kChannel) { auto ch = parse_channel(rb); pending_channels.emplace(ch.id, ch); }
          else if (rr.op == kMessage) emit(data + rr.body, rr.body_len, comp);
        }
        res.chunks++;
      } else if (r.op == kDataEnd) {
        res.valid_until = c.pos();
        res.had_summary = true;
        break;
      } else if (r.op == kFooter) {
        break;
      }
      res.valid_until = c.pos();
    }
  } catch (const FormatError& e) {
    res.stopped_because = e.what();
  }
  if (res.valid_until >= m.size()) res.stopped_because.clear();
  writer(comp).close();
  return res;
}

}  // namespace dockline::recorder::mcap
