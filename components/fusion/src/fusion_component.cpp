// fusion::Fusion: the camera ROI from the sonar (eq. 14-16), dock fixes from the
// sonar alone (depth assumed), sonar + camera (eq. 12-13, general mount) and ArUco,
// and the tracked dock estimate at a fixed rate.
#include <cmath>
#include <mutex>

#include <Eigen/Geometry>

#include "dockline/base/finite.hpp"
#include "dockline/base/frames.hpp"
#include "dockline/core/component.hpp"
#include "dockline/fusion/dock_tracker.hpp"
#include "dockline/fusion/fixes.hpp"
#include "dockline/fusion/fusion.hpp"
#include "dockline/topics.hpp"

namespace dockline::fusion {

namespace m = topics::m;
constexpr double kDeg = M_PI / 180.0;

class FusionComponent : public Component {
 public:
  static ParamSchema schema() {
    ParamSchema s;
    declare_vehicle_mounts(s);  // config/vehicle.yaml
    return s
        .add_double("dock_depth", 2.5, "m", "expected depth of the docking component (FLS-only fixes)").range(0, 200)
        .add_double("depth_min", 0.5, "m", "shallowest deployment depth of the component (ROI, eq. 16)").range(0, 200)
        .add_double("depth_max", 6.0, "m", "deepest deployment depth of the component (ROI, eq. 16)").range(0, 200)
        .add_double("roi_half_width", 0.6, "m", "half width w of the ROI window (eq. 14)").range(0.01, 10)
        .add_double("fls_half_aperture_deg", 10.0, "deg", "FLS vertical half aperture (eq. 16)").range(1, 45).read_only()
        .add_double("registration_tol_deg", 3.0, "deg", "|theta_c - theta_s| accepted as the same object").range(0.1, 30)
        .add_double("fuse_max_range", 10.0, "m", "FLS-FLC fixes only from sonar objects this close (the near field; farther it is the platform)").range(1, 200)
        .add_double("led_max_age", 0.6, "s", "LED detections older than this are not fused with a ping").range(0, 10)
        .add_double("sigma_range", 0.05, "m", "sonar range noise").range(0.001, 10)
        .add_double("sigma_azimuth_deg", 0.5, "deg", "sonar azimuth noise").range(0.01, 20)
        .add_double("sigma_pixel", 3.0, "px", "LED centroid noise").range(0.1, 100)
        .add_double("estimate_rate", 10.0, "Hz", "dock/estimate publication rate").range(0.5, 100).read_only()
        .add_double("fls_suppress_s", 5.0, "s", "sonar-only fixes are not fused this long after a camera or EM fix")
        .range(0, 600)
        .add_double("em_max_range", 1.5, "m", "EM fixes farther than this are not fused (the dipole field falls off as 1/r^3)")
        .range(0.1, 10);
  }

  explicit FusionComponent(Context& ctx)
      : ctx_(ctx),
        roi_pub_(ctx.publisher(topics::kCameraRoi)),
        fix_pub_(ctx.publisher(topics::kDockFix)),
        est_pub_(ctx.publisher(topics::kDockEstimate)) {
    auto& p = ctx.params();
    mounts_ = vehicle_mounts(p);
    configure();
    ctx.on_param_changed([this](const std::string&) { configure(); });
    ctx.subscribe(topics::kNavState, [this](const MsgPtr<m::NavState>& n) {
      if (!all_finite({n->north, n->east, n->depth, n->roll, n->pitch, n->yaw}))
        return ctx_.reject_input("nav/state", "a non-finite position or attitude");
      std::lock_guard lk(m_);
      nav_ = n;
    });
    ctx.subscribe(topics::kCameraInfo, [this](const MsgPtr<m::CameraInfo>& ci) {
      std::lock_guard lk(m_);
      // The full calibrated image: LED pixels and the ROI are in its coordinates.
      intr_ = PinholeCamera::from_k(ci->k, ci->d._buffer, static_cast<int>(ci->d._length), static_cast<int>(ci->width),
                                    static_cast<int>(ci->height));
      img_w_ = static_cast<int>(ci->width), img_h_ = static_cast<int>(ci->height);
    });
    ctx.subscribe(topics::kLedDetections, [this](const MsgPtr<m::LedDetections>& l) {
      for (const auto& d : seq_view(l->detections))
        if (!all_finite({d.u, d.v, d.azimuth, d.elevation})) return ctx_.reject_input("camera/leds", "a non-finite pixel or angle");
      std::lock_guard lk(m_);
      leds_ = l;
    });
    ctx.subscribe(topics::kMarkerDetections, [this](const MsgPtr<m::MarkerDetections>& md) { on_markers(*md); });
    ctx.subscribe(topics::kSonarDetections, [this](const MsgPtr<m::SonarDetections>& d) { on_sonar(*d); });
    ctx.subscribe(topics::kEmFix, [this](const MsgPtr<m::EmFix>& e) { on_em(*e); });
    timer_ = ctx.timer(1.0 / p.get<double>("estimate_rate"), [this] { publish_estimate(); });
  }

 private:
  static NavPose pose_of(const m::NavState& n) { return {n.north, n.east, n.depth, n.roll, n.pitch, n.yaw}; }

  void publish_fix(int64_t stamp, uint8_t source, const Eigen::Vector3d* p_cam, const Fix& fx, const NavPose& nav,
                   double r, double az, double el) {
    auto f = make_msg<m::DockFix>();
    f->header.stamp_ns = stamp;
    set_string(f->header.frame_id, "ned");
    f->source = source;
    Eigen::Vector3d body =
        body_to_ned_rotation(nav).transpose() * (fx.position - Eigen::Vector3d(nav.north, nav.east, nav.depth));
    for (int i = 0; i < 3; ++i) {
      if (p_cam) f->position_camera[i] = (*p_cam)[i];
      f->position_body[i] = body[i];
      f->position_ned[i] = fx.position[i];
    }
    for (int i = 0; i < 9; ++i) f->covariance_ned[i] = fx.covariance(i / 3, i % 3);
    f->depth_assumed = fx.source == FixSource::FlsOnly;
    f->range = r, f->azimuth = az, f->elevation = el;
    fix_pub_->publish(std::move(f));
    std::lock_guard lk(m_);
    // Near field first: while the camera or the EM beacon measures the component in 3-D,
    // sonar-only fixes (depth assumed, centroid of whatever cluster the sonar tracks) would
    // only pull the estimate off; they are published but not fused.
    const double t = static_cast<double>(stamp) * 1e-9;
    if (fx.source == FixSource::FlsOnly) {
      if (t - last_precise_t_ < ctx_.params().get<double>("fls_suppress_s")) return;
    } else {
      last_precise_t_ = t;
    }
    tracker_.update(fx);
  }

  // Runtime-changeable settings of the fix builder (mounts are read-only).
  void configure() {
    auto& p = ctx_.params();
    FixConfig fc = fixes_config_base();
    fc.dock_depth = p.get<double>("dock_depth");
    fc.depth_min = p.get<double>("depth_min");
    fc.depth_max = p.get<double>("depth_max");
    fc.roi_half_width = p.get<double>("roi_half_width");
    fc.registration_tol = p.get<double>("registration_tol_deg") * kDeg;
    fc.noise = {p.get<double>("sigma_range"), p.get<double>("sigma_azimuth_deg") * kDeg, p.get<double>("sigma_pixel"),
                p.get<double>("sigma_pixel")};
    auto fb = std::make_unique<FixBuilder>(fc);
    std::lock_guard lk(m_);
    fixes_ = std::move(fb);
  }
  FixConfig fixes_config_base() const {
    auto& p = ctx_.params();
    FixConfig fc;
    fc.mounts = mounts_;
    fc.fls_half_aperture = p.get<double>("fls_half_aperture_deg") * kDeg;
    fc.fuse_max_range = p.get<double>("fuse_max_range");
    return fc;
  }

  void on_sonar(const m::SonarDetections& d) {
    const dockline_msgs_msg_dds__SonarDetection_* best = nullptr;
    for (auto& det : seq_view(d.detections))
      if (det.is_tracked) best = &det;
    std::shared_ptr<const m::NavState> nav;
    std::shared_ptr<const m::LedDetections> leds;
    std::optional<Intrinsics> K;
    int w, h;
    {
      std::lock_guard lk(m_);
      nav = nav_, leds = leds_, K = intr_, w = img_w_, h = img_h_;
    }
    if (!best || !nav) return;
    if (!all_finite({best->range, best->azimuth, best->range_extent}) || !(best->range >= 0))
      return ctx_.reject_input("sonar/detections", "a tracked detection at a non-finite or negative range");
    auto& p = ctx_.params();
    const NavPose pose = pose_of(*nav);
    const SonarReturn s{best->range, best->azimuth};
    const double t = static_cast<double>(d.header.stamp_ns) * 1e-9;
    if (K) {  // the camera detector's window (eq. 14-16)
      Roi roi = fixes_->roi(s, nav->depth, *K, w, h);
      auto r = make_msg<m::CameraRoi>();
      r->header.stamp_ns = d.header.stamp_ns;
      set_string(r->header.frame_id, "camera_optical");
      r->valid = roi.valid;
      r->x = static_cast<uint32_t>(std::max(0, roi.u_min)), r->y = static_cast<uint32_t>(std::max(0, roi.v_min));
      r->width = static_cast<uint32_t>(std::max(0, roi.u_max - roi.u_min + 1));
      r->height = static_cast<uint32_t>(std::max(0, roi.v_max - roi.v_min + 1));
      r->ping_number = d.ping_number;
      r->sonar_range = s.range, r->sonar_azimuth = s.azimuth, r->z_c = roi.z_c;
      r->min_elevation = std::atan2(roi.y_c_min, roi.z_c), r->max_elevation = std::atan2(roi.y_c_max, roi.z_c);
      roi_pub_->publish(std::move(r));
    }
    // FLS-FLC when a fresh LED blob registers with the sonar return; else FLS only.
    if (K && leds && !seq_view(leds->detections).empty() &&
        std::abs(static_cast<double>(d.header.stamp_ns - leds->header.stamp_ns)) * 1e-9 <= p.get<double>("led_max_age")) {
      // Every blob in the window is tried: the one that registers best with the sonar wins.
      std::vector<Eigen::Vector2d> px;
      for (const auto& l : seq_view(leds->detections)) px.emplace_back(l.u, l.v);
      Eigen::Vector3d pc;
      int chosen = -1;
      const SonarReturn near{fixes_->centre_range(best->range, best->range_extent), best->azimuth};
      if (auto f = fixes_->fls_flc_best(near, px, *K, pose, t, &chosen, &pc)) {
        const auto& led = seq_view(leds->detections)[static_cast<std::size_t>(chosen)];
        publish_fix(d.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_FLS_FLC, &pc, *f, pose, s.range, s.azimuth,
                    led.elevation);
        return;
      }
    }
    Fix f = fixes_->fls_only(s, pose, t);
    publish_fix(d.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_FLS_ONLY, nullptr, f, pose, s.range, s.azimuth,
                std::atan2(f.position.z() - body_to_ned(mounts_.sonar.t_body, pose).z(), s.range));
  }

  void on_markers(const m::MarkerDetections& md) {
    if (!md.pose_valid) return;
    // Position and its 3x3 block of the covariance: what the fix uses.
    bool finite = all_finite(md.position, 3);
    for (int a = 0; a < 3 && finite; ++a) finite = all_finite(md.covariance + a * 6, 3);
    if (!finite) return ctx_.reject_input("camera/markers", "a valid pose with a non-finite position or covariance");
    std::shared_ptr<const m::NavState> nav;
    {
      std::lock_guard lk(m_);
      nav = nav_;
    }
    if (!nav) return;
    const NavPose pose = pose_of(*nav);
    Eigen::Vector3d pc(md.position[0], md.position[1], md.position[2]);
    Eigen::Matrix3d cov_c;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) cov_c(a, b) = md.covariance[a * 6 + b];
    Fix f = fixes_->aruco(pc, cov_c, pose, static_cast<double>(md.header.stamp_ns) * 1e-9);
    publish_fix(md.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_ARUCO, &pc, f, pose, pc.norm(),
                std::atan2(pc.x(), pc.z()), std::atan2(pc.y(), pc.z()));
  }

  void on_em(const m::EmFix& e) {
    if (!e.valid) return;
    std::shared_ptr<const m::NavState> nav;
    {
      std::lock_guard lk(m_);
      nav = nav_;
    }
    if (!nav) return;
    Eigen::Vector3d pb(e.position[0], e.position[1], e.position[2]);
    Eigen::Matrix3d cov;
    for (int i = 0; i < 9; ++i) cov(i / 3, i % 3) = e.covariance[i];
    if (!pb.allFinite() || !cov.allFinite()) return ctx_.count_dropped();
    if (pb.norm() > ctx_.params().get<double>("em_max_range")) return;
    const NavPose pose = pose_of(*nav);
    Fix f = fixes_->em(pb, cov, pose, static_cast<double>(e.header.stamp_ns) * 1e-9);
    publish_fix(e.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_EM, nullptr, f, pose, pb.norm(),
                std::atan2(pb.y(), pb.x()), std::atan2(pb.z(), pb.head<2>().norm()));
  }

  void publish_estimate() {
    DockEstimate e;
    {
      std::lock_guard lk(m_);
      // Published ahead to now from a copy: the filter itself stays at its last fix, so a
      // camera fix stamped a little earlier (processing latency) is still in sequence.
      DockTracker ahead = tracker_;
      ahead.predict(ctx_.clock().now_s());
      e = ahead.estimate();
    }
    auto msg = make_msg<m::DockEstimate>();
    msg->header.stamp_ns = ctx_.clock().now_ns();
    set_string(msg->header.frame_id, "ned");
    msg->valid = e.valid;
    for (int i = 0; i < 3; ++i) msg->position[i] = e.position[i], msg->velocity[i] = e.velocity[i];
    Eigen::Matrix3d pc = e.position_covariance();
    for (int i = 0; i < 9; ++i) msg->covariance[i] = pc(i / 3, i % 3);
    static const uint8_t src[] = {0, dockline_msgs_msg_dds__DockFix__SOURCE_FLS_ONLY, dockline_msgs_msg_dds__DockFix__SOURCE_FLS_FLC,
                                  dockline_msgs_msg_dds__DockFix__SOURCE_ARUCO, dockline_msgs_msg_dds__DockFix__SOURCE_EM};
    msg->last_source = src[static_cast<int>(e.last_source)];
    msg->age = e.age;
    msg->fixes_used = static_cast<uint32_t>(e.fixes_used);
    msg->fixes_rejected = static_cast<uint32_t>(e.fixes_rejected);
    msg->track_id = static_cast<uint32_t>(e.resets + 1);
    est_pub_->publish(std::move(msg));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::CameraRoi>> roi_pub_;
  std::shared_ptr<Publisher<m::DockFix>> fix_pub_;
  std::shared_ptr<Publisher<m::DockEstimate>> est_pub_;
  std::unique_ptr<FixBuilder> fixes_;
  std::mutex m_;
  std::shared_ptr<const m::NavState> nav_;
  std::shared_ptr<const m::LedDetections> leds_;
  std::optional<Intrinsics> intr_;
  VehicleMounts mounts_;
  int img_w_ = 0, img_h_ = 0;
  DockTracker tracker_;
  double last_precise_t_ = -1e9;  // [s] time of the last FLS-FLC, ArUco or EM fix
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::fusion

DOCKLINE_REGISTER_COMPONENT(dockline::fusion::FusionComponent, "fusion::Fusion",
                            "camera ROI from the sonar, FLS-only / FLS-FLC / ArUco dock fixes, tracked dock estimate")
