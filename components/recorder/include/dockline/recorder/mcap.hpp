#pragma once
// MCAP files (https://mcap.dev/spec), written and read by dockline itself: chunked
// messages (zstd, lz4 or none), message indexes after every chunk and a complete
// summary (schemas, channels, statistics, chunk indexes, summary offsets) so readers
// can seek. No DDS here: payloads are opaque bytes (dockline stores CDR with an
// `omgidl` schema; see recorder.hpp).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dockline/base/error.hpp"

namespace dockline::recorder::mcap {

enum class Compression { None, Zstd, Lz4 };
const char* compression_name(Compression c);  // "", "zstd", "lz4" as in the file
// Parses "none", "zstd", "lz4"; throws Error otherwise.
Compression parse_compression(const std::string& s);

// A malformed, truncated or non-MCAP file: names the file, the byte offset and what is wrong.
class FormatError : public Error {
 public:
  FormatError(std::string file, uint64_t offset, const std::string& what);
  const std::string& file() const { return file_; }
  uint64_t offset() const { return offset_; }

 private:
  std::string file_;
  uint64_t offset_;
};

struct Schema {
  uint16_t id = 0;
  std::string name;      // omgidl: the root type, "dockline_msgs::msg::dds_::Image_"
  std::string encoding;  // "omgidl"
  std::string data;      // the schema text
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;  // ns
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct ChunkInfo {
  uint64_t message_start_time = 0, message_end_time = 0;
  uint64_t offset = 0, length = 0;  // the whole Chunk record in the file
  std::string compression;
  uint64_t compressed_size = 0, uncompressed_size = 0;
};

// An Attachment record (a file stored in the recording, e.g. a calibration).
struct AttachmentInfo {
  std::string name, media_type;
  uint64_t log_time = 0, create_time = 0;  // ns
  uint64_t data_size = 0;
  uint64_t offset = 0, length = 0;  // the whole Attachment record in the file
};

// A Metadata record: a named map of strings.
struct MetadataInfo {
  std::string name;
  std::map<std::string, std::string> metadata;
  uint64_t offset = 0, length = 0;  // the whole Metadata record in the file
};

// ---- writing -------------------------------------------------------------------

struct WriterOptions {
  Compression compression = Compression::Zstd;
  std::size_t chunk_size = 4u << 20;  // uncompressed bytes before a chunk is closed
  int zstd_level = 1;                 // fast: recording must keep up with the sensors
  std::string profile;                // Header.profile ("" : no well-known profile)
  std::string library = "dockline";
};

class Writer {
 public:
  // Creates (truncates) `path`; throws Error naming the file.
  explicit Writer(const std::string& path, WriterOptions opts = {});
  ~Writer();  // closes if still open (errors are reported on stderr then)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  uint16_t add_schema(const std::string& name, const std::string& encoding, std::string_view data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  // Times in ns. The payload is copied into the current chunk.
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
             std::span<const uint8_t> data);
  // An Attachment record (a file carried in the recording: a calibration, a launch file)
  // and a Metadata record (named string pairs), each between chunks (the open chunk is
  // written first) and indexed in the summary.
  void add_attachment(const std::string& name, const std::string& media_type, uint64_t log_time, uint64_t create_time,
                      std::span<const uint8_t> data);
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata);
  // Writes the open chunk, DataEnd, the summary and the footer. Idempotent.
  void close();
  bool is_open() const;
  const std::string& path() const;
  uint64_t bytes_written() const;  // file size so far (pending chunk not included)
  uint64_t message_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

// ---- reading -------------------------------------------------------------------

struct MessageView {
  const Channel* channel;
  uint32_t sequence;
  uint64_t log_time, publish_time;  // ns
  std::span<const uint8_t> data;    // valid during the callback only
};

struct ReadOptions {
  std::vector<std::string> topics;       // empty: all
  std::optional<uint64_t> start_ns;      // log_time >= start
  std::optional<uint64_t> end_ns;        // log_time < end
};

class Reader {
 public:
  // Opens and indexes a file. Every valid combination of MCAP's optional parts is read:
  // chunked or not, with or without message indexes, chunk indexes, statistics, summary
  // offsets, attachment and metadata indexes, schemas and channels repeated in the
  // summary or found only in the data section (inside chunks too), channel id 0,
  // schemaless channels (schema id 0), records with trailing bytes. The summary is used
  // as far as it is complete (its Statistics say what the file holds); whatever it leaves
  // out is found by a linear scan of the data section, decompressing chunks only when
  // schemas, channels or message counts are missing. Throws FormatError for anything
  // malformed or cut off.
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& path() const;
  uint64_t file_size() const;
  bool has_summary() const;  // false: indexed by a linear scan
  const std::map<uint16_t, Schema>& schemas() const;
  const std::map<uint16_t, Channel>& channels() const;
  const Channel* channel(std::string_view topic) const;  // nullptr if absent
  const Schema* schema_of(const Channel& c) const;
  const Statistics& statistics() const;
  const std::vector<ChunkInfo>& chunks() const;  // in file order
  const std::vector<AttachmentInfo>& attachments() const;  // in file order
  const std::vector<MetadataInfo>& metadata() const;       // in file order
  // An attachment's bytes, checked against its CRC (FormatError if they differ); valid
  // while the Reader lives.
  std::span<const uint8_t> attachment_data(const AttachmentInfo& a) const;

  // Messages in log-time order (ties in file order); `fn` returns false to stop.
  void for_each(const ReadOptions& o, const std::function<bool(const MessageView&)>& fn) const;
  void for_each(const std::function<bool(const MessageView&)>& fn) const { for_each({}, fn); }

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

// ---- bags of several files -----------------------------------------------------

// A recording that may span files: one MCAP file; a rosbag2 bag (its directory, or its
// metadata.yaml, whose relative_file_paths list the split files in order); or a directory
// of files split by `dockline record --split-size` (NAME_0.mcap, NAME_1.mcap, ... in index
// order). Channels and schemas of the files are joined by topic, encodings and schema
// (each file numbers its own), statistics added up, and messages come in log-time order
// across the files (ties in file order). Throws Error for a missing or unreadable file or
// metadata.yaml, FormatError as Reader does.
class Bag {
 public:
  explicit Bag(const std::string& path);
  ~Bag();
  Bag(const Bag&) = delete;
  Bag& operator=(const Bag&) = delete;

  const std::string& path() const;                // as given
  const std::vector<std::string>& files() const;  // the MCAP files, in order
  uint64_t file_size() const;                     // of all files
  bool has_summary() const;                       // every file has one
  const std::map<uint16_t, Schema>& schemas() const;
  const std::map<uint16_t, Channel>& channels() const;
  const Channel* channel(std::string_view topic) const;
  const Schema* schema_of(const Channel& c) const;
  const Statistics& statistics() const;
  const std::vector<ChunkInfo>& chunks() const;            // of every file
  const std::vector<AttachmentInfo>& attachments() const;  // of every file (offsets within their own)
  const std::vector<MetadataInfo>& metadata() const;
  void for_each(const ReadOptions& o, const std::function<bool(const MessageView&)>& fn) const;
  void for_each(const std::function<bool(const MessageView&)>& fn) const { for_each({}, fn); }

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

// ---- recovery ------------------------------------------------------------------

struct RecoverResult {
  uint64_t chunks = 0, messages = 0, attachments = 0, metadata = 0;
  uint64_t valid_until = 0;  // offset of the first byte not recovered (== input size when nothing was lost)
  std::string stopped_because;  // empty when the whole data section was readable
  bool had_summary = false;
};

// Rewrites `in` into `out` up to its last complete, intact chunk (a file cut off by
// power loss or kill -9: no summary, partial last chunk), with a full summary; attachments
// and metadata records before that point are carried over (an attachment whose CRC does
// not match ends the recovery there, as a damaged chunk does). Throws
// FormatError when `in` is not MCAP at all (bad magic or header).
RecoverResult recover(const std::string& in, const std::string& out);

}  // namespace dockline::recorder::mcap
