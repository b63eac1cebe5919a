// recorder::Recorder: records topics into MCAP from inside a process, so samples
// published here (camera frames in the vehicle container) are recorded without
// crossing a process boundary: they arrive as shared pointers on the intra-process
// bus and are serialised once, on this component's executor thread.
#include "dockline/core/component.hpp"
#include "dockline/recorder/recorder.hpp"

namespace dockline::recorder {

class Recorder : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_string("path", std::nullopt, "output file (.mcap); must be set").read_only()
        .add_strings("topics", std::vector<std::string>{}, "ROS topic names to record; empty: every topic").read_only()
        .add_string("compression", "zstd", "chunk compression").choices({"zstd", "lz4", "none"}).read_only()
        .add_double("split_size", 0.0, "MB", "start a new file after this many MB (0: one file)").range(0, 1e6).read_only()
        .add_bool("foxglove", false, "also write camera frames and sonar fans as foxglove::RawImage and poses as foxglove::FrameTransform, on /foxglove/...").read_only();
  }

  explicit Recorder(Context& ctx) : ctx_(ctx) {
    RecordOptions o;
    o.path = ctx.params().get<std::string>("path");
    for (auto& t : ctx.params().get<std::vector<std::string>>("topics")) o.topics.push_back(ctx.resolve(t));
    o.compression = mcap::parse_compression(ctx.params().get<std::string>("compression"));
    o.split_bytes = static_cast<uint64_t>(ctx.params().get<double>("split_size") * 1e6);
    o.foxglove = ctx.params().get<bool>("foxglove");
    rec_ = std::make_unique<Recording>(
        o, ctx.executor(), [this](const std::string& w) { ctx_.log().warn("{}", w); },
        [this](const std::string& i) { ctx_.log().info("{}", i); });
    // Losses show in the heartbeat's dropped counter.
    timer_ = ctx.executor().add_timer(1.0, [this] { ctx_.count_dropped_total(rec_->lost()); }, true);
  }
  ~Recorder() override {
    timer_->cancel();
    rec_->close();
    for (auto& s : rec_->stats())
      ctx_.log().info("{}: {} messages, {} bytes, {} lost", s.topic, s.messages, s.bytes, s.lost);
  }

 private:
  Context& ctx_;
  std::unique_ptr<Recording> rec_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::recorder

DOCKLINE_REGISTER_COMPONENT(dockline::recorder::Recorder, "recorder::Recorder",
                            "records topics (DDS and in-process) into an MCAP file")
