#include "dockline/core/qos.hpp"

#include <sstream>

namespace dockline {

int32_t default_depth(QosProfile p) {
  switch (p) {
    case QosProfile::SensorData: return 5;
    case QosProfile::ReliableState: return 10;
    case QosProfile::Latched: return 1;
    case QosProfile::Command: return 100;
    case QosProfile::Bulk: return 2;
  }
  return 10;
}

bool is_reliable(QosProfile p) { return p != QosProfile::SensorData; }
bool is_transient_local(QosProfile p) { return p == QosProfile::Latched; }

QosPtr make_qos(const QosSpec& spec, bool ignore_local) {
  QosPtr q(dds_create_qos());
  int32_t depth = spec.depth > 0 ? spec.depth : default_depth(spec.profile);
  if (is_reliable(spec.profile)) {
    // A writer blocks at most this long when the reader's history is full; the
    // write then fails and is counted as dropped (never block a control loop forever).
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE,
                         (spec.profile == QosProfile::Bulk || spec.profile == QosProfile::Command) ? DDS_SECS(1) : DDS_MSECS(100));
  } else {
    dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(q.get(), is_transient_local(spec.profile) ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                 : DDS_DURABILITY_VOLATILE);
  if (spec.profile == QosProfile::Command) {
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    dds_qset_resource_limits(q.get(), depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
  }
  if (spec.deadline_s > 0) dds_qset_deadline(q.get(), static_cast<dds_duration_t>(spec.deadline_s * 1e9));
  if (ignore_local) dds_qset_ignorelocal(q.get(), DDS_IGNORELOCAL_PARTICIPANT);
  return q;
}

const char* profile_name(QosProfile p) {
  switch (p) {
    case QosProfile::SensorData: return "sensor_data";
    case QosProfile::ReliableState: return "reliable_state";
    case QosProfile::Latched: return "latched";
    case QosProfile::Command: return "command";
    case QosProfile::Bulk: return "bulk";
  }
  return "?";
}

bool parse_profile(const std::string& s, QosProfile* out) {
  for (auto p : {QosProfile::SensorData, QosProfile::ReliableState, QosProfile::Latched, QosProfile::Command,
                 QosProfile::Bulk}) {
    if (s == profile_name(p)) { *out = p; return true; }
  }
  return false;
}

std::string describe_qos(const dds_qos_t* q) {
  std::ostringstream o;
  dds_reliability_kind_t rk;
  dds_duration_t blk;
  if (dds_qget_reliability(q, &rk, &blk)) o << (rk == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort");
  dds_durability_kind_t dk;
  if (dds_qget_durability(q, &dk)) {
    static const char* names[] = {"volatile", "transient_local", "transient", "persistent"};
    o << " " << names[dk];
  }
  dds_history_kind_t hk;
  int32_t depth;
  if (dds_qget_history(q, &hk, &depth)) {
    if (hk == DDS_HISTORY_KEEP_ALL) o << " keep_all"; else o << " keep_last(" << depth << ")";
  }
  dds_duration_t dl;
  if (dds_qget_deadline(q, &dl) && dl != DDS_INFINITY) o << " deadline=" << static_cast<double>(dl) * 1e-9 << "s";
  return o.str();
}

}  // namespace dockline
