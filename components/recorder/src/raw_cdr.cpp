// Raw CDR over Cyclone 0.10.2. Reading: dds_takecdr hands out the reader's serdata,
// whose serialized form (to_ser_ref) is the received bytes with their encapsulation
// header. Writing: 0.10.2 has no public way to reach a topic's own sertype, but
// dds_writecdr accepts a serdata of any sertype and converts it into the writer's type
// from its serialized form (ddsi_serdata_ref_as_type: the default sertype parses and
// validates the bytes). So a minimal serdata that only exposes a byte range suffices.
#include "dockline/recorder/raw_cdr.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <cstring>

#include "dockline/core/error.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/runtime.hpp"

namespace dockline::recorder {

std::vector<uint8_t> serialize_sample(const dds_topic_descriptor_t* desc, const void* sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1 /* XCDR1, as Cyclone writes @final types */);
  dds_stream_write(&os, static_cast<const char*>(sample), desc->m_ops);
  // Like Cyclone's serdata: the payload padded to 4 bytes, the pad count in the
  // options field (big-endian), encapsulation CDR_LE.
  uint32_t n = os.m_index;
  uint32_t pad = (4 - (n % 4)) % 4;
  std::vector<uint8_t> out(4 + n + pad, 0);
  out[1] = 0x01;
  out[3] = static_cast<uint8_t>(pad);
  if (n) std::memcpy(out.data() + 4, os.m_buffer, n);
  dds_ostream_fini(&os);
  return out;
}

// ---- discovery ----------------------------------------------------------------

std::map<std::string, EndpointInfo> discovered_writers(Graph& g, const std::vector<std::string>& only) {
  g.refresh(0);
  std::map<std::string, EndpointInfo> out;
  for (auto& e : g.endpoints()) {
    if (!e.writer || !e.topic.starts_with("rt/")) continue;
    std::string ros = from_dds_topic(e.topic);
    if (!only.empty() && std::find(only.begin(), only.end(), ros) == only.end()) continue;
    auto [it, fresh] = out.try_emplace(std::move(ros), e);
    if (!fresh) {
      it->second.reliable = it->second.reliable && e.reliable;
      it->second.transient_local = it->second.transient_local && e.transient_local;
    }
  }
  return out;
}

PublicationWatch::PublicationWatch() {
  dds_entity_t pp = Runtime::get().participant();
  reader_ = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (reader_ < 0) throw Error(std::string("cannot read DCPSPublication: ") + dds_strretcode(reader_));
  cond_ = dds_create_readcondition(reader_, DDS_NOT_READ_SAMPLE_STATE);
  if (cond_ < 0) {
    dds_delete(reader_);
    throw Error("cannot create the DCPSPublication condition");
  }
}

PublicationWatch::~PublicationWatch() { dds_delete(reader_); }

void PublicationWatch::mark_read() {
  // The condition fires on unread samples; Graph re-reads everything itself.
  void* buf[64] = {};
  dds_sample_info_t si[64];
  int n = dds_read(reader_, buf, si, 64, 64);
  if (n > 0) dds_return_loan(reader_, buf, n);
}

// ---- reader -------------------------------------------------------------------

RawReader::RawReader(const std::string& ros_topic, const dds_topic_descriptor_t* desc, const dds_qos_t* qos) {
  auto& rt = Runtime::get();
  dds_entity_t topic = rt.topic(to_dds_topic(ros_topic), desc);
  reader_ = dds_create_reader(rt.participant(), topic, qos, nullptr);
  if (reader_ < 0) throw Error("cannot create reader for " + ros_topic + ": " + dds_strretcode(reader_));
  readcond_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  if (readcond_ < 0) {
    dds_delete(reader_);
    throw Error("cannot create read condition for " + ros_topic);
  }
}

RawReader::~RawReader() {
  if (reader_ > 0) dds_delete(reader_);  // deletes the read condition with it
}

int RawReader::take(const std::function<void(std::span<const uint8_t>, const dds_sample_info_t&)>& fn, uint32_t max) {
  constexpr uint32_t N = 32;
  max = std::min(max, N);
  ddsi_serdata* sd[N] = {};
  dds_sample_info_t info[N];
  dds_return_t n = dds_takecdr(reader_, sd, max, info, DDS_ANY_STATE);
  int valid = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    if (info[i].valid_data) {
      uint32_t size = ddsi_serdata_size(sd[i]);
      ddsrt_iovec_t iov;
      ddsi_serdata* ref = ddsi_serdata_to_ser_ref(sd[i], 0, size, &iov);
      fn(std::span<const uint8_t>(static_cast<const uint8_t*>(iov.iov_base), iov.iov_len), info[i]);
      ddsi_serdata_to_ser_unref(ref, &iov);
      ++valid;
    }
    ddsi_serdata_unref(sd[i]);
  }
  return valid;
}

LossCounts RawReader::loss() const {
  LossCounts c;
  dds_sample_lost_status_t l{};
  if (dds_get_sample_lost_status(reader_, &l) == 0) c.lost = l.total_count;
  dds_sample_rejected_status_t r{};
  if (dds_get_sample_rejected_status(reader_, &r) == 0) c.rejected = r.total_count;
  return c;
}

uint32_t RawReader::matched_writers() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
  return st.current_count;
}

// ---- writer -------------------------------------------------------------------

namespace {

// A serdata that is just bytes: borrowed (dds_writecdr converts it into the topic's own
// type before it returns) or owned (it stays in the writer's history as it is).
struct ByteSerdata {
  ddsi_serdata c;  // first: Cyclone sees only this part
  const uint8_t* data = nullptr;
  uint32_t size = 0;
  std::vector<uint8_t> owned;
};

ByteSerdata* new_serdata(const ddsi_sertype* t, ddsi_serdata_kind kind) {
  auto* d = new ByteSerdata;
  ddsi_serdata_init(&d->c, t, kind);
  d->c.hash = t ? t->serdata_basehash : 0;  // keyless: every sample is the one instance
  return d;
}

uint32_t bs_size(const ddsi_serdata* d) { return reinterpret_cast<const ByteSerdata*>(d)->size; }
void bs_free(ddsi_serdata* d) { delete reinterpret_cast<ByteSerdata*>(d); }
bool bs_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }  // keyless types
void bs_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, reinterpret_cast<const ByteSerdata*>(d)->data + off, sz);
}
ddsi_serdata* bs_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<uint8_t*>(reinterpret_cast<const ByteSerdata*>(d)->data + off);
  ref->iov_len = static_cast<decltype(ref->iov_len)>(sz);
  return ddsi_serdata_ref(d);
}
void bs_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }
size_t bs_print(const ddsi_sertype*, const ddsi_serdata*, char* buf, size_t size) {
  if (size) buf[0] = 0;
  return 0;
}
void bs_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof *buf); }
// The writer's instance map keeps an untyped key-only copy of a sample: for a keyless
// type, an empty one.
ddsi_serdata* bs_to_untyped(const ddsi_serdata* d) {
  auto* k = new_serdata(d->type, SDK_KEY);
  k->c.type = nullptr;
  k->c.hash = d->hash;
  return &k->c;
}
// Samples of a type dockline does not know cannot be read into a struct, nor received by
// this process (it only writes them): Cyclone drops what from_ser refuses.
ddsi_serdata* bs_from_ser(const ddsi_sertype*, ddsi_serdata_kind, const nn_rdata*, size_t) { return nullptr; }
ddsi_serdata* bs_from_ser_iov(const ddsi_sertype* t, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
  auto* d = new_serdata(t, kind);
  d->owned.reserve(size);
  for (ddsrt_msg_iovlen_t i = 0; i < niov; ++i) {
    const auto* b = static_cast<const uint8_t*>(iov[i].iov_base);
    d->owned.insert(d->owned.end(), b, b + iov[i].iov_len);
  }
  d->data = d->owned.data();
  d->size = static_cast<uint32_t>(d->owned.size());
  return &d->c;
}
ddsi_serdata* bs_from_keyhash(const ddsi_sertype* t, const ddsi_keyhash*) { return &new_serdata(t, SDK_KEY)->c; }
bool bs_to_sample(const ddsi_serdata*, void*, void**, void*) { return false; }
bool bs_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) { return false; }

ddsi_serdata_ops make_serdata_ops() {
  ddsi_serdata_ops o{};
  o.eqkey = bs_eqkey;
  o.get_size = bs_size;
  o.from_ser = bs_from_ser;
  o.from_ser_iov = bs_from_ser_iov;
  o.from_keyhash = bs_from_keyhash;
  o.to_ser = bs_to_ser;
  o.to_ser_ref = bs_to_ser_ref;
  o.to_ser_unref = bs_to_ser_unref;
  o.to_sample = bs_to_sample;
  o.to_untyped = bs_to_untyped;
  o.untyped_to_sample = bs_untyped_to_sample;
  o.free = bs_free;
  o.print = bs_print;
  o.get_keyhash = bs_keyhash;
  return o;
}
const ddsi_serdata_ops kSerdataOps = make_serdata_ops();

// The label of borrowed bytes, never registered with a domain.
void st_free(ddsi_sertype*) {}
void st_zero(const ddsi_sertype*, void*, size_t) {}
void st_realloc(void**, const ddsi_sertype*, void*, size_t, size_t) {}
void st_free_samples(const ddsi_sertype*, void**, size_t, dds_free_op_t) {}
bool st_equal(const ddsi_sertype*, const ddsi_sertype*) { return false; }
uint32_t st_hash(const ddsi_sertype*) { return 0; }

ddsi_sertype_ops make_sertype_ops() {
  ddsi_sertype_ops o{};
  o.version = ddsi_sertype_v0;  // makes dds_writecdr convert our serdata (ref_as_type)
  o.free = st_free;
  o.zero_samples = st_zero;
  o.realloc_samples = st_realloc;
  o.free_samples = st_free_samples;
  o.equal = st_equal;
  o.hash = st_hash;
  return o;
}
const ddsi_sertype_ops kSertypeOps = make_sertype_ops();

// The topic type of a type dockline does not know (a ROS 2 type from a bag): registered,
// so its writer keeps our owned serdata as it is. Equal to another by name; freed by
// Cyclone with the last topic that uses it. No type information: readers match it by name.
void opaque_free(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete t;
}
bool opaque_equal(const ddsi_sertype* a, const ddsi_sertype* b) { return std::strcmp(a->type_name, b->type_name) == 0; }
uint32_t opaque_hash(const ddsi_sertype* t) {
  uint32_t h = 2166136261u;  // FNV-1a of the name
  for (const char* c = t->type_name; *c; ++c) h = (h ^ static_cast<uint8_t>(*c)) * 16777619u;
  return h;
}

ddsi_sertype_ops make_opaque_ops() {
  ddsi_sertype_ops o = make_sertype_ops();
  o.free = opaque_free;
  o.equal = opaque_equal;
  o.hash = opaque_hash;
  return o;
}
const ddsi_sertype_ops kOpaqueOps = make_opaque_ops();

}  // namespace

// Never registered with a domain: it only labels our serdata.
struct RawWriter::RawType {
  ddsi_sertype st{};
};

RawWriter::RawWriter(const std::string& ros_topic, const dds_topic_descriptor_t* desc, const QosSpec& qos) {
  auto& rt = Runtime::get();
  dds_entity_t topic = rt.topic(to_dds_topic(ros_topic), desc);
  auto q = make_qos(qos);
  writer_ = dds_create_writer(rt.participant(), topic, q.get(), nullptr);
  if (writer_ < 0) throw Error("cannot create writer for " + ros_topic + ": " + dds_strretcode(writer_));
  type_ = new RawType;
  ddsi_sertype_init(&type_->st, desc->m_typename, &kSertypeOps, &kSerdataOps, true);
  label_ = &type_->st;
}

RawWriter::RawWriter(const std::string& ros_topic, const std::string& dds_type, const QosSpec& qos) {
  auto& rt = Runtime::get();
  auto* st = new ddsi_sertype{};
  ddsi_sertype_init(st, dds_type.c_str(), &kOpaqueOps, &kSerdataOps, true);
  ddsi_sertype* actual = st;
  topic_ = dds_create_topic_sertype(rt.participant(), to_dds_topic(ros_topic).c_str(), &actual, nullptr, nullptr, nullptr);
  if (topic_ < 0) {
    opaque_free(st);  // not taken
    throw Error("cannot create topic " + ros_topic + " of type " + dds_type + ": " + dds_strretcode(topic_));
  }
  auto q = make_qos(qos);
  writer_ = dds_create_writer(rt.participant(), topic_, q.get(), nullptr);
  if (writer_ < 0) {
    dds_delete(topic_);
    throw Error("cannot create writer for " + ros_topic + ": " + dds_strretcode(writer_));
  }
  label_ = actual;
  owns_bytes_ = true;
}

RawWriter::~RawWriter() {
  if (writer_ > 0) dds_delete(writer_);
  if (topic_ > 0) dds_delete(topic_);
  if (type_) {
    ddsi_sertype_fini(&type_->st);
    delete type_;
  }
}

bool RawWriter::write(std::span<const uint8_t> cdr) {
  if (cdr.size() < 4) return false;
  auto* d = new_serdata(label_, SDK_DATA);
  if (owns_bytes_) {
    // The writer keeps this serdata (its history): it must own its bytes.
    d->owned.assign(cdr.begin(), cdr.end());
    d->data = d->owned.data();
  } else {
    // dds_writecdr consumes our reference; the conversion copies the bytes before it returns.
    d->data = cdr.data();
  }
  d->size = static_cast<uint32_t>(cdr.size());
  return dds_writecdr(writer_, &d->c) == DDS_RETCODE_OK;
}

uint32_t RawWriter::matched_readers() const {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

bool RawWriter::wait_for_readers(uint32_t n, double timeout_s) const {
  dds_entity_t ws = dds_create_waitset(Runtime::get().participant());
  dds_set_status_mask(writer_, DDS_PUBLICATION_MATCHED_STATUS);
  dds_waitset_attach(ws, writer_, 0);
  int64_t deadline = dds_time() + static_cast<int64_t>(timeout_s * 1e9);
  bool ok = false;
  while (!(ok = matched_readers() >= n)) {
    int64_t left = deadline - dds_time();
    if (left <= 0) break;
    dds_waitset_wait(ws, nullptr, 0, std::min<int64_t>(left, DDS_MSECS(100)));
  }
  dds_delete(ws);
  return ok;
}

}  // namespace dockline::recorder
