#pragma once
// Serialized samples over Cyclone DDS, without deserialising: a reader that hands out
// the CDR bytes as received (dds_takecdr) and a writer that sends given CDR bytes
// (dds_writecdr). "CDR bytes" always include the 4-byte encapsulation header, exactly
// what MCAP's `cdr` message encoding and ROS 2 bags store.
#include <dds/dds.h>

#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "dockline/core/graph.hpp"
#include "dockline/core/qos.hpp"

namespace dockline::recorder {

// Serialises an idlc C sample with Cyclone's own CDR stream writer (XCDR1, native
// little-endian, as dds_write would put it on the wire for dockline's @final types).
std::vector<uint8_t> serialize_sample(const dds_topic_descriptor_t* desc, const void* sample);

// Samples DDS knows it did not deliver to a reader.
struct LossCounts {
  uint64_t lost = 0;      // DDS_SAMPLE_LOST_STATUS: never received (best-effort gaps, writers giving up)
  uint64_t rejected = 0;  // DDS_SAMPLE_REJECTED_STATUS: refused for resource limits
};

class RawReader {
 public:
  // `ros_topic` like "/vehicle/camera/image"; the QoS as built by make_qos().
  RawReader(const std::string& ros_topic, const dds_topic_descriptor_t* desc, const dds_qos_t* qos);
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  dds_entity_t reader() const { return reader_; }
  dds_entity_t read_condition() const { return readcond_; }
  // Takes up to `max` samples; `fn` gets each valid sample's bytes (valid during the call).
  // Returns the number of valid samples.
  int take(const std::function<void(std::span<const uint8_t>, const dds_sample_info_t&)>& fn, uint32_t max = 32);
  // Totals since creation.
  LossCounts loss() const;
  uint32_t matched_writers() const;

 private:
  dds_entity_t reader_ = 0, readcond_ = 0;
};

// Writers of DDS topics (rt/...) that discovery knows now, by ROS topic name (only those
// in `only`, unless it is empty), each topic's as the one writer that a reader matching all
// of them has to match: reliable only if all are, transient-local only if all are (a
// transient-local reader does not match a volatile writer); type and QoS text of the
// first. Refreshes `g`.
std::map<std::string, EndpointInfo> discovered_writers(Graph& g, const std::vector<std::string>& only = {});

// Wakes an executor when discovery learns of a writer: attach condition(), call
// mark_read() in the callback, then look at discovered_writers().
class PublicationWatch {
 public:
  PublicationWatch();
  ~PublicationWatch();
  PublicationWatch(const PublicationWatch&) = delete;
  PublicationWatch& operator=(const PublicationWatch&) = delete;
  dds_entity_t condition() const { return cond_; }
  void mark_read();

 private:
  dds_entity_t reader_ = 0, cond_ = 0;
};

class RawWriter {
 public:
  RawWriter(const std::string& ros_topic, const dds_topic_descriptor_t* desc, const QosSpec& qos);
  // A topic whose type dockline does not know (a ROS 2 type from a bag): the samples go out
  // as the bytes given, under the DDS type name `dds_type` ("std_msgs::msg::dds_::String_"),
  // unchecked and without XTypes type information, so readers match the writer by that
  // name (as ROS 2's rmw_cyclonedds readers do).
  RawWriter(const std::string& ros_topic, const std::string& dds_type, const QosSpec& qos);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  // Sends one serialized sample (with its encapsulation header); false if DDS refused
  // it or a reliable write timed out.
  bool write(std::span<const uint8_t> cdr);
  dds_entity_t writer() const { return writer_; }
  uint32_t matched_readers() const;
  bool wait_for_readers(uint32_t n, double timeout_s) const;

 private:
  dds_entity_t writer_ = 0, topic_ = 0;  // topic_: only for a type dockline does not know
  struct RawType;
  RawType* type_ = nullptr;
  const ddsi_sertype* label_ = nullptr;  // the type our serdata carry
  bool owns_bytes_ = false;
};

}  // namespace dockline::recorder
