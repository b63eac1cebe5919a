// fusion::Fusion: the camera ROI from the sonar (eq. 14-16), dock fixes from the
// sonar alone (depth assumed), sonar + camera (eq. 12-13, general mount) and ArUco,
// and the tracked dock estimate at a fixed rate.
#include <cmath>
#include <mutex>

#include <Eigen/Geometry>

#include "dockline/core/component.hpp"
#include "dockline/fusion/dock_tracker.hpp"
#include "dockline/fusion/fusion.hpp"
#include "dockline/topics.hpp"

namespace dockline::fusion {

namespace m = topics::m;
constexpr double kDeg = M_PI / 180.0;

class FusionComponent : public Component {
 public:
  static ParamSchema schema() {
    return ParamSchema()
        .add_doubles("sonar_mount_xyz", std::vector<double>{0.9, 0.0, 0.05}, "m", "sonar position in the body frame")
        .read_only()
        .add_double("sonar_tilt_deg", 5.0, "deg", "sonar downward tilt").range(-45, 45).read_only()
        .add_doubles("camera_mount_xyz", std::vector<double>{0.95, 0.0, 0.10}, "m", "camera position in the body frame")
        .read_only()
        .add_double("camera_tilt_deg", 0.0, "deg", "camera downward tilt").range(-60, 60).read_only()
        .add_double("dock_depth", 2.5, "m", "expected depth of the docking component (FLS-only fixes)").range(0, 200)
        .add_double("depth_min", 0.5, "m", "shallowest deployment depth of the component (ROI, eq. 16)").range(0, 200)
        .add_double("depth_max", 6.0, "m", "deepest deployment depth of the component (ROI, eq. 16)").range(0, 200)
        .add_double("roi_half_width", 0.6, "m", "half width w of the ROI window (eq. 14)").range(0.01, 10)
        .add_double("fls_half_aperture_deg", 10.0, "deg", "FLS vertical half aperture (eq. 16)").range(1, 45).read_only()
        .add_double("registration_tol_deg", 3.0, "deg", "|theta_c - theta_s| accepted as the same object").range(0.1, 30)
        .add_double("led_max_age", 0.6, "s", "LED detections older than this are not fused with a ping").range(0, 10)
        .add_double("sigma_range", 0.05, "m", "sonar range noise").range(0.001, 10)
        .add_double("sigma_azimuth_deg", 0.5, "deg", "sonar azimuth noise").range(0.01, 20)
        .add_double("sigma_pixel", 3.0, "px", "LED centroid noise").range(0.1, 100)
        .add_double("estimate_rate", 10.0, "Hz", "dock/estimate publication rate").range(0.5, 100).read_only();
  }

  explicit FusionComponent(Context& ctx)
      : ctx_(ctx),
        roi_pub_(ctx.publisher(topics::kCameraRoi)),
        fix_pub_(ctx.publisher(topics::kDockFix)),
        est_pub_(ctx.publisher(topics::kDockEstimate)) {
    auto& p = ctx.params();
    auto v3 = [&](const char* k) {
      auto v = p.get<std::vector<double>>(k);
      if (v.size() != 3) throw Error(std::string(k) + " needs 3 values [x, y, z]");
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    // Mounts -> sensor frames in the body; extrinsics sonar -> camera (eq. 7-9, any rotation).
    const Eigen::Matrix3d R_b_s = Eigen::AngleAxisd(-p.get<double>("sonar_tilt_deg") * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Eigen::Matrix3d opt;  // optical axes in a forward sensor frame: x_c = y, y_c = z, z_c = x
    opt << 0, 0, 1, 1, 0, 0, 0, 1, 0;
    const Eigen::Matrix3d R_b_c =
        Eigen::AngleAxisd(-p.get<double>("camera_tilt_deg") * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix() * opt;
    cam_mount_.R_b_c = R_b_c;
    cam_mount_.t_b_c = v3("camera_mount_xyz");
    sonar_t_b_ = v3("sonar_mount_xyz");
    R_b_s_ = R_b_s;
    ext_.R_s_c = R_b_c.transpose() * R_b_s;
    ext_.t_s_c = R_b_c.transpose() * (sonar_t_b_ - cam_mount_.t_b_c);
    ctx.subscribe(topics::kNavState, [this](const MsgPtr<m::NavState>& n) {
      std::lock_guard lk(m_);
      nav_ = n;
    });
    ctx.subscribe(topics::kCameraInfo, [this](const MsgPtr<m::CameraInfo>& ci) {
      std::lock_guard lk(m_);
      intr_ = Intrinsics{ci->k[0], ci->k[4], ci->k[2], ci->k[5]};
      img_w_ = static_cast<int>(ci->width), img_h_ = static_cast<int>(ci->height);
    });
    ctx.subscribe(topics::kLedDetections, [this](const MsgPtr<m::LedDetections>& l) {
      std::lock_guard lk(m_);
      leds_ = l;
    });
    ctx.subscribe(topics::kMarkerDetections, [this](const MsgPtr<m::MarkerDetections>& md) { on_markers(*md); });
    ctx.subscribe(topics::kSonarDetections, [this](const MsgPtr<m::SonarDetections>& d) { on_sonar(*d); });
    timer_ = ctx.timer(1.0 / p.get<double>("estimate_rate"), [this] { publish_estimate(); });
  }

 private:
  static NavPose pose_of(const m::NavState& n) { return {n.north, n.east, n.depth, n.roll, n.pitch, n.yaw}; }

  void publish_fix(int64_t stamp, uint8_t source, const Eigen::Vector3d* p_cam, const Eigen::Vector3d& p_ned,
                   const Eigen::Matrix3d& cov, const NavPose& nav, double r, double az, double el, FixSource fs) {
    auto f = make_msg<m::DockFix>();
    f->header.stamp_ns = stamp;
    set_string(f->header.frame_id, "ned");
    f->source = source;
    Eigen::Vector3d body = body_to_ned_rotation(nav).transpose() * (p_ned - Eigen::Vector3d(nav.north, nav.east, nav.depth));
    for (int i = 0; i < 3; ++i) {
      if (p_cam) f->position_camera[i] = (*p_cam)[i];
      f->position_body[i] = body[i];
      f->position_ned[i] = p_ned[i];
    }
    for (int i = 0; i < 9; ++i) f->covariance_ned[i] = cov(i / 3, i % 3);
    f->depth_assumed = fs == FixSource::FlsOnly;
    f->range = r, f->azimuth = az, f->elevation = el;
    fix_pub_->publish(std::move(f));
    Fix fx{static_cast<double>(stamp) * 1e-9, p_ned, cov, fs};
    std::lock_guard lk(m_);
    tracker_.update(fx);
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
    auto& p = ctx_.params();
    const NavPose pose = pose_of(*nav);
    const SonarReturn s{best->range, best->azimuth};
    // ROI for the camera detector (eq. 14-16).
    if (K) {
      Roi roi = compute_roi(s.range, s.azimuth, nav->depth, p.get<double>("depth_min"), p.get<double>("depth_max"),
                            p.get<double>("roi_half_width"), p.get<double>("fls_half_aperture_deg") * kDeg, *K, ext_, w, h);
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
    // FLS-FLC (eq. 12-13, general mount) when a fresh LED blob registers with the sonar return.
    if (K && leds && !seq_view(leds->detections).empty() &&
        std::abs(static_cast<double>(d.header.stamp_ns - leds->header.stamp_ns)) * 1e-9 <= p.get<double>("led_max_age")) {
      const auto& led = seq_view(leds->detections)[0];
      if (auto pc = fuse_general(s, led.u, led.v, *K, ext_)) {
        if (registered(sonar_azimuth_of(*pc, ext_), s.azimuth, p.get<double>("registration_tol_deg") * kDeg)) {
          SensorNoise n{p.get<double>("sigma_range"), p.get<double>("sigma_azimuth_deg") * kDeg,
                        p.get<double>("sigma_pixel"), p.get<double>("sigma_pixel")};
          auto cov_c = fused_covariance(s, led.u, led.v, *K, ext_, n, FusionMethod::General);
          Eigen::Vector3d ned = camera_to_ned(*pc, cam_mount_, pose);
          Eigen::Matrix3d cov = cov_c ? camera_cov_to_ned(*cov_c, cam_mount_, pose) : Eigen::Matrix3d::Identity() * 0.01;
          publish_fix(d.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_FLS_FLC, &*pc, ned, cov, pose, s.range,
                      s.azimuth, led.elevation, FixSource::FlsFlc);
          return;
        }
      }
    }
    // FLS only: range and azimuth, the component's depth assumed (large vertical variance).
    const Eigen::Vector3d sonar_ned = body_to_ned(sonar_t_b_, pose);
    const double dz = p.get<double>("dock_depth") - sonar_ned.z();
    const double horiz = std::sqrt(std::max(0.0, s.range * s.range - dz * dz));
    const double bearing = pose.yaw + s.azimuth;
    Eigen::Vector3d ned(sonar_ned.x() + horiz * std::cos(bearing), sonar_ned.y() + horiz * std::sin(bearing),
                        p.get<double>("dock_depth"));
    const double sr = p.get<double>("sigma_range"), sa = p.get<double>("sigma_azimuth_deg") * kDeg * horiz;
    Eigen::Matrix3d Rh = Eigen::AngleAxisd(bearing, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Matrix3d cov = Rh * Eigen::Vector3d(sr * sr, sa * sa, 4.0).asDiagonal() * Rh.transpose();
    publish_fix(d.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_FLS_ONLY, nullptr, ned, cov, pose, s.range,
                s.azimuth, std::atan2(dz, horiz), FixSource::FlsOnly);
  }

  void on_markers(const m::MarkerDetections& md) {
    if (!md.pose_valid) return;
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
    cov_c += Eigen::Matrix3d::Identity() * 1e-4;  // 1 cm floor: marker layout and calibration errors
    publish_fix(md.header.stamp_ns, dockline_msgs_msg_dds__DockFix__SOURCE_ARUCO, &pc, camera_to_ned(pc, cam_mount_, pose),
                camera_cov_to_ned(cov_c, cam_mount_, pose), pose, pc.norm(), std::atan2(pc.x(), pc.z()),
                std::atan2(pc.y(), pc.z()), FixSource::Aruco);
  }

  void publish_estimate() {
    DockEstimate e;
    {
      std::lock_guard lk(m_);
      tracker_.predict(ctx_.clock().now_s());
      e = tracker_.estimate();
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
  Extrinsics ext_;
  Mount cam_mount_;
  Eigen::Vector3d sonar_t_b_;
  Eigen::Matrix3d R_b_s_;
  std::mutex m_;
  std::shared_ptr<const m::NavState> nav_;
  std::shared_ptr<const m::LedDetections> leds_;
  std::optional<Intrinsics> intr_;
  int img_w_ = 0, img_h_ = 0;
  DockTracker tracker_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::fusion

DOCKLINE_REGISTER_COMPONENT(dockline::fusion::FusionComponent, "fusion::Fusion",
                            "camera ROI from the sonar, FLS-only / FLS-FLC / ArUco dock fixes, tracked dock estimate")
