#pragma once
// Named QoS profiles. Every topic declares one; components never build QoS by hand.
#include <dds/dds.h>
#include <cstdint>
#include <memory>
#include <string>

namespace dockline {

enum class QosProfile {
  SensorData,     // best effort, volatile, keep last `depth` (default 5): high-rate sensor streams
  ReliableState,  // reliable, volatile, keep last `depth` (default 10): state and detections
  Latched,        // reliable, transient-local, keep last `depth` (default 1): late joiners get the last value
  Command,        // reliable, volatile, keep all up to `depth` (default 100): commands must not be lost
  Bulk,           // reliable, volatile, keep last `depth` (default 2): large samples (camera frames, sonar)
};

struct QosSpec {
  QosProfile profile = QosProfile::ReliableState;
  int32_t depth = 0;                // 0: the profile's default
  double deadline_s = 0;            // 0: none
  bool operator==(const QosSpec&) const = default;
};

struct QosDeleter { void operator()(dds_qos_t* q) const { dds_delete_qos(q); } };
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

int32_t default_depth(QosProfile p);
bool is_reliable(QosProfile p);
bool is_transient_local(QosProfile p);
// A reader/writer QoS for the profile. `ignore_local` keeps DDS from delivering
// this process's own samples (those go intra-process instead).
QosPtr make_qos(const QosSpec& spec, bool ignore_local = true);
const char* profile_name(QosProfile p);
// Parses "sensor_data", "reliable_state", "latched", "command", "bulk".
bool parse_profile(const std::string& s, QosProfile* out);
// One-line description of a QoS object (for `topic list -v` and `topic info`).
std::string describe_qos(const dds_qos_t* q);

}  // namespace dockline
