// mcap::Bag: a recording over one or several MCAP files (see mcap.hpp).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <tuple>

#include "dockline/base/yaml_file.hpp"
#include "dockline/recorder/mcap.hpp"

namespace dockline::recorder::mcap {

namespace fs = std::filesystem;

namespace {

// The files of a rosbag2 bag, from its metadata.yaml.
std::vector<std::string> rosbag2_files(const fs::path& yaml) {
  YAML::Node doc = load_yaml_file(yaml.string(), "rosbag2 metadata file");
  YAML::Node info = doc["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) throw Error(yaml.string() + ": no rosbag2_bagfile_information: not a rosbag2 metadata.yaml");
  if (info["storage_identifier"] && info["storage_identifier"].as<std::string>("") != "mcap")
    throw Error(yaml.string() + ": storage '" + info["storage_identifier"].as<std::string>("") +
                "' (only mcap bags are read; sqlite3 bags are not)");
  YAML::Node rel = info["relative_file_paths"];
  if (!rel || !rel.IsSequence() || rel.size() == 0) throw Error(yaml.string() + ": relative_file_paths lists no files");
  std::vector<std::string> out;
  for (const auto& f : rel) {
    if (!f.IsScalar()) throw Error(yaml.string() + ": relative_file_paths: every entry must be a file name");
    fs::path p = yaml.parent_path() / f.as<std::string>();
    if (!fs::is_regular_file(p)) throw Error(yaml.string() + ": lists " + f.as<std::string>() + ", which is not a file in " + yaml.parent_path().string());
    out.push_back(p.string());
  }
  return out;
}

// NAME_0.mcap, NAME_1.mcap, ... of a directory, in index order (one NAME only).
std::vector<std::string> split_files(const fs::path& dir) {
  static const std::regex re(R"((.*)_([0-9]+)\.mcap)");
  std::vector<std::tuple<std::string, long, std::string>> found;
  std::vector<std::string> plain;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".mcap") continue;
    std::smatch m;
    std::string name = e.path().filename().string();
    if (std::regex_match(name, m, re)) found.emplace_back(m[1].str(), std::stol(m[2].str()), e.path().string());
    else plain.push_back(name);
  }
  if (found.empty()) {
    throw Error(dir.string() + ": no metadata.yaml and no split files (NAME_0.mcap, NAME_1.mcap, ...)" +
                (plain.empty() ? std::string() : "; open one of its files instead"));
  }
  std::sort(found.begin(), found.end());
  for (const auto& f : found)
    if (std::get<0>(f) != std::get<0>(found.front()))
      throw Error(dir.string() + ": split files of two recordings (" + std::get<0>(found.front()) + "_N.mcap and " +
                  std::get<0>(f) + "_N.mcap); open a metadata.yaml or one file");
  std::vector<std::string> out;
  for (const auto& f : found) out.push_back(std::get<2>(f));
  return out;
}

// The id a file gave a schema or channel, kept when still free (dockline's split files
// share theirs), else the next free one after the highest. Ids start at `lowest`: 1 for
// schemas (a schema id of 0 means none), 0 for channels. Throws when they run out.
template <class Map>
uint16_t free_id(const Map& m, uint16_t wanted, unsigned lowest, const std::string& what) {
  if (wanted >= lowest && !m.count(wanted)) return wanted;
  const unsigned next = m.empty() ? lowest : m.rbegin()->first + 1u;
  if (next > 0xffff) throw Error("bag: more than 65535 " + what + " in its files");
  return static_cast<uint16_t>(next);
}

}  // namespace

struct Bag::Impl {
  std::string path;
  std::vector<std::string> files;
  std::vector<std::unique_ptr<Reader>> readers;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<std::map<uint16_t, uint16_t>> channel_of;  // per file: its channel id -> ours
  Statistics stats;
  std::vector<ChunkInfo> chunks;
  std::vector<AttachmentInfo> attachments;
  std::vector<MetadataInfo> metadata;
  bool all_summaries = true;
  bool overlap = false;  // files whose message times overlap: merged in memory
  std::vector<std::size_t> order;  // files in order of their first message (ties: listed order)
};

Bag::Bag(const std::string& path) : p_(std::make_unique<Impl>()) {
  auto& p = *p_;
  p.path = path;
  fs::path fp(path);
  std::error_code ec;
  if (fs::is_directory(fp, ec)) p.files = fs::exists(fp / "metadata.yaml") ? rosbag2_files(fp / "metadata.yaml") : split_files(fp);
  else if (fp.filename() == "metadata.yaml") p.files = rosbag2_files(fp);
  else p.files = {path};
  std::map<std::tuple<std::string, std::string, std::string>, uint16_t> schema_ids;  // name, encoding, data
  std::map<std::tuple<std::string, std::string, uint16_t>, uint16_t> channel_ids;     // topic, encoding, our schema
  bool first = true;
  for (std::size_t f = 0; f < p.files.size(); ++f) {
    auto r = std::make_unique<Reader>(p.files[f]);
    p.all_summaries = p.all_summaries && r->has_summary();
    std::map<uint16_t, uint16_t> schema_of_file;
    for (const auto& [id, s] : r->schemas()) {
      auto key = std::make_tuple(s.name, s.encoding, s.data);
      auto it = schema_ids.find(key);
      if (it == schema_ids.end()) {
        uint16_t mine = free_id(p.schemas, id, 1, "schemas");
        Schema copy = s;
        copy.id = mine;
        p.schemas[mine] = copy;
        it = schema_ids.emplace(key, mine).first;
      }
      schema_of_file[id] = it->second;
    }
    auto& map = p.channel_of.emplace_back();
    for (const auto& [id, c] : r->channels()) {
      uint16_t sid = c.schema_id == 0 ? 0 : schema_of_file.count(c.schema_id) ? schema_of_file[c.schema_id] : 0;
      auto key = std::make_tuple(c.topic, c.message_encoding, sid);
      auto it = channel_ids.find(key);
      if (it == channel_ids.end()) {
        uint16_t mine = free_id(p.channels, id, 0, "channels");
        Channel copy = c;
        copy.id = mine;
        copy.schema_id = sid;
        p.channels[mine] = copy;
        it = channel_ids.emplace(key, mine).first;
      }
      map[id] = it->second;
    }
    const Statistics& st = r->statistics();
    if (st.message_count > 0) {
      // Files whose message times interleave cannot be read one after the other. (A
      // message at the very time another file ends is not an overlap: ties keep file order.)
      if (!first && st.message_start_time < p.stats.message_end_time &&
          st.message_end_time > p.stats.message_start_time)
        p.overlap = true;
      if (first || st.message_start_time < p.stats.message_start_time) p.stats.message_start_time = st.message_start_time;
      if (first || st.message_end_time > p.stats.message_end_time) p.stats.message_end_time = st.message_end_time;
      first = false;
    }
    p.stats.message_count += st.message_count;
    p.stats.attachment_count += st.attachment_count;
    p.stats.metadata_count += st.metadata_count;
    p.stats.chunk_count += st.chunk_count;
    for (const auto& [id, n] : st.channel_message_counts)
      if (map.count(id)) p.stats.channel_message_counts[map[id]] += n;
    p.chunks.insert(p.chunks.end(), r->chunks().begin(), r->chunks().end());
    p.attachments.insert(p.attachments.end(), r->attachments().begin(), r->attachments().end());
    p.metadata.insert(p.metadata.end(), r->metadata().begin(), r->metadata().end());
    p.readers.push_back(std::move(r));
  }
  p.stats.schema_count = static_cast<uint16_t>(p.schemas.size());
  p.stats.channel_count = static_cast<uint32_t>(p.channels.size());
  p.order.resize(p.readers.size());
  for (std::size_t i = 0; i < p.order.size(); ++i) p.order[i] = i;
  std::stable_sort(p.order.begin(), p.order.end(), [&](std::size_t a, std::size_t b) {
    return p.readers[a]->statistics().message_start_time < p.readers[b]->statistics().message_start_time;
  });
}

Bag::~Bag() = default;
const std::string& Bag::path() const { return p_->path; }
const std::vector<std::string>& Bag::files() const { return p_->files; }
uint64_t Bag::file_size() const {
  uint64_t n = 0;
  for (const auto& r : p_->readers) n += r->file_size();
  return n;
}
bool Bag::has_summary() const { return p_->all_summaries; }
const std::map<uint16_t, Schema>& Bag::schemas() const { return p_->schemas; }
const std::map<uint16_t, Channel>& Bag::channels() const { return p_->channels; }
const Channel* Bag::channel(std::string_view topic) const {
  for (const auto& [id, c] : p_->channels)
    if (c.topic == topic) return &c;
  return nullptr;
}
const Schema* Bag::schema_of(const Channel& c) const {
  auto it = p_->schemas.find(c.schema_id);
  return it == p_->schemas.end() ? nullptr : &it->second;
}
const Statistics& Bag::statistics() const { return p_->stats; }
const std::vector<ChunkInfo>& Bag::chunks() const { return p_->chunks; }
const std::vector<AttachmentInfo>& Bag::attachments() const { return p_->attachments; }
const std::vector<MetadataInfo>& Bag::metadata() const { return p_->metadata; }

void Bag::for_each(const ReadOptions& o, const std::function<bool(const MessageView&)>& fn) const {
  auto& p = *p_;
  const auto& order = p.order;
  if (!p.overlap) {
    for (std::size_t f : order) {
      bool go = true;
      p.readers[f]->for_each(o, [&](const MessageView& m) {
        MessageView v = m;
        v.channel = &p.channels.at(p.channel_of[f].at(m.channel->id));
        return go = fn(v);
      });
      if (!go) return;
    }
    return;
  }
  // Interleaved files: every selected message, copied, then in log-time order.
  struct Copy {
    uint64_t log_time, publish_time;
    uint32_t sequence;
    const Channel* channel;
    std::vector<uint8_t> data;
  };
  std::vector<Copy> all;
  for (std::size_t f : order)
    p.readers[f]->for_each(o, [&](const MessageView& m) {
      all.push_back({m.log_time, m.publish_time, m.sequence, &p.channels.at(p.channel_of[f].at(m.channel->id)),
                     std::vector<uint8_t>(m.data.begin(), m.data.end())});
      return true;
    });
  std::stable_sort(all.begin(), all.end(), [](const Copy& a, const Copy& b) { return a.log_time < b.log_time; });
  for (const Copy& c : all)
    if (!fn(MessageView{c.channel, c.sequence, c.log_time, c.publish_time, c.data})) return;
}

}  // namespace dockline::recorder::mcap
