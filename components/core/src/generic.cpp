#include "dockline/core/graph.hpp"

#include <algorithm>
#include <cstring>
#include <thread>

#include "dockline/core/error.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/runtime.hpp"

namespace dockline {

namespace {
std::string prop(const dds_qos_t* q, const char* name) {
  char* v = nullptr;
  if (q && dds_qget_prop(q, name, &v) && v) {
    std::string s(v);
    dds_free(v);
    return s;
  }
  return "";
}
bool same_guid(const dds_guid_t& a, const dds_guid_t& b) { return std::memcmp(a.v, b.v, sizeof a.v) == 0; }
}  // namespace

Graph::Graph() {
  dds_entity_t pp = Runtime::get().participant();
  pp_reader_ = dds_check(dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr), "participant reader");
  pub_reader_ = dds_check(dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr), "publication reader");
  sub_reader_ = dds_check(dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr), "subscription reader");
}

Graph::~Graph() {
  dds_delete(pp_reader_);
  dds_delete(pub_reader_);
  dds_delete(sub_reader_);
}

void Graph::take() {
  // Read (not take) so the built-in readers keep the full current picture.
  participants_.clear();
  endpoints_.clear();
  constexpr int N = 256;
  void* buf[N];
  dds_sample_info_t info[N];
  std::fill(buf, buf + N, nullptr);
  int n = dds_read(pp_reader_, buf, info, N, N);
  for (int i = 0; i < n; ++i) {
    if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE) continue;
    auto* p = static_cast<dds_builtintopic_participant_t*>(buf[i]);
    ParticipantInfo pi{p->key, prop(p->qos, "__Hostname"), prop(p->qos, "__ProcessName"), 0};
    auto pid = prop(p->qos, "__Pid");
    pi.pid = pid.empty() ? 0 : std::atoi(pid.c_str());
    participants_.push_back(pi);
  }
  if (n > 0) dds_return_loan(pp_reader_, buf, n);
  for (dds_entity_t rd : {pub_reader_, sub_reader_}) {
    std::fill(buf, buf + N, nullptr);
    n = dds_read(rd, buf, info, N, N);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE) continue;
      auto* e = static_cast<dds_builtintopic_endpoint_t*>(buf[i]);
      EndpointInfo ei;
      ei.topic = e->topic_name ? e->topic_name : "";
      ei.type = e->type_name ? e->type_name : "";
      ei.writer = rd == pub_reader_;
      ei.qos = e->qos ? describe_qos(e->qos) : "";
      dds_reliability_kind_t rk;
      dds_duration_t blk;
      ei.reliable = e->qos && dds_qget_reliability(e->qos, &rk, &blk) && rk == DDS_RELIABILITY_RELIABLE;
      dds_durability_kind_t dk;
      ei.transient_local = e->qos && dds_qget_durability(e->qos, &dk) && dk != DDS_DURABILITY_VOLATILE;
      ei.participant.key = e->participant_key;
      for (auto& p : participants_)
        if (same_guid(p.key, e->participant_key)) ei.participant = p;
      endpoints_.push_back(std::move(ei));
    }
    if (n > 0) dds_return_loan(rd, buf, n);
  }
}

void Graph::refresh(double settle_s) {
  if (settle_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(settle_s));
  take();
}

std::vector<EndpointInfo> Graph::writers_of(const std::string& topic) const {
  std::string dds = to_dds_topic(ros_topic_name(topic));
  std::vector<EndpointInfo> out;
  for (auto& e : endpoints_)
    if (e.writer && e.topic == dds) out.push_back(e);
  return out;
}

std::optional<EndpointInfo> Graph::wait_for_writer(const std::string& topic, double timeout_s) {
  auto deadline = Clock::steady_ns() + static_cast<int64_t>(timeout_s * 1e9);
  dds_entity_t ws = dds_create_waitset(Runtime::get().participant());
  dds_entity_t rc = dds_create_readcondition(pub_reader_, DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
  dds_waitset_attach(ws, rc, 0);
  std::optional<EndpointInfo> found;
  while (true) {
    take();
    auto w = writers_of(topic);
    if (!w.empty()) { found = w.front(); break; }
    int64_t left = deadline - Clock::steady_ns();
    if (left <= 0) break;
    // Woken by any discovery change; re-check at least every 100 ms.
    dds_waitset_wait(ws, nullptr, 0, std::min<int64_t>(left, DDS_MSECS(100)));
  }
  dds_delete(rc);
  dds_delete(ws);
  return found;
}

QosSpec reader_qos_for(const EndpointInfo& w) {
  if (w.transient_local) return {QosProfile::Latched, 1};
  // Deep enough that a tool printing slowly does not lose a burst.
  if (w.reliable) return {QosProfile::ReliableState, 1000};
  return {QosProfile::SensorData, 10};
}

}  // namespace dockline
