// sonar_driver::SonarDriver: publishes sonar/image at the ping rate from a backend.
#include <cmath>
#include <memory>

#include "dockline/core/component.hpp"
#include "dockline/topics.hpp"
#include "dockline/sim/truth.hpp"
#include "sim_backend.hpp"

namespace dockline::sonar_driver {

namespace m = topics::m;

class SonarDriver : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_string("backend", "sim", "where pings come from").choices({"sim"}).read_only()
        .add_int("beams", 512, "", "beams across the horizontal field of view").range(16, 2048).read_only()
        .add_int("bins", 500, "", "range bins from min_range to range").range(16, 4096).read_only()
        .add_double("range", 60.0, "m", "maximum range").range(1, 120).read_only()
        .add_double("min_range", 0.5, "m", "minimum range (first bin)").range(0.05, 10).read_only()
        .add_double("gain", 0.0, "dB", "receiver gain").range(-40, 40).read_only()
        .add_double("ping_rate", 10.0, "Hz", "pings per second (at most sound speed / (2 range))").range(0.1, 50)
        .add_double("frequency", 900e3, "Hz", "acoustic frequency (M900: 900 kHz)").range(1e3, 5e6).read_only()
        .add_string("frame_id", "sonar", "frame of the images")
        .add_string("scenario", "", "sim backend: the scenario file the simulator runs").read_only()
        .add_doubles("mount_xyz", std::vector<double>{0.9, 0.0, 0.05}, "m", "sonar position in the body frame").read_only()
        .add_double("mount_tilt_deg", 5.0, "deg", "downward tilt of the sonar").range(-45, 45).read_only()
        .add_int("seed", 0, "", "sim backend noise seed (0: the scenario's)").range(0, 1e15).read_only();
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
    const auto backend = p.get<std::string>("backend");
    if (backend == "sim") {
      const auto file = p.get<std::string>("scenario");
      if (file.empty()) throw Error("backend 'sim' needs the parameter 'scenario'");
      auto sc = sim::load_scenario(file);
      s_.sound_speed = sc.sound_speed;
      auto xyz = p.get<std::vector<double>>("mount_xyz");
      if (xyz.size() != 3) throw Error("mount_xyz needs 3 values [x, y, z]");
      sim::Mount mount{{xyz[0], xyz[1], xyz[2]}, p.get<double>("mount_tilt_deg") * M_PI / 180.0};
      auto seed = static_cast<uint64_t>(p.get<int64_t>("seed"));
      auto sb = std::make_unique<SimBackend>(s_, sc, mount, seed ? seed : sim::sonar_seed(sc));
      sim_ = sb.get();
      backend_ = std::move(sb);
      // The simulator's truth stands in for the sea: what the sonar would see.
      ctx.subscribe(topics::kGroundTruth, [this](const MsgPtr<m::GroundTruth>& g) {
        sim_->set_poses(sim::poses_from_truth(*g));
      });
    }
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
      if (name == "ping_rate") timer_->set_period(static_cast<int64_t>(1e9 / ctx_.params().get<double>("ping_rate")));
    });
    timer_ = ctx.timer(1.0 / p.get<double>("ping_rate"), [this] { tick(); });
    ctx.log().info("backend {}: {} beams x {} bins, {:.1f}-{:.1f} m, up to {:.1f} Hz", backend_->name(), s_.beams,
                   s_.bins, s_.min_range, s_.max_range, backend_->max_ping_rate());
  }

 private:
  void check_rate(double r) {
    if (r > backend_->max_ping_rate() + 1e-9)
      throw Error("ping_rate " + std::to_string(r) + " Hz exceeds " + std::to_string(backend_->max_ping_rate()) +
                  " Hz: the sound needs 2 x range / sound speed per ping");
  }

  void tick() {
    if (!backend_->ping(ping_, ping_data_)) return;  // no world yet
    auto msg = make_msg<m::SonarImage>();
    msg->header.stamp_ns = ctx_.clock().now_ns();
    set_string(msg->header.frame_id, ctx_.params().get<std::string>("frame_id"));
    msg->ping_number = ping_;
    msg->source = backend_->name() == "sim" ? dockline_msgs_msg_dds__SonarImage__SOURCE_SIM
                                            : dockline_msgs_msg_dds__SonarImage__SOURCE_LIVE;
    msg->n_beams = static_cast<uint32_t>(ping_data_.image.cols);
    msg->n_bins = static_cast<uint32_t>(ping_data_.image.rows);
    seq_assign(msg->beam_azimuths, std::span<const float>(ping_data_.azimuths));
    seq_assign(msg->ranges, std::span<const float>(ping_data_.ranges));
    msg->dtype = dockline_msgs_msg_dds__SonarImage__DTYPE_UINT8;
    const std::size_t n = ping_data_.image.total();
    auto* d = seq_resize(msg->data, n);
    std::memcpy(d, ping_data_.image.data, n);
    msg->horizontal_beamwidth = ping_data_.beam_width;
    msg->vertical_beamwidth = s_.fov_v;
    msg->horizontal_fov = s_.fov_h;
    msg->vertical_fov = s_.fov_v;
    msg->range_resolution = ping_data_.range_resolution;
    msg->min_range = s_.min_range;
    msg->max_range = s_.max_range;
    msg->frequency = s_.frequency;
    msg->sound_speed = s_.sound_speed;
    msg->gain = s_.gain_db;
    msg->ping_rate = ctx_.params().get<double>("ping_rate");
    pub_->publish(std::move(msg));
    ++ping_;
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::SonarImage>> pub_;
  SonarSettings s_;
  std::unique_ptr<SonarBackend> backend_;
  SimBackend* sim_ = nullptr;
  std::shared_ptr<Timer> timer_;
  SonarPing ping_data_;
  uint64_t ping_ = 0;
};

}  // namespace dockline::sonar_driver

DOCKLINE_REGISTER_COMPONENT(dockline::sonar_driver::SonarDriver, "sonar_driver::SonarDriver",
                            "forward-looking sonar driver: publishes sonar/image (backends: sim)")
