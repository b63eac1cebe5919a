#include "dockline/recorder/recorder.hpp"

#include <algorithm>
#include <cstring>
#include <deque>
#include <map>
#include <set>

#include "dockline/core/error.hpp"
#include "dockline/core/graph.hpp"
#include "dockline/core/names.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/foxglove/convert.hpp"
#include "dockline/recorder/raw_cdr.hpp"
#include "dockline/reflect.hpp"

namespace dockline::recorder {

int64_t header_stamp_ns(const std::string& dds_type, std::span<const uint8_t> cdr) {
  const auto* t = reflect::find_type(dds_type);
  if (!t || t->fields.empty() || t->fields[0].kind != reflect::Kind::Struct || !t->fields[0].struct_type ||
      std::strcmp(t->fields[0].struct_type->dds_name, "dockline_msgs::msg::dds_::Header_") != 0 || cdr.size() < 12)
    return 0;
  // XCDR1 little-endian: the int64 stamp is the first member at payload offset 0.
  if (cdr[1] != 0x01) return 0;
  int64_t v;
  std::memcpy(&v, cdr.data() + 4, 8);
  return v;
}

namespace {

std::string split_name(const std::string& path, int index) {
  std::string stem = path, ext;
  if (auto dot = path.rfind('.'); dot != std::string::npos && path.find('/', dot) == std::string::npos) {
    stem = path.substr(0, dot);
    ext = path.substr(dot);
  }
  return stem + "_" + std::to_string(index) + ext;
}

// The writer's QoS as a profile and depth, so `play` republishes with the same QoS.
std::pair<QosSpec, std::string> recorded_qos(const EndpointInfo& w) {
  QosSpec s;
  int depth = 0;
  auto k = w.qos.find("keep_last(");
  if (k != std::string::npos) depth = std::atoi(w.qos.c_str() + k + 10);
  bool keep_all = w.qos.find("keep_all") != std::string::npos;
  if (w.transient_local) s.profile = QosProfile::Latched;
  else if (!w.reliable) s.profile = QosProfile::SensorData;
  else if (keep_all) s.profile = QosProfile::Command;
  else s.profile = QosProfile::ReliableState;
  s.depth = depth;
  return {s, w.qos};
}

}  // namespace

struct Recording::Impl {
  struct Topic;

  // Samples published in this process reach us here (the intra-process bus).
  struct LocalTap : IntraEndpoint {
    Impl* impl;
    Topic* topic;
    std::mutex m;
    std::deque<std::pair<int64_t, std::shared_ptr<const void>>> q;
    std::size_t max = 16;
    uint64_t dropped = 0;
    void deliver_local(const std::shared_ptr<const void>& s, int64_t /*tag*/) override {
      {
        std::lock_guard lk(m);
        if (q.size() >= max) {
          q.pop_front();
          ++dropped;
        }
        q.emplace_back(dds_time(), s);
      }
      dds_set_guardcondition(impl->local_guard, true);
    }
    bool reliable() const override { return false; }  // hear best-effort publishers too
    bool wants_latched() const override { return true; }
  };

  struct Topic : Waitable {
    Impl* impl = nullptr;
    std::string name;  // ROS name
    const reflect::TypeInfo* type = nullptr;
    std::map<std::string, std::string> metadata;
    std::unique_ptr<RawReader> reader;
    std::shared_ptr<IntraTopic> intra;
    std::unique_ptr<LocalTap> tap;
    uint16_t channel = 0;
    uint32_t seq = 0;
    std::unique_ptr<foxglove::Converter> fox;  // with RecordOptions::foxglove, for types that have one
    uint16_t fox_channel = 0;
    uint32_t fox_seq = 0;
    std::vector<uint8_t> fox_buf;
    TopicStats stats;
    uint64_t write_failures = 0;
    void execute() override { impl->drain(*this); }
  };

  struct Discovery : Waitable {
    Impl* impl;
    void execute() override { impl->discover(); }
  };
  struct LocalWake : Waitable {
    Impl* impl;
    void execute() override {
      bool b;
      dds_take_guardcondition(impl->local_guard, &b);
      for (auto& t : impl->topics) impl->drain_local(*t);
    }
  };

  RecordOptions opts;
  Executor& exec;
  std::function<void(const std::string&)> warn, info;
  mutable std::mutex m;  // stats and topic list (read by other threads)
  std::unique_ptr<mcap::Writer> writer;
  int file_index = 0;
  std::vector<std::string> files;
  std::map<std::string, uint16_t> schema_ids;  // type name -> id in the current file
  std::vector<std::unique_ptr<Topic>> topics;
  std::set<std::string> warned;
  Graph graph;
  PublicationWatch watch;
  dds_entity_t local_guard = 0;
  Discovery discovery;
  LocalWake local_wake;
  bool closed = false;

  Impl(RecordOptions o, Executor& e, std::function<void(const std::string&)> w, std::function<void(const std::string&)> i)
      : opts(std::move(o)), exec(e), warn(std::move(w)), info(std::move(i)) {
    discovery.impl = this;
    local_wake.impl = this;
    open_file();
    local_guard = dds_check(dds_create_guardcondition(Runtime::get().participant()), "recorder guard");
    exec.attach(watch.condition(), &discovery);
    exec.attach(local_guard, &local_wake);
  }

  ~Impl() {
    exec.detach(watch.condition());
    exec.detach(local_guard);
    for (auto& t : topics) detach(*t);
    dds_delete(local_guard);
  }

  void detach(Topic& t) {
    if (t.tap && t.intra) t.intra->remove(t.tap.get());
    t.intra.reset();
    if (t.reader) exec.detach(t.reader->read_condition());
  }

  void open_file() {
    std::string path = opts.split_bytes ? split_name(opts.path, file_index) : opts.path;
    mcap::WriterOptions wo;
    wo.compression = opts.compression;
    wo.chunk_size = opts.chunk_size;
    writer = std::make_unique<mcap::Writer>(path, wo);
    files.push_back(path);
    schema_ids.clear();
    // A new split file declares every channel again, with the same ids.
    for (auto& t : topics) add_channels(*t);
  }

  uint16_t schema_id(const std::string& name, const std::string& idl) {
    auto it = schema_ids.find(name);
    return it != schema_ids.end() ? it->second : (schema_ids[name] = writer->add_schema(name, "omgidl", idl));
  }

  void add_channels(Topic& t) {
    t.channel = writer->add_channel(schema_id(t.type->dds_name, t.type->idl_schema), t.name, "cdr", t.metadata);
    if (t.fox) {
      const auto& c = t.fox->channel();
      t.fox_channel = writer->add_channel(schema_id(c.schema_name, *c.schema_idl), c.topic, "cdr", {{"source_topic", t.name}});
    }
  }

  void discover() {
    watch.mark_read();
    for (auto& [ros, w] : discovered_writers(graph, opts.topics)) {
      bool known = false;
      for (auto& t : topics) known |= t->name == ros;
      if (known) continue;
      const auto* type = reflect::find_type(w.type);
      if (!type) {
        if (warned.insert(ros).second)
          warn(ros + " has type " + w.type + ", which this dockline does not know: not recorded");
        continue;
      }
      add_topic(ros, type, w);
    }
  }

  void add_topic(const std::string& ros, const reflect::TypeInfo* type, const EndpointInfo& w) {
    auto t = std::make_unique<Topic>();
    t->impl = this;
    t->name = ros;
    t->type = type;
    t->stats.topic = ros;
    t->stats.type = type->dds_name;
    if (opts.foxglove) t->fox = foxglove::Converter::make(ros, *type);
    auto [spec, desc] = recorded_qos(w);
    t->metadata = {{"qos", desc},
                   {"qos_profile", profile_name(spec.profile)},
                   {"qos_depth", std::to_string(spec.depth)},
                   {"dds_topic", to_dds_topic(ros)},
                   {"dds_type", type->dds_name},
                   {"ros_type", type->ros_name}};
    auto q = make_qos(reader_qos_for(w));
    // KEEP_ALL: an unrecorded sample is never overwritten in our history; a slow
    // recorder pushes back on reliable writers instead of losing silently.
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    dds_qset_resource_limits(q.get(), DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    try {
      t->reader = std::make_unique<RawReader>(ros, type->desc, q.get());
      if (opts.include_local) {
        t->intra = Runtime::get().bus().topic(to_dds_topic(ros), type->desc);
        t->tap = std::make_unique<LocalTap>();
        t->tap->impl = this;
        t->tap->topic = t.get();
      }
    } catch (const std::exception& e) {
      warn(ros + ": not recorded: " + e.what());
      return;
    }
    {
      std::lock_guard lk(m);
      add_channels(*t);
      topics.push_back(std::move(t));
    }
    Topic& ref = *topics.back();
    exec.attach(ref.reader->read_condition(), &ref);
    if (ref.tap) ref.intra->add(ref.tap.get());
    if (info) info("recording " + ros + " [" + type->dds_name + "] qos: " + desc);
    if (info && ref.fox) info("recording " + ref.fox->channel().topic + " [" + ref.fox->channel().schema_name + "] from " + ros);
  }

  // `sample`: the C struct when the sample was published in this process (else the
  // Foxglove conversion reads the bytes).
  void record(Topic& t, int64_t log_ns, int64_t pub_ns, std::span<const uint8_t> cdr, const void* sample = nullptr) {
    int64_t stamp = header_stamp_ns(t.type->dds_name, cdr);
    uint64_t publish = static_cast<uint64_t>(stamp > 0 ? stamp : (pub_ns > 0 ? pub_ns : log_ns));
    try {
      writer->write(t.channel, t.seq++, static_cast<uint64_t>(log_ns), publish, cdr);
    } catch (const std::exception& e) {
      std::lock_guard lk(m);
      if (t.write_failures++ == 0) warn(t.name + ": " + e.what());
      return;
    }
    if (t.fox) {
      std::string why;
      bool ok = sample ? t.fox->convert(sample, t.fox_buf, why) : t.fox->convert_cdr(cdr, t.fox_buf, why);
      if (ok) {
        try {
          writer->write(t.fox_channel, t.fox_seq++, static_cast<uint64_t>(log_ns), publish, t.fox_buf);
        } catch (const std::exception& e) {
          why = e.what();
          ok = false;
        }
      }
      std::lock_guard lk(m);
      if (ok) ++t.stats.foxglove;
      // A sample without a Foxglove form (an invalid dock estimate: `why` empty) is not a failure.
      else if (!why.empty() && t.stats.foxglove_failed++ == 0) warn(t.fox->channel().topic + ": not written: " + why);
    }
    {
      std::lock_guard lk(m);
      t.stats.messages++;
      t.stats.bytes += cdr.size();
    }
    if (opts.split_bytes && writer->bytes_written() >= opts.split_bytes) {
      std::lock_guard lk(m);
      writer->close();
      ++file_index;
      open_file();
      if (info) info("split: now writing " + files.back());
    }
  }

  void drain(Topic& t) {
    while (t.reader->take([&](std::span<const uint8_t> cdr, const dds_sample_info_t& si) {
      record(t, dds_time(), si.source_timestamp, cdr);
    }) > 0) {
    }
  }

  void drain_local(Topic& t) {
    if (!t.tap) return;
    while (true) {
      std::pair<int64_t, std::shared_ptr<const void>> s;
      {
        std::lock_guard lk(t.tap->m);
        if (t.tap->q.empty()) break;
        s = std::move(t.tap->q.front());
        t.tap->q.pop_front();
      }
      auto bytes = serialize_sample(t.type->desc, s.second.get());
      record(t, s.first, s.first, bytes, s.second.get());
    }
  }

  uint64_t topic_lost(const Topic& t) const {
    auto l = t.reader ? t.reader->loss() : LossCounts{};
    uint64_t local = 0;
    if (t.tap) {
      std::lock_guard lk(t.tap->m);
      local = t.tap->dropped;
    }
    return l.lost + l.rejected + local + t.write_failures;
  }
};

Recording::Recording(RecordOptions opts, Executor& exec, std::function<void(const std::string&)> warn,
                     std::function<void(const std::string&)> info)
    : p_(std::make_unique<Impl>(std::move(opts), exec, std::move(warn), std::move(info))) {
  // Topics whose writers were discovered before we started listening.
  p_->discover();
}

Recording::~Recording() {
  try {
    close();
  } catch (const std::exception& e) {
    p_->warn(e.what());
  }
}

void Recording::close() {
  auto& p = *p_;
  if (p.closed) return;
  p.closed = true;
  for (auto& t : p.topics) p.detach(*t);
  // What arrived while stopping still goes into the file.
  for (auto& t : p.topics) {
    p.drain(*t);
    p.drain_local(*t);
  }
  std::lock_guard lk(p.m);
  p.writer->close();
}

std::vector<TopicStats> Recording::stats() const {
  std::lock_guard lk(p_->m);
  std::vector<TopicStats> out;
  for (auto& t : p_->topics) {
    auto s = t->stats;
    s.lost = p_->topic_lost(*t);
    out.push_back(s);
  }
  return out;
}

uint64_t Recording::messages() const {
  uint64_t n = 0;
  for (auto& s : stats()) n += s.messages;
  return n;
}

uint64_t Recording::lost() const {
  uint64_t n = 0;
  for (auto& s : stats()) n += s.lost;
  return n;
}

std::vector<std::string> Recording::files() const {
  std::lock_guard lk(p_->m);
  return p_->files;
}

std::vector<std::string> Recording::topics() const {
  std::lock_guard lk(p_->m);
  std::vector<std::string> out;
  for (auto& t : p_->topics) out.push_back(t->name);
  return out;
}

}  // namespace dockline::recorder
