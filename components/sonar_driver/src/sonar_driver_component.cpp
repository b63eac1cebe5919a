// sonar_driver::SonarDriver: publishes sonar/image at the ping rate from a backend,
// chosen by name among those registered (sonar_backend.hpp).
#include <cmath>
#include <memory>

#include "dockline/base/frames.hpp"
#include "dockline/core/component.hpp"
#include "dockline/core/lockstep.hpp"
#include "dockline/sonar_driver/sonar_backend.hpp"
#include "dockline/topics.hpp"

namespace dockline::sonar_driver {

namespace m = topics::m;

class SonarDriver : public Component {
 public:
  static ParamSchema schema() {
    auto names = SonarBackends::names();
    ParamSchema s;
    s.add_string("backend", std::nullopt, "where pings come from (a registered backend)").choices(names).read_only()
        .add_int("beams", 512, "", "beams across the horizontal field of view").range(16, 2048).read_only()
        .add_int("bins", 500, "", "range bins from min_range to range").range(16, 4096).read_only()
        .add_double("range", 60.0, "m", "maximum range").range(1, 120).read_only()
        .add_double("min_range", 0.5, "m", "minimum range (first bin)").range(0.05, 10).read_only()
        .add_double("gain", 0.0, "dB", "receiver gain").range(-40, 40).read_only()
        .add_double("ping_rate", 10.0, "Hz", "pings per second (at most sound speed / (2 range))").range(0.1, 50)
        .add_double("frequency", 900e3, "Hz", "acoustic frequency (M900: 900 kHz)").range(1e3, 5e6).read_only()
        .add_string("frame_id", "sonar", "frame of the images");
    // Where the sonar sits on the vehicle (config/vehicle.yaml); simulated backends render from there.
    declare_vehicle_mounts(s);
    SonarBackends::declare_all(s);
    return s;
  }

  explicit SonarDriver(Context& ctx) : ctx_(ctx), pub_(ctx.publisher(topics::kSonarImage)) {
    auto& p = ctx.params();
    s_.beams = p.get<int>("beams");
    s_.bins = p.get<int>("bins");
    s_.max_range = p.get<double>("range");
    s_.min_range = p.get<double>("min_range");
    s_.gain_db = p.get<double>("gain");
    s_.frequency = p.get<double>("frequency");
    if (s_.min_range >= s_.max_range) throw Error("min_range must be below range");
    const auto name = p.get<std::string>("backend");
    const SonarBackendInfo* info = SonarBackends::find(name);
    if (!info) throw Error("backend '" + name + "' is not registered in this process");
    backend_ = info->create(ctx, s_);
    check_rate(p.get<double>("ping_rate"));
    ctx.on_param_change([this](const std::string& name, const ParamValue& v) -> std::optional<std::string> {
      if (name == "ping_rate") {
        double r = std::get<double>(v);
        if (r > backend_->max_ping_rate())
          return "ping_rate " + std::to_string(r) + " Hz exceeds " + std::to_string(backend_->max_ping_rate()) +
                 " Hz, the most that range allows";
      }
      return std::nullopt;
    });
    ctx.on_param_changed([this](const std::string& name) {
      if (name == "ping_rate") {
        backend_->set_ping_rate(ctx_.params().get<double>("ping_rate"));
        timer_->set_period(static_cast<int64_t>(1e9 * period()));
      }
    });
    timer_ = ctx.timer(period(), [this] { tick(); });
    if (backend_->health().state != SonarHealth::Ok) ctx.defer_activation();
    if (backend_->live())
      ctx.log().info("backend {}: range {:.1f} m, up to {:.1f} Hz (beams, bins and bearings are the sonar's)",
                     backend_->name(), s_.max_range, backend_->max_ping_rate());
    else
      ctx.log().info("backend {}: {} beams x {} bins, {:.1f}-{:.1f} m, up to {:.1f} Hz", backend_->name(), s_.beams,
                     s_.bins, s_.min_range, s_.max_range, backend_->max_ping_rate());
  }

 private:
  void check_rate(double r) {
    if (r > backend_->max_ping_rate() + 1e-9)
      throw Error("ping_rate " + std::to_string(r) + " Hz exceeds " + std::to_string(backend_->max_ping_rate()) +
                  " Hz: the sound needs 2 x range / sound speed per ping");
  }

  // A live sonar pings by itself: outside lockstep the driver looks for its newest ping
  // four times per ping period (stamped when it was received); otherwise one tick per ping.
  double period() const {
    const double rate = ctx_.params().get<double>("ping_rate");
    return backend_->live() && !lockstep::enabled() ? 0.25 / rate : 1.0 / rate;
  }

  void follow_health() {
    const SonarHealth h = backend_->health();
    const NodeState want = h.state == SonarHealth::Ok        ? NodeState::Active
                           : h.state == SonarHealth::Waiting ? NodeState::Configuring
                                                             : NodeState::Error;
    if (ctx_.state() != NodeState::Finished && (want != ctx_.state() || h.reason != reason_)) {
      ctx_.set_state(want, h.reason);
      reason_ = h.reason;
    }
    ctx_.count_dropped_total(backend_->dropped());
  }

  void tick() {
    const int64_t now = ctx_.clock().now_ns();
    const bool got = backend_->ping(ping_, now, ping_data_);
    follow_health();
    if (!got) return;  // no world yet, or no new ping
    const SonarSettings& s = ping_data_.actual ? *ping_data_.actual : s_;
    const int depth = ping_data_.image.depth();
    if (ping_data_.image.channels() != 1 || (depth != CV_8U && depth != CV_16U && depth != CV_32S)) {
      ctx_.count_dropped();
      return;
    }
    auto msg = make_msg<m::SonarImage>();
    msg->header.stamp_ns = ping_data_.stamp_ns >= 0 ? ping_data_.stamp_ns : now;
    set_string(msg->header.frame_id, ctx_.params().get<std::string>("frame_id"));
    msg->ping_number = ping_data_.ping_id.value_or(ping_);
    msg->source = backend_->live() ? dockline_msgs_msg_dds__SonarImage__SOURCE_LIVE
                                   : dockline_msgs_msg_dds__SonarImage__SOURCE_SIM;
    msg->n_beams = static_cast<uint32_t>(ping_data_.image.cols);
    msg->n_bins = static_cast<uint32_t>(ping_data_.image.rows);
    seq_assign(msg->beam_azimuths, std::span<const float>(ping_data_.azimuths));
    seq_assign(msg->ranges, std::span<const float>(ping_data_.ranges));
    msg->dtype = depth == CV_8U    ? dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8
                 : depth == CV_16U ? dockline_msgs_msg_dds__SonarImage__DTYPE_UINT16
                                   : dockline_msgs_msg_dds__SonarImage__DTYPE_UINT32;
    const std::size_t n = ping_data_.image.total() * ping_data_.image.elemSize();
    auto* d = seq_resize(msg->data, n);
    std::memcpy(d, ping_data_.image.data, n);
    msg->horizontal_beamwidth = ping_data_.beam_width;
    msg->vertical_beamwidth = s.fov_v;
    msg->horizontal_fov = s.fov_h;
    msg->vertical_fov = s.fov_v;
    msg->range_resolution = ping_data_.range_resolution;
    msg->min_range = s.min_range;
    msg->max_range = s.max_range;
    msg->frequency = s.frequency;
    msg->sound_speed = s.sound_speed;
    msg->gain = s.gain_db;
    msg->ping_rate = ctx_.params().get<double>("ping_rate");
    pub_->publish(std::move(msg));
    ++ping_;
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::SonarImage>> pub_;
  SonarSettings s_;
  std::unique_ptr<SonarBackend> backend_;
  std::shared_ptr<Timer> timer_;
  SonarPing ping_data_;
  uint64_t ping_ = 0;
  std::string reason_;
};

}  // namespace dockline::sonar_driver

DOCKLINE_REGISTER_COMPONENT(dockline::sonar_driver::SonarDriver, "sonar_driver::SonarDriver",
                            "forward-looking sonar driver: publishes sonar/image from a registered backend")
