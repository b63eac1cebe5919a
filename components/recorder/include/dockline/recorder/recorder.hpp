#pragma once
// Recording DDS topics into MCAP: topics are picked up as their writers are discovered,
// one channel each (schema: the type's OMG IDL, encoding `cdr`, the writer's QoS in the
// channel metadata). Samples from other processes are stored as the CDR bytes DDS
// received; samples published in this process (intra-process, never on DDS) are
// serialised once here. Everything runs on the executor given to it.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "dockline/core/executor.hpp"
#include "dockline/recorder/mcap.hpp"

namespace dockline::recorder {

struct RecordOptions {
  std::string path;                    // FILE.mcap (with a split size: FILE_0.mcap, FILE_1.mcap, ...)
  std::vector<std::string> topics;     // ROS names; empty = every topic (--all)
  mcap::Compression compression = mcap::Compression::Zstd;
  uint64_t split_bytes = 0;            // 0: one file
  std::size_t chunk_size = 4u << 20;
  bool include_local = true;           // samples published in this process
  // Also write Foxglove's well-known schemas (dockline/foxglove/convert.hpp): camera frames
  // and sonar fans as foxglove::RawImage, poses as foxglove::FrameTransform, on /foxglove/...
  bool foxglove = false;
};

struct TopicStats {
  std::string topic, type;  // derived /foxglove topics are counted with their source
  uint64_t messages = 0, bytes = 0;
  // Samples of this topic that did not make it into the file: DDS SAMPLE_LOST and
  // SAMPLE_REJECTED counts of our reader, in-process samples dropped because our queue
  // was full, and writes that failed. (Reader history is KEEP_ALL, so DDS never
  // overwrites an unrecorded sample silently.)
  uint64_t lost = 0;
  // With RecordOptions::foxglove: messages written on the derived /foxglove topic, and
  // samples that could not be converted (malformed: sizes that disagree, NaN poses).
  uint64_t foxglove = 0, foxglove_failed = 0;
};

class Recording {
 public:
  // Opens the file and starts listening on `exec` (which the caller spins).
  // `warn` receives one line per problem (unknown type, split, ...).
  Recording(RecordOptions opts, Executor& exec, std::function<void(const std::string&)> warn,
            std::function<void(const std::string&)> info = {});
  ~Recording();  // detaches and closes; stop the executor first
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

  // Takes what is pending and writes the summary (the executor must be stopped).
  void close();
  std::vector<TopicStats> stats() const;
  uint64_t messages() const;
  uint64_t lost() const;
  std::vector<std::string> files() const;
  // Topics being recorded now (ROS names).
  std::vector<std::string> topics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

// Reads the CDR header stamp of a sample whose type starts with Header_ (0 if none).
int64_t header_stamp_ns(const std::string& dds_type, std::span<const uint8_t> cdr);

}  // namespace dockline::recorder
