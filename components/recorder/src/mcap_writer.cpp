// MCAP writer: data section of Schema/Channel records and compressed chunks, each chunk
// followed by one MessageIndex per channel; on close DataEnd, the summary and the footer.
#include <zlib.h>
#include <zstd.h>
#include <lz4frame.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "mcap_format.hpp"

namespace dockline::recorder::mcap {

using namespace detail;

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::None: return "";
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
  }
  return "";
}

Compression parse_compression(const std::string& s) {
  if (s == "none" || s.empty()) return Compression::None;
  if (s == "zstd") return Compression::Zstd;
  if (s == "lz4") return Compression::Lz4;
  throw Error("compression must be zstd, lz4 or none, got '" + s + "'");
}

FormatError::FormatError(std::string file, uint64_t offset, const std::string& what)
    : Error(file + ": offset " + std::to_string(offset) + ": " + what), file_(std::move(file)), offset_(offset) {}

namespace detail {

uint32_t crc32(uint32_t crc, const void* data, std::size_t n) {
  // zlib's CRC-32 is the IEEE polynomial MCAP specifies; it takes at most 4 GiB per call.
  auto* p = static_cast<const Bytef*>(data);
  while (n > 0) {
    uInt k = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<uint32_t>(::crc32(crc, p, k));
    p += k;
    n -= k;
  }
  return crc;
}

Compressor::Compressor(Compression c, int level) : c_(c), level_(level) {
  if (c_ == Compression::Zstd) zctx_ = ZSTD_createCCtx();
}
Compressor::~Compressor() {
  if (zctx_) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zctx_));
}

void Compressor::compress(const uint8_t* in, std::size_t n, std::vector<uint8_t>& out) {
  if (c_ == Compression::Zstd) {
    out.resize(ZSTD_compressBound(n));
    std::size_t r = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zctx_), out.data(), out.size(), in, n, level_);
    if (ZSTD_isError(r)) throw Error(std::string("zstd compression failed: ") + ZSTD_getErrorName(r));
    out.resize(r);
  } else if (c_ == Compression::Lz4) {
    // The LZ4 frame format, which MCAP readers expect (not raw blocks).
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = n;
    out.resize(LZ4F_compressFrameBound(n, &prefs));
    std::size_t r = LZ4F_compressFrame(out.data(), out.size(), in, n, &prefs);
    if (LZ4F_isError(r)) throw Error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(r));
    out.resize(r);
  }
}

bool decompress(const std::string& compression, const uint8_t* in, std::size_t n, std::vector<uint8_t>& out,
                uint64_t uncompressed_size, std::string* what) {
  // The size is the file's word: check it against what the compressed bytes can hold
  // before allocating it (a corrupt size once asked for exabytes: std::bad_alloc; with an
  // unknown compression name, std::length_error before the name was even checked).
  if (compression != "zstd" && compression != "lz4") {
    *what = "unsupported chunk compression '" + compression + "'";
    return false;
  }
  if (compression == "zstd") {
    const unsigned long long declared = ZSTD_getFrameContentSize(in, n);
    if (declared == ZSTD_CONTENTSIZE_ERROR) {
      *what = "zstd: not a zstd frame";
      return false;
    }
    // A zstd block holds at most 128 KiB and takes at least 3 bytes (an RLE block 4).
    const uint64_t bound = (static_cast<uint64_t>(n) / 3 + 1) * 131072;
    if ((declared != ZSTD_CONTENTSIZE_UNKNOWN && declared > uncompressed_size) || uncompressed_size > bound) {
      *what = "zstd: chunk says " + std::to_string(uncompressed_size) + " bytes, its " + std::to_string(n) +
              " compressed bytes " +
              (declared != ZSTD_CONTENTSIZE_UNKNOWN ? "declare " + std::to_string(declared)
                                                    : "hold at most " + std::to_string(bound));
      return false;
    }
  } else if (uncompressed_size > 256 * static_cast<uint64_t>(n) + 65536) {  // lz4
    *what = "lz4: chunk says " + std::to_string(uncompressed_size) + " bytes, more than " + std::to_string(n) +
            " compressed bytes can hold";
    return false;
  }
  try {
    out.resize(uncompressed_size);
  } catch (const std::exception&) {  // bad_alloc, length_error
    *what = "cannot allocate " + std::to_string(uncompressed_size) + " bytes for the chunk";
    return false;
  }
  if (compression == "zstd") {
    std::size_t r = ZSTD_decompress(out.data(), out.size(), in, n);
    if (ZSTD_isError(r)) {
      *what = std::string("zstd: ") + ZSTD_getErrorName(r);
      return false;
    }
    if (r != uncompressed_size) {
      *what = "zstd: " + std::to_string(r) + " bytes decompressed, chunk says " + std::to_string(uncompressed_size);
      return false;
    }
    return true;
  }
  // lz4
  LZ4F_dctx* d = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&d, LZ4F_VERSION))) {
    *what = "lz4: no decompression context";
    return false;
  }
  std::size_t src_left = n, dst_done = 0;
  const uint8_t* src = in;
  bool ok = true;
  while (src_left > 0) {
    std::size_t dst_n = out.size() - dst_done, src_n = src_left;
    std::size_t r = LZ4F_decompress(d, out.data() + dst_done, &dst_n, src, &src_n, nullptr);
    if (LZ4F_isError(r)) {
      *what = std::string("lz4: ") + LZ4F_getErrorName(r);
      ok = false;
      break;
    }
    dst_done += dst_n;
    src += src_n;
    src_left -= src_n;
    if (r == 0) break;  // frame complete
    if (src_n == 0 && dst_n == 0) {
      *what = "lz4: truncated frame";
      ok = false;
      break;
    }
  }
  LZ4F_freeDecompressionContext(d);
  if (ok && dst_done != uncompressed_size) {
    *what = "lz4: " + std::to_string(dst_done) + " bytes decompressed, chunk says " + std::to_string(uncompressed_size);
    ok = false;
  }
  return ok;
}

}  // namespace detail

struct Writer::Impl {
  std::string path;
  WriterOptions opts;
  std::FILE* f = nullptr;
  uint64_t pos = 0;
  uint32_t data_crc = 0;
  bool in_summary = false;
  uint32_t summary_crc = 0;
  Compressor comp;

  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  Statistics stats;
  std::vector<ChunkInfo> chunk_infos;
  std::vector<std::map<uint16_t, uint64_t>> chunk_index_offsets;
  std::vector<uint64_t> chunk_index_lengths;
  std::vector<AttachmentInfo> attachments;
  std::vector<MetadataInfo> metadata;

  // The open chunk: its records uncompressed, and the index of its messages.
  std::vector<uint8_t> chunk;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index;
  uint64_t chunk_start = 0, chunk_end = 0;
  std::vector<uint8_t> compressed, rec;

  Impl(const std::string& p, WriterOptions o) : path(p), opts(std::move(o)), comp(opts.compression, opts.zstd_level) {}

  void put(const void* d, std::size_t n) {
    if (n && std::fwrite(d, 1, n, f) != n)
      throw Error(path + ": write failed at offset " + std::to_string(pos) + ": " + std::strerror(errno));
    if (in_summary) summary_crc = crc32(summary_crc, d, n);
    else data_crc = crc32(data_crc, d, n);
    pos += n;
  }
  void put(const std::vector<uint8_t>& b) { put(b.data(), b.size()); }
  // The same for bytes whose CRC is known already: the data-section CRC is extended
  // with crc32_combine instead of a second pass over a 9 MB frame.
  void put_known_crc(const void* d, std::size_t n, uint32_t crc) {
    if (n && std::fwrite(d, 1, n, f) != n)
      throw Error(path + ": write failed at offset " + std::to_string(pos) + ": " + std::strerror(errno));
    data_crc = static_cast<uint32_t>(crc32_combine(data_crc, crc, static_cast<z_off_t>(n)));
    pos += n;
  }

  void flush_chunk() {
    if (chunk.empty()) return;
    uint32_t crc = crc32(0, chunk.data(), chunk.size());
    const uint8_t* body = chunk.data();
    std::size_t body_n = chunk.size();
    if (opts.compression != Compression::None) {
      comp.compress(chunk.data(), chunk.size(), compressed);
      body = compressed.data();
      body_n = compressed.size();
    }
    const char* cname = compression_name(opts.compression);
    rec.clear();
    Out o{rec};
    o.u8(kChunk);
    o.u64(8 + 8 + 8 + 4 + 4 + std::strlen(cname) + 8 + body_n);
    o.u64(chunk_start);
    o.u64(chunk_end);
    o.u64(chunk.size());
    o.u32(crc);
    o.str(cname);
    o.u64(body_n);
    ChunkInfo ci{chunk_start, chunk_end, pos, rec.size() + body_n, cname, body_n, chunk.size()};
    put(rec);
    if (opts.compression == Compression::None) put_known_crc(body, body_n, crc);
    else put(body, body_n);
    // One MessageIndex per channel, right after the chunk (readers seek with them).
    std::map<uint16_t, uint64_t> offsets;
    uint64_t index_start = pos;
    for (auto& [ch, entries] : index) {
      rec.clear();
      Out m{rec};
      std::size_t at = m.begin_record(kMessageIndex);
      m.u16(ch);
      m.u32(static_cast<uint32_t>(entries.size() * 16));
      for (auto& [t, off] : entries) {
        m.u64(t);
        m.u64(off);
      }
      m.end_record(at);
      offsets[ch] = pos;
      put(rec);
    }
    chunk_infos.push_back(ci);
    chunk_index_offsets.push_back(std::move(offsets));
    chunk_index_lengths.push_back(pos - index_start);
    stats.chunk_count++;
    chunk.clear();
    index.clear();
    // Complete chunks reach the kernel at once: a killed recorder leaves them readable.
    std::fflush(f);
  }
};

Writer::Writer(const std::string& path, WriterOptions opts) : p_(std::make_unique<Impl>(path, std::move(opts))) {
  p_->f = std::fopen(path.c_str(), "wb");
  if (!p_->f) throw Error("cannot create " + path + ": " + std::strerror(errno));
  std::setvbuf(p_->f, nullptr, _IOFBF, 1 << 20);
  p_->put(kMagic, sizeof kMagic);
  std::vector<uint8_t> b;
  Out o{b};
  std::size_t at = o.begin_record(kHeader);
  o.str(p_->opts.profile);
  o.str(p_->opts.library);
  o.end_record(at);
  p_->put(b);
}

Writer::~Writer() {
  if (!is_open()) return;
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap: %s\n", e.what());
  }
}

bool Writer::is_open() const { return p_->f != nullptr; }
const std::string& Writer::path() const { return p_->path; }
uint64_t Writer::bytes_written() const { return p_->pos; }
uint64_t Writer::message_count() const { return p_->stats.message_count; }

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, std::string_view data) {
  if (!is_open()) throw Error(p_->path + ": writer is closed");
  Schema s{static_cast<uint16_t>(p_->schemas.size() + 1), name, encoding, std::string(data)};  // 0 = no schema
  std::vector<uint8_t> b;
  Out o{b};
  std::size_t at = o.begin_record(kSchema);
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);  // uint32 length prefix, like a string
  o.end_record(at);
  p_->put(b);
  p_->schemas.push_back(std::move(s));
  p_->stats.schema_count++;
  return p_->schemas.back().id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  if (!is_open()) throw Error(p_->path + ": writer is closed");
  if (p_->channels.size() >= 65535) throw Error(p_->path + ": too many channels");
  Channel c{static_cast<uint16_t>(p_->channels.size() + 1), schema_id, topic, message_encoding, metadata};
  std::vector<uint8_t> b;
  Out o{b};
  std::size_t at = o.begin_record(kChannel);
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.map(c.metadata);
  o.end_record(at);
  p_->put(b);
  p_->channels.push_back(std::move(c));
  p_->stats.channel_count++;
  return p_->channels.back().id;
}

void Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                   std::span<const uint8_t> data) {
  auto& p = *p_;
  if (!is_open()) throw Error(p.path + ": writer is closed");
  if (channel_id == 0 || channel_id > p.channels.size())
    throw Error(p.path + ": message for unknown channel " + std::to_string(channel_id));
  std::size_t rec_size = kRecordPrefix + kMessageHeader + data.size();
  if (!p.chunk.empty() && p.chunk.size() + rec_size > p.opts.chunk_size) p.flush_chunk();
  if (p.chunk.empty()) {
    p.chunk_start = log_time;
    p.chunk_end = log_time;
    p.chunk.reserve(std::max(p.opts.chunk_size, rec_size));
  }
  p.chunk_start = std::min(p.chunk_start, log_time);
  p.chunk_end = std::max(p.chunk_end, log_time);
  p.index[channel_id].emplace_back(log_time, p.chunk.size());
  Out o{p.chunk};
  o.u8(kMessage);
  o.u64(kMessageHeader + data.size());
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  o.raw(data.data(), data.size());
  auto& st = p.stats;
  if (st.message_count == 0) {
    st.message_start_time = log_time;
    st.message_end_time = log_time;
  }
  st.message_start_time = std::min(st.message_start_time, log_time);
  st.message_end_time = std::max(st.message_end_time, log_time);
  st.message_count++;
  st.channel_message_counts[channel_id]++;
  if (p.chunk.size() >= p.opts.chunk_size) p.flush_chunk();
}

void Writer::add_attachment(const std::string& name, const std::string& media_type, uint64_t log_time,
                            uint64_t create_time, std::span<const uint8_t> data) {
  auto& p = *p_;
  if (!is_open()) throw Error(p.path + ": writer is closed");
  p.flush_chunk();  // attachments live between chunks, never in one
  std::vector<uint8_t> b;
  Out o{b};
  std::size_t at = o.begin_record(kAttachment);
  o.u64(log_time);
  o.u64(create_time);
  o.str(name);
  o.str(media_type);
  o.u64(data.size());
  o.raw(data.data(), data.size());
  // The CRC covers every field before it: from the log time to the end of the data.
  // (begin_record returns the offset of the record's length field; the body follows it.)
  o.u32(static_cast<uint32_t>(crc32(0, b.data() + at + 8, static_cast<uInt>(b.size() - at - 8))));
  o.end_record(at);
  AttachmentInfo a{name, media_type, log_time, create_time, data.size(), p.pos, b.size()};
  p.put(b);
  p.attachments.push_back(std::move(a));
  p.stats.attachment_count++;
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata) {
  auto& p = *p_;
  if (!is_open()) throw Error(p.path + ": writer is closed");
  p.flush_chunk();
  std::vector<uint8_t> b;
  Out o{b};
  std::size_t at = o.begin_record(kMetadata);
  o.str(name);
  o.map(metadata);
  o.end_record(at);
  MetadataInfo m{name, metadata, p.pos, b.size()};
  p.put(b);
  p.metadata.push_back(std::move(m));
  p.stats.metadata_count++;
}

void Writer::close() {
  auto& p = *p_;
  if (!p.f) return;
  p.flush_chunk();
  std::vector<uint8_t> b;
  Out o{b};
  o.u8(kDataEnd);
  o.u64(4);
  o.u32(p.data_crc);  // covers everything before the DataEnd record
  p.put(b);

  p.in_summary = true;
  uint64_t summary_start = p.pos;
  struct Group { uint8_t op; uint64_t start, length; };
  std::vector<Group> groups;
  auto group = [&](uint8_t op, const std::function<void(Out&)>& body) {
    b.clear();
    Out g{b};
    body(g);
    if (b.empty()) return;
    groups.push_back({op, p.pos, b.size()});
    p.put(b);
  };
  group(kSchema, [&](Out& g) {
    for (auto& s : p.schemas) {
      std::size_t at = g.begin_record(kSchema);
      g.u16(s.id);
      g.str(s.name);
      g.str(s.encoding);
      g.str(s.data);
      g.end_record(at);
    }
  });
  group(kChannel, [&](Out& g) {
    for (auto& c : p.channels) {
      std::size_t at = g.begin_record(kChannel);
      g.u16(c.id);
      g.u16(c.schema_id);
      g.str(c.topic);
      g.str(c.message_encoding);
      g.map(c.metadata);
      g.end_record(at);
    }
  });
  group(kStatistics, [&](Out& g) {
    auto& st = p.stats;
    std::size_t at = g.begin_record(kStatistics);
    g.u64(st.message_count);
    g.u16(st.schema_count);
    g.u32(st.channel_count);
    g.u32(st.attachment_count);
    g.u32(st.metadata_count);
    g.u32(st.chunk_count);
    g.u64(st.message_start_time);
    g.u64(st.message_end_time);
    g.u32(static_cast<uint32_t>(st.channel_message_counts.size() * 10));
    for (auto& [ch, n] : st.channel_message_counts) {
      g.u16(ch);
      g.u64(n);
    }
    g.end_record(at);
  });
  group(kChunkIndex, [&](Out& g) {
    for (std::size_t i = 0; i < p.chunk_infos.size(); ++i) {
      auto& c = p.chunk_infos[i];
      std::size_t at = g.begin_record(kChunkIndex);
      g.u64(c.message_start_time);
      g.u64(c.message_end_time);
      g.u64(c.offset);
      g.u64(c.length);
      g.u32(static_cast<uint32_t>(p.chunk_index_offsets[i].size() * 10));
      for (auto& [ch, off] : p.chunk_index_offsets[i]) {
        g.u16(ch);
        g.u64(off);
      }
      g.u64(p.chunk_index_lengths[i]);
      g.str(c.compression);
      g.u64(c.compressed_size);
      g.u64(c.uncompressed_size);
      g.end_record(at);
    }
  });
  group(kAttachmentIndex, [&](Out& g) {
    for (auto& a : p.attachments) {
      std::size_t at = g.begin_record(kAttachmentIndex);
      g.u64(a.offset);
      g.u64(a.length);
      g.u64(a.log_time);
      g.u64(a.create_time);
      g.u64(a.data_size);
      g.str(a.name);
      g.str(a.media_type);
      g.end_record(at);
    }
  });
  group(kMetadataIndex, [&](Out& g) {
    for (auto& m : p.metadata) {
      std::size_t at = g.begin_record(kMetadataIndex);
      g.u64(m.offset);
      g.u64(m.length);
      g.str(m.name);
      g.end_record(at);
    }
  });
  uint64_t summary_offset_start = p.pos;
  b.clear();
  for (auto& gr : groups) {
    Out g{b};
    std::size_t at = g.begin_record(kSummaryOffset);
    g.u8(gr.op);
    g.u64(gr.start);
    g.u64(gr.length);
    g.end_record(at);
  }
  p.put(b);
  // The summary CRC covers the summary up to and including the footer's offset fields.
  b.clear();
  o.u8(kFooter);
  o.u64(8 + 8 + 4);
  o.u64(summary_start);
  o.u64(summary_offset_start);
  p.put(b);
  uint32_t crc = p.summary_crc;
  p.put(&crc, 4);
  p.put(kMagic, sizeof kMagic);
  std::FILE* f = p.f;
  p.f = nullptr;
  if (std::fclose(f) != 0) throw Error(p.path + ": close failed: " + std::strerror(errno));
}

}  // namespace dockline::recorder::mcap
