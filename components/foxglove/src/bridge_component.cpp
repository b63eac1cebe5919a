// foxglove::Bridge: the Foxglove WebSocket bridge (bridge.hpp) in a launch file, so that
// Foxglove connects to a running vehicle, dock or SIL. It reads DDS only: put it in a
// container (process) of its own, or it will not see samples that components of its own
// process publish in-process.
#include "dockline/core/component.hpp"
#include "dockline/foxglove/bridge.hpp"

namespace dockline::foxglove {

class BridgeComponent : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_string("address", "127.0.0.1", "interface address to listen on (0.0.0.0: every interface)").read_only()
        .add_int("port", 8765, "", "TCP port of the WebSocket server (0: any free port, logged)").range(0, 65535).read_only()
        .add_strings("topics", std::vector<std::string>{}, "ROS topic names to offer; empty: every topic").read_only()
        .add_bool("foxglove_channels", true, "also offer camera frames and sonar fans as foxglove::RawImage and poses as foxglove::FrameTransform, on /foxglove/...").read_only()
        .add_double("client_queue", 64.0, "MB", "per client: queued messages before the oldest are dropped").range(1, 4096).read_only();
  }

  explicit BridgeComponent(Context& ctx) : ctx_(ctx) {
    BridgeOptions o;
    o.ws.address = ctx.params().get<std::string>("address");
    o.ws.port = static_cast<int>(ctx.params().get<int64_t>("port"));
    o.ws.client_queue_bytes = static_cast<std::size_t>(ctx.params().get<double>("client_queue") * 1e6);
    for (auto& t : ctx.params().get<std::vector<std::string>>("topics")) o.topics.push_back(ctx.resolve(t));
    o.foxglove_channels = ctx.params().get<bool>("foxglove_channels");
    bridge_ = std::make_unique<Bridge>(
        o, ctx.executor(), [this](const std::string& w) { ctx_.log().warn("{}", w); },
        [this](const std::string& i) { ctx_.log().info("{}", i); });
    ctx.log().info("foxglove bridge on ws://{}:{}", o.ws.address, bridge_->port());
    // What slow clients lost shows in the heartbeat's dropped counter.
    timer_ = ctx.executor().add_timer(1.0, [this] { ctx_.count_dropped_total(bridge_->stats().dropped); }, true);
  }
  ~BridgeComponent() override { timer_->cancel(); }

 private:
  Context& ctx_;
  std::unique_ptr<Bridge> bridge_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::foxglove

DOCKLINE_REGISTER_COMPONENT(dockline::foxglove::BridgeComponent, "foxglove::Bridge",
                            "Foxglove WebSocket bridge (foxglove.websocket.v1): dockline's topics live in Foxglove")
