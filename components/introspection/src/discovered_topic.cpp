#include "dockline/introspection/discovered_topic.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_typelib.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "dockline/introspection/type_object.hpp"

namespace dockline::introspection {

namespace {

using Steady = std::chrono::steady_clock;

dds_duration_t left_ns(Steady::time_point deadline) {
  auto d = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Steady::now()).count();
  return std::max<dds_duration_t>(0, d);
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

struct TypeInfoDeleter {
  void operator()(dds_typeinfo_t* t) const { dds_free_typeinfo(t); }
};
using TypeInfoPtr = std::unique_ptr<dds_typeinfo_t, TypeInfoDeleter>;

struct FoundWriter {
  bool seen = false;
  std::string type_name;
  TypeInfoPtr info;
};

// Reads (not takes) the publications discovery knows of: a writer of `topic`, one that
// announces type information when there is such a writer.
void scan_publications(dds_entity_t rd, const std::string& topic, FoundWriter& found) {
  constexpr int N = 64;
  void* buf[N] = {};
  dds_sample_info_t info[N];
  int n = dds_read(rd, buf, info, N, N);
  for (int i = 0; i < n && !found.info; ++i) {
    if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE) continue;
    auto* e = static_cast<dds_builtintopic_endpoint_t*>(buf[i]);
    if (!e->topic_name || topic != e->topic_name) continue;
    found.seen = true;
    found.type_name = e->type_name ? e->type_name : "";
    const dds_typeinfo_t* ti = nullptr;
    if (dds_builtintopic_get_endpoint_type_info(e, &ti) == DDS_RETCODE_OK && ti && ddsi_typeinfo_present(ti))
      found.info.reset(ddsi_typeinfo_dup(ti));  // the sample is a loan: keep our own copy
  }
  if (n > 0) dds_return_loan(rd, buf, n);
}

}  // namespace

DiscoveredReader::DiscoveredReader(dds_entity_t pp, const std::string& dds_topic, const dds_qos_t* qos,
                                   double timeout_s, const std::string& shown_name)
    : topic_(dds_topic), shown_(shown_name.empty() ? dds_topic : shown_name) {
  const auto budget = std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(timeout_s));
  auto deadline = Steady::now() + budget;
  auto fail = [&](const std::string& what) -> TypeError {
    return TypeError("topic " + shown_ + (type_name_.empty() ? "" : ", type " + type_name_) + ": " + what);
  };

  // 1. A writer and its type information, from the built-in publication topic.
  FoundWriter w;
  {
    dds_entity_t rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    if (rd < 0) throw fail(std::string("cannot read the built-in publication topic: ") + dds_strretcode(rd));
    dds_entity_t ws = dds_create_waitset(pp);
    dds_entity_t rc = dds_create_readcondition(rd, DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
    dds_waitset_attach(ws, rc, 0);
    while (true) {
      scan_publications(rd, topic_, w);
      if (w.info) break;
      dds_duration_t left = left_ns(deadline);
      if (left == 0) break;
      // A writer without type information may be followed by one with it: keep looking.
      dds_waitset_wait(ws, nullptr, 0, std::min<dds_duration_t>(left, DDS_MSECS(100)));
    }
    dds_delete(ws);
    dds_delete(rd);  // also deletes its read condition
  }
  type_name_ = w.type_name;
  if (!w.seen) throw fail("no writer seen within " + seconds(timeout_s));
  if (!w.info)
    throw fail("its writer announces no type information (DDS without XTypes type discovery, or types "
               "generated without it, e.g. idlc -t), so its samples cannot be decoded");

  // 2. The TypeObjects, through the TypeLookup service where this process lacks them; a
  // writer found late still gets the whole timeout for its type to arrive.
  deadline = Steady::now() + budget;
  const ddsi_typeid_t* root = ddsi_typeinfo_complete_typeid(w.info.get());
  if (!root || ddsi_typeid_is_none(root)) throw fail("its writer announces no complete type identifier (member names)");
  std::vector<dds_typeobj_t*> objects;
  std::string lookup_error;
  auto lookup = [&](const DDS_XTypes_TypeIdentifier& id) -> const DDS_XTypes_TypeObject* {
    dds_typeobj_t* obj = nullptr;
    // ddsi_typeid_t is a struct holding exactly one DDS_XTypes_TypeIdentifier.
    dds_return_t rc = dds_get_typeobj(pp, reinterpret_cast<const dds_typeid_t*>(&id), left_ns(deadline), &obj);
    if (rc != DDS_RETCODE_OK || !obj) {
      lookup_error = rc == DDS_RETCODE_TIMEOUT ? "its type object did not arrive within " + seconds(timeout_s)
                                               : std::string("fetching its type object failed: ") + dds_strretcode(rc);
      return nullptr;
    }
    objects.push_back(obj);
    return reinterpret_cast<const DDS_XTypes_TypeObject*>(obj);  // ddsi_typeobj_t holds one TypeObject
  };
  try {
    types_ = build_type(*reinterpret_cast<const DDS_XTypes_TypeIdentifier*>(root), lookup);
  } catch (const TypeError& e) {
    for (auto* o : objects) dds_free_typeobj(o);
    throw fail(std::string(e.what()) + (lookup_error.empty() ? "" : " (" + lookup_error + ")"));
  }
  for (auto* o : objects) dds_free_typeobj(o);
  if (auto why = unsupported_part(*types_->root)) throw fail("cannot decode " + *why);

  // 3. A reader. Cyclone builds the topic's sertype from the same type information, so the
  // reader matches the writer and delivers what it sent.
  dds_topic_descriptor_t* desc = nullptr;
  dds_return_t rc = dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, pp, w.info.get(), left_ns(deadline) + DDS_MSECS(100), &desc);
  if (rc != DDS_RETCODE_OK) throw fail(std::string("Cyclone cannot build a reader for this type: ") + dds_strretcode(rc));
  topic_entity_ = dds_create_topic(pp, desc, topic_.c_str(), nullptr, nullptr);
  dds_delete_topic_descriptor(desc);
  if (topic_entity_ < 0) throw fail(std::string("cannot create the topic: ") + dds_strretcode(topic_entity_));
  reader_ = dds_create_reader(pp, topic_entity_, qos, nullptr);
  if (reader_ < 0) {
    dds_delete(topic_entity_);
    throw fail(std::string("cannot create a reader: ") + dds_strretcode(reader_));
  }
  readcond_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  waitset_ = dds_create_waitset(pp);
  dds_waitset_attach(waitset_, readcond_, 0);
}

DiscoveredReader::~DiscoveredReader() {
  if (waitset_ > 0) dds_delete(waitset_);
  if (reader_ > 0) dds_delete(reader_);
  if (topic_entity_ > 0) dds_delete(topic_entity_);
}

std::vector<std::vector<std::uint8_t>> DiscoveredReader::take(double timeout_s) {
  std::vector<std::vector<std::uint8_t>> out;
  dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(std::max(0.0, timeout_s) * 1e9));
  while (true) {
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    int n = dds_takecdr(reader_, &sd, 1, &info, DDS_ANY_STATE);
    if (n <= 0) break;
    if (info.valid_data) {  // invalid ones only say a writer went away
      std::vector<std::uint8_t> bytes(ddsi_serdata_size(sd));
      ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
      out.push_back(std::move(bytes));
    }
    ddsi_serdata_unref(sd);
  }
  return out;
}

}  // namespace dockline::introspection
