// em_locator::EmLocator: the EM beacon's position from the magnetometer (terminal phase):
// lock-in at the beacon frequency, vertical-dipole inversion with nav attitude, started
// from the ArUco fix (or the dock estimate) and tracked; em/fix at a fixed rate.
#include <cmath>
#include <mutex>

#include "dockline/core/component.hpp"
#include "dockline/em_locator/em_locator.hpp"
#include "dockline/topics.hpp"

namespace dockline::em_locator {

namespace m = topics::m;

class EmLocatorComponent : public Component {
 public:
  static ParamSchema schema() {
    // Beacon defaults = the simulator's scenario defaults (beacon.frequency, beacon.moment).
    return ParamSchema()
        .add_double("beacon_frequency", 17.0, "Hz", "EM beacon AC frequency f (scenario beacon.frequency)")
        .range(1, 1000)
        .read_only()
        .add_double("beacon_moment", 10.0, "A m^2", "beacon dipole moment amplitude M (scenario beacon.moment)")
        .range(0.01, 100)
        .add_doubles("sensor_mount_xyz", std::vector<double>{0.3, 0.0, -0.05}, "m",
                     "magnetometer position in the body frame (FRD)")
        .read_only()
        .add_double("window", 1.0, "s", "lock-in window length T (noise ~ 1/sqrt(T), latency T/2)")
        .range(0.1, 10)
        .read_only()
        .add_int("detrend_order", 2, "-", "polynomial removed with the sinusoid (0: constant earth field + bias)")
        .range(0, 2)
        .read_only()
        .add_double("rate", 10.0, "Hz", "em/fix publication rate").range(5, 100).read_only()
        .add_double("detection_level", 3e-8, "T", "demodulated amplitude |A| below this: not detected").range(0, 1e-3)
        .add_double("min_snr", 5.0, "-", "|A| / |sigma_A| below this: not detected").range(0, 1000)
        .add_double("max_residual_ratio", 4.0, "-", "fit residual / per-axis amplitude sigma above this: invalid")
        .range(0.1, 1000)
        .add_double("init_gate", 0.5, "m", "largest solution-to-prior distance when a track starts").range(0.01, 10)
        .add_double("gate_distance", 0.15, "m", "largest jump between consecutive solutions").range(0.01, 10)
        .add_double("gate_speed", 0.5, "m/s", "jump allowance added per second since the last accepted solution")
        .range(0, 10)
        .add_int("max_rejections", 10, "-", "consecutive rejected jumps before the track is dropped").range(1, 1000)
        .add_double("track_timeout", 3.0, "s", "track dropped after this long without an accepted solution")
        .range(0.1, 60)
        .add_double("prior_max_age", 30.0, "s", "older ArUco fixes / dock estimates do not start a track")
        .range(0.1, 600)
        .add_double("nav_max_gap", 0.5, "s", "largest nav gap bridged at the window centre").range(0.01, 10)
        .add_double("position_sigma_floor", 0.01, "m",
                    "sigma added to the fix covariance for motion within the window (heave) and nav")
        .range(0, 1)
        .add_bool("use_dock_estimate", true, "also start tracks from dock/estimate (not only ArUco dock/fix)");
  }

  explicit EmLocatorComponent(Context& ctx) : ctx_(ctx), pub_(ctx.publisher(topics::kEmFix)) {
    if (ctx.params().get<std::vector<double>>("sensor_mount_xyz").size() != 3)
      throw Error("sensor_mount_xyz needs 3 values [x, y, z]");
    loc_ = std::make_unique<EmLocator>(config());
    ctx.on_param_changed([this](const std::string&) {
      std::lock_guard lk(m_);
      loc_->set_thresholds(config());
    });
    ctx.subscribe(topics::kMagnetometer, [this](const MsgPtr<m::MagneticField>& b) {
      const double t = static_cast<double>(b->header.stamp_ns) * 1e-9;
      std::lock_guard lk(m_);
      const SampleStatus s = loc_->add_magnetometer(t, {b->field[0], b->field[1], b->field[2]});
      if (s != SampleStatus::Ok) refuse("magnetometer sample", s == SampleStatus::OutOfOrder ? "out of order" : "malformed");
      else have_data_ = true;
    });
    ctx.subscribe(topics::kNavState, [this](const MsgPtr<m::NavState>& n) {
      std::lock_guard lk(m_);
      if (!(n->status & dockline_msgs_msg_dds__NavState__STATUS_IMU_VALID)) return refuse("nav state", "attitude invalid");
      // NED position as the fusion component builds dock fixes: down from the depth sensor.
      NavSample s{static_cast<double>(n->header.stamp_ns) * 1e-9, {n->north, n->east, n->depth}, n->roll, n->pitch,
                  n->yaw};
      if (!loc_->add_nav(s)) refuse("nav state", "malformed or out of order");
    });
    ctx.subscribe(topics::kDockFix, [this](const MsgPtr<m::DockFix>& f) {
      if (f->source != dockline_msgs_msg_dds__DockFix__SOURCE_ARUCO) return;
      prior(f->header.stamp_ns, f->position_ned, "ArUco dock/fix");
    });
    ctx.subscribe(topics::kDockEstimate, [this](const MsgPtr<m::DockEstimate>& e) {
      if (!e->valid || !ctx_.params().get<bool>("use_dock_estimate")) return;
      prior(e->header.stamp_ns, e->position, "dock/estimate");
    });
    timer_ = ctx.timer(1.0 / ctx.params().get<double>("rate"), [this] { tick(); });
  }

 private:
  EmLocatorConfig config() const {
    auto& p = ctx_.params();
    EmLocatorConfig c;
    c.lockin.frequency = p.get<double>("beacon_frequency");
    c.lockin.window = p.get<double>("window");
    c.lockin.detrend_order = static_cast<int>(p.get<int64_t>("detrend_order"));
    c.beacon.moment = p.get<double>("beacon_moment");
    auto s = p.get<std::vector<double>>("sensor_mount_xyz");
    c.sensor_body = {s[0], s[1], s[2]};
    c.detection_level = p.get<double>("detection_level");
    c.min_snr = p.get<double>("min_snr");
    c.max_residual_ratio = p.get<double>("max_residual_ratio");
    c.init_gate = p.get<double>("init_gate");
    c.gate_distance = p.get<double>("gate_distance");
    c.gate_speed = p.get<double>("gate_speed");
    c.max_rejections = static_cast<int>(p.get<int64_t>("max_rejections"));
    c.track_timeout = p.get<double>("track_timeout");
    c.prior_max_age = p.get<double>("prior_max_age");
    c.nav_max_gap = p.get<double>("nav_max_gap");
    c.position_sigma_floor = p.get<double>("position_sigma_floor");
    return c;
  }

  // Counted in the heartbeat; logged the first time and then every 100th.
  void refuse(const char* what, const char* why) {
    ctx_.count_dropped();
    if (refused_++ % 100 == 0) ctx_.log().warn("{} refused: {} ({} refused so far)", what, why, refused_);
  }

  void prior(int64_t stamp_ns, const double (&ned)[3], const char* from) {
    std::lock_guard lk(m_);
    if (!loc_->set_prior(static_cast<double>(stamp_ns) * 1e-9, {ned[0], ned[1], ned[2]})) refuse(from, "not finite");
  }

  void tick() {
    EmFixResult r;
    {
      std::lock_guard lk(m_);
      if (!have_data_) return;
      r = loc_->update();
    }
    if (r.status != last_status_) {
      ctx_.log().info("em fix: {} -> {} (|A| {:.3g} T, SNR {:.1f}, range {:.2f} m)", em_status_name(last_status_),
                      em_status_name(r.status), r.amplitude, r.snr, r.relative_ned.norm());
      last_status_ = r.status;
    }
    if (r.status == EmStatus::NoData) return;  // no window: nothing to stamp
    auto f = make_msg<m::EmFix>();
    f->header.stamp_ns = static_cast<int64_t>(std::llround(r.t * 1e9));
    set_string(f->header.frame_id, "vehicle");
    f->valid = r.valid;
    for (int i = 0; i < 3; ++i) f->position[i] = r.position_body[i];
    for (int i = 0; i < 9; ++i) f->covariance[i] = r.covariance_body(i / 3, i % 3);
    f->field_amplitude = r.amplitude;
    f->residual = r.residual;
    pub_->publish(std::move(f));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::EmFix>> pub_;
  std::mutex m_;  // parameter changes may arrive outside the executor's callbacks
  std::unique_ptr<EmLocator> loc_;
  bool have_data_ = false;
  std::uint64_t refused_ = 0;
  EmStatus last_status_ = EmStatus::NoData;
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::em_locator

DOCKLINE_REGISTER_COMPONENT(dockline::em_locator::EmLocatorComponent, "em_locator::EmLocator",
                            "EM beacon position from the magnetometer: lock-in, dipole inversion, tracked em/fix")
