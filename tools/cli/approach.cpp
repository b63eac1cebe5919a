#include "approach.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dockline/base/error.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/sim/world.hpp"

namespace dockline::cli {

// ---------------------------------------------------------------------------------------
// The world.

struct Approach::Impl {
  explicit Impl(const ApproachConfig& c)
      : world(c.sc),
        fls(sim::fls_config_for(c.sc, c.fls)),
        builder(c.sc, geom),
        intr(sim::CameraIntrinsics::load(c.calibration)),
        cam(intr, geom, sim::camera_seed(c.sc)) {}
  DockGeometry geom;
  sim::World world;
  sim::FlsModel fls;
  sim::FlsSceneBuilder builder;
  sim::CameraIntrinsics intr;
  sim::CameraModel cam;
  sim::Setpoint sp;
  sim::FlsScene scene;
  cv::Mat ping, raw, frame;
  long k = 0;
  long sonar_every = 10, camera_every = 25;
  double max_t = 0;
  bool pending_frame = false;  // a frame is due at the same step as a ping
  Sample pending;
};

namespace {
constexpr double kDt = 0.01;  // [s] world step
}

Approach::Approach(const ApproachConfig& c0) : c_(c0) {
  if (!(c_.speed > 0) || !(c_.start > c_.stop)) throw Error("approach: start must exceed stop and speed be positive");
  // The approach line: from the scenario's start bearing, `start` m out, at its depth.
  sim::Scenario& sc = c_.sc;
  const Eigen::Vector2d dock = sc.dock_ne;
  Eigen::Vector2d dir = Eigen::Vector2d(sc.vehicle_start.x(), sc.vehicle_start.y()) - dock;
  if (dir.norm() < 1e-6) dir = {-1, 0};
  dir.normalize();
  const double depth = sc.vehicle_start.z();
  const Eigen::Vector2d p0 = dock + dir * c_.start;
  sc.vehicle_start = {p0.x(), p0.y(), depth};
  sc.vehicle_yaw = std::atan2(-dir.y(), -dir.x());
  c_.fls.seed = sim::sonar_seed(sc);
  impl_ = std::make_unique<Impl>(c_);
  auto& I = *impl_;
  I.sonar_every = std::max(1L, std::lround(1.0 / (c_.sonar_hz * kDt)));
  I.camera_every = std::max(1L, std::lround(1.0 / (c_.camera_hz * kDt)));
  const Eigen::Vector2d goal = dock + dir * (c_.stop - 0.5);
  I.sp.value = {goal.x(), goal.y(), depth, sc.vehicle_yaw};
  I.sp.max_speed = c_.speed;
  I.max_t = (c_.start - c_.stop) / c_.speed * 3 + 30;
}

Approach::~Approach() = default;

const std::vector<float>& Approach::beam_azimuths() const { return impl_->fls.beam_azimuths(); }
const std::vector<float>& Approach::bin_ranges() const { return impl_->fls.bin_ranges(); }
const sim::CameraIntrinsics& Approach::intrinsics() const { return impl_->intr; }

bool Approach::next(Sample& s) {
  auto& I = *impl_;
  if (I.pending_frame) {
    I.pending_frame = false;
    s = I.pending;
    return true;
  }
  for (;;) {
    if (I.k % 50 == 0) I.world.set_setpoint(I.sp);
    I.world.step(kDt);
    ++I.k;
    const double t = I.world.time();
    const auto& v = I.world.vehicle();
    const Eigen::Vector3d comp = I.world.component_position();
    const double hr = (comp.head<2>() - v.p.head<2>()).norm();
    if (hr < c_.stop || t > I.max_t) return false;
    const bool ping = I.k % I.sonar_every == 0, frame = c_.camera && I.k % I.camera_every == 0;
    if (!ping && !frame) continue;
    sim::WorldPoses w;
    w.vehicle_p = v.p;
    w.vehicle_rpy = {v.roll, v.pitch, v.yaw};
    w.component_p = comp;
    w.component_yaw = I.world.component_yaw();
    w.platform_p = I.world.platform_position();
    w.platform_rpy = {I.world.platform_roll(), I.world.platform_pitch(), I.world.component_yaw()};
    const auto nav = I.world.nav();
    Sample base;
    base.t = t;
    base.nav = {nav.p.x(), nav.p.y(), nav.depth, nav.roll, nav.pitch, nav.yaw};
    base.truth.component = comp;
    base.truth.sonar_range = (sim::sensor_to_world(w, c_.mounts.sonar).translation() - comp).norm();
    const auto cs = sim::build_camera_scene(c_.sc, I.geom, w, c_.mounts.camera);
    base.truth.T_cam_comp = cs.T_cam_comp;
    base.truth.camera_range = cs.T_cam_comp.translation().norm();
    if (frame) {
      I.cam.render(cs, static_cast<uint64_t>(I.k / I.camera_every), I.raw, c_.colour);
      if (c_.colour) cv::cvtColor(I.raw, I.frame, cv::COLOR_BayerBG2BGR);  // RGGB mosaic (ROS bayer_rggb8)
      else I.frame = I.raw;
      if (const char* dump = std::getenv("DOCKLINE_EVAL_DUMP"))  // calibration work: the frames as PNG
      {
        Eigen::Vector2d px(0, 0);
        I.intr.pinhole().project(cs.T_cam_comp.translation(), px);
        cv::Rect r(int(px.x()) - 600, int(px.y()) - 700, 1200, 1200);
        r &= cv::Rect(0, 0, I.frame.cols, I.frame.rows);
        cv::Mat crop;
        if (r.area() > 0) cv::resize(I.frame(r), crop, {}, 0.4, 0.4, cv::INTER_AREA);
        if (!crop.empty())
          cv::imwrite(std::string(dump) + "/frame_" + std::to_string(int(base.truth.camera_range * 10)) + ".png", crop);
      }
    }
    if (ping) {
      I.builder.build(w, c_.mounts.sonar, I.scene);
      I.fls.render(I.scene, static_cast<uint64_t>(I.k / I.sonar_every), I.ping);
      s = base;
      s.kind = Sample::Kind::Ping;
      s.data = &I.ping;
      if (frame) {
        I.pending = base;
        I.pending.kind = Sample::Kind::Frame;
        I.pending.data = &I.frame;
        I.pending_frame = true;
      }
      return true;
    }
    s = base;
    s.kind = Sample::Kind::Frame;
    s.data = &I.frame;
    return true;
  }
}

// ---------------------------------------------------------------------------------------
// The vehicle.


namespace {
fusion::FixConfig with_briefing(const PerceptionConfig& p, const sim::OperatorBriefing& b) {
  fusion::FixConfig c = p.fix;
  c.dock_depth = b.dock_depth;
  if (p.roi_depth_margin)
    c.depth_min = std::max(0.1, b.dock_depth - *p.roi_depth_margin), c.depth_max = b.dock_depth + *p.roi_depth_margin;
  return c;
}
}  // namespace

Perception::Perception(const PerceptionConfig& c, const PinholeCamera& cam, const sim::OperatorBriefing& b)
    : c_(c), cam_(cam), brief_(b), fixes_(with_briefing(c, b)), det_(c.fls), markers_(c.marker) {}

Perception::~Perception() = default;

PingResult Perception::ping(const cv::Mat& ping, const std::vector<float>& az, const std::vector<float>& ranges,
                            const fusion::NavPose& nav, double t) {
  PingResult out;
  det_.process(ping, az, ranges, {nav.north, nav.east, nav.yaw}, res_);
  // The dock: the detector's tracked object when it lies within the gate around the
  // briefed position, else the best-scoring other track inside the gate (as guidance gates).
  int pick = -1;
  for (std::size_t i = 0; i < res_.candidates.size(); ++i) {
    const auto& cd = res_.candidates[i];
    if (cd.track_id < 0) continue;
    const auto f = fixes_.fls_only({cd.range, cd.azimuth}, nav, t);
    if ((f.position.head<2>() - brief_.dock_ne).norm() > c_.gate) continue;
    if (pick < 0 || cd.is_tracked ||
        (!res_.candidates[static_cast<std::size_t>(pick)].is_tracked &&
         cd.score > res_.candidates[static_cast<std::size_t>(pick)].score))
      pick = static_cast<int>(i);
  }
  if (pick >= 0) {
    const auto& cd = res_.candidates[static_cast<std::size_t>(pick)];
    out.tracked = true;
    out.ret = {cd.range, cd.azimuth};
    out.fix = fixes_.fls_only(out.ret, nav, t);
    out.centre_range = fixes_.centre_range(cd.range, cd.range_extent);
    last_ret_ = out.ret, last_ret_t_ = t;
    last_centre_ = fusion::SonarReturn{out.centre_range, cd.azimuth};
    tracker_.update(*out.fix);
  }
  return out;
}

FrameResult Perception::frame(const cv::Mat& image, const fusion::NavPose& nav, double t) {
  FrameResult out;
  const int W = image.cols, H = image.rows;
  // The window: from a fresh sonar return, else from the estimate (the dock under the fan).
  std::optional<fusion::SonarReturn> ret;
  const bool fresh = last_ret_ && t - last_ret_t_ <= c_.sonar_max_age;
  if (fresh) ret = last_ret_;
  else if (auto e = estimate(t); e.valid) ret = fixes_.sonar_return_of(e.position, nav);
  if (c_.roi && ret) {
    // A return predicted from the estimate need not lie in the sonar's fan: depth bounds only.
    auto roi = fixes_.roi(*ret, nav.depth, cam_, W, H, fresh ? std::nullopt : std::optional<double>(M_PI / 3));
    if (roi.valid) out.roi = cv::Rect(roi.u_min, roi.v_min, roi.u_max - roi.u_min + 1, roi.v_max - roi.v_min + 1);
  }
  const bool search = !c_.roi || out.roi.has_value();
  if (search) {
    if (c_.led_width > 0 && c_.led_height > 0 && (c_.led_width != W || c_.led_height != H)) {
      // The paper's reduced processing size: the image scaled down, pixels mapped back.
      thread_local cv::Mat small;
      cv::resize(image, small, {c_.led_width, c_.led_height}, 0, 0, cv::INTER_AREA);
      const double sx = double(W) / c_.led_width, sy = double(H) / c_.led_height;
      std::optional<cv::Rect> r;
      if (out.roi) {
        const int x0 = int(std::floor(out.roi->x / sx)), y0 = int(std::floor(out.roi->y / sy));
        const int x1 = int(std::ceil((out.roi->x + out.roi->width) / sx)),
                  y1 = int(std::ceil((out.roi->y + out.roi->height) / sy));
        r = cv::Rect(x0, y0, std::max(1, x1 - x0), std::max(1, y1 - y0));
      }
      PinholeCamera k = cam_;
      k.fx /= sx, k.cx = (k.cx + 0.5) / sx - 0.5, k.fy /= sy, k.cy = (k.cy + 0.5) / sy - 0.5;
      k.width = c_.led_width, k.height = c_.led_height;
      out.leds = camera_detector::detect_leds(small, r, c_.led, k);
      for (auto& b : out.leds) {
        b.px = {(b.px.x + 0.5) * sx - 0.5, (b.px.y + 0.5) * sy - 0.5};
        b.area *= sx * sy;
        b.dir = camera_detector::pixel_direction(cam_, b.px);
      }
    } else {
      out.leds = camera_detector::detect_leds(image, out.roi, c_.led, cam_);
    }
  }
  if (fresh && !out.leds.empty()) {
    std::vector<Eigen::Vector2d> px;
    for (const auto& b : out.leds) px.emplace_back(b.px.x, b.px.y);
    out.fused = fixes_.fls_flc_best(*last_centre_, px, cam_, nav, t, &out.chosen, &out.fused_cam);
    if (out.fused) tracker_.update(*out.fused);
  }
  if (c_.aruco) {
    thread_local cv::Mat grey;
    if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else grey = image;
    auto found = markers_.detect(grey, std::nullopt);
    auto pose = camera_detector::estimate_dock_pose(found, geom_, cam_);
    if (pose.valid) {
      out.aruco = pose;
      out.aruco_fix = fixes_.aruco(pose.T_cam_comp.translation(), pose.covariance.topLeftCorner<3, 3>(), nav, t);
      tracker_.update(*out.aruco_fix);
    }
  }
  return out;
}

fusion::DockEstimate Perception::estimate(double t) {
  tracker_.predict(t);
  return tracker_.estimate();
}

// ---------------------------------------------------------------------------------------
// Scoring.

double ray_miss_distance(const PinholeCamera& cam, const cv::Point2d& px, const Truth& t, const DockGeometry& g) {
  const Eigen::Vector3d ray = cam.ray(px.x, px.y).normalized();
  const Eigen::Vector3d a = t.T_cam_comp * Eigen::Vector3d(0, 0, g.buoy_z - g.buoy_diameter / 2);
  const Eigen::Vector3d b = t.T_cam_comp * Eigen::Vector3d(0, 0, g.magnet_z);
  // Closest approach of the ray {s·ray, s > 0} to the segment a..b.
  double best = 1e9;
  for (int i = 0; i <= 40; ++i) {
    const Eigen::Vector3d p = a + (b - a) * (i / 40.0);
    const double s = std::max(0.0, p.dot(ray));
    best = std::min(best, (p - s * ray).norm());
  }
  return best;
}

void print_bins(const Score& sc) {
  std::printf("%9s %6s %8s %7s %8s %9s\n", "range_m", "pings", "fls_ok%", "frames", "led_ok%", "aruco_ok%");
  std::map<int, int> keys;
  for (auto* m : {&sc.fls, &sc.led, &sc.aruco})
    for (auto& [k, c] : *m) keys[k] = 1;
  auto pct = [](const std::map<int, Score::Counts>& m, int k, int* n) {
    auto it = m.find(k);
    *n = it == m.end() ? 0 : it->second.n;
    return it == m.end() || it->second.n == 0 ? NAN : 100.0 * it->second.ok / it->second.n;
  };
  for (auto& [k, one] : keys) {
    int np, nf, na;
    const double f = pct(sc.fls, k, &np), l = pct(sc.led, k, &nf), a = pct(sc.aruco, k, &na);
    std::printf("%9.1f %6d %8.0f %7d %8.0f %9.0f\n", k / 100.0, np, f, nf, l, a);
  }
}

int range_bin(double r) {
  double edge;
  if (r < 10) edge = std::floor(r / 0.5) * 0.5 + 0.5;
  else if (r < 30) edge = std::floor(r / 2.5) * 2.5 + 2.5;
  else edge = std::floor(r / 5) * 5 + 5;
  return static_cast<int>(std::lround(edge * 100));
}

void Score::ping(const PingResult& r, const Sample& s) {
  auto& b = fls[range_bin(s.truth.sonar_range)];
  ++b.n;
  static const bool trace = std::getenv("DOCKLINE_EVAL_TRACE") != nullptr;
  if (trace && std::lround(s.t * 10) % 10 == 0)
    std::fprintf(stderr, "t=%.1f sonar_r=%.1f tracked=%d fix=[%.1f %.1f] truth=[%.1f %.1f]\n", s.t, s.truth.sonar_range,
                 int(r.tracked), r.fix ? r.fix->position.x() : NAN, r.fix ? r.fix->position.y() : NAN,
                 s.truth.component.x(), s.truth.component.y());
  if (!r.fix) return;
  const double herr = (r.fix->position.head<2>() - s.truth.component.head<2>()).norm();
  if (herr < 1.0) ++b.ok;
  else ++false_fls_only;
}

void Score::frame(const FrameResult& r, const Sample& s, const PinholeCamera& cam, const DockGeometry& g) {
  const Eigen::Vector3d truth_cam = s.truth.T_cam_comp.translation();
  auto& lb = led[range_bin(s.truth.camera_range)];
  ++lb.n;
  static const bool trace = std::getenv("DOCKLINE_EVAL_TRACE") != nullptr;
  if (trace) {
    Eigen::Vector2d tp(NAN, NAN);
    cam.project(truth_cam, tp);
    std::fprintf(stderr, "frame t=%.1f cam_r=%.1f truth_px=[%.0f %.0f] roi=[%d %d %d %d] leds=%zu", s.t, s.truth.camera_range,
                 tp.x(), tp.y(), r.roi ? r.roi->x : -1, r.roi ? r.roi->y : -1, r.roi ? r.roi->width : -1,
                 r.roi ? r.roi->height : -1, r.leds.size());
    for (std::size_t i = 0; i < std::min<std::size_t>(3, r.leds.size()); ++i)
      std::fprintf(stderr, " [%.0f %.0f a=%.0f s=%.2f miss=%.2f]", r.leds[i].px.x, r.leds[i].px.y, r.leds[i].area,
                   r.leds[i].score, ray_miss_distance(cam, r.leds[i].px, s.truth, g));
    std::fprintf(stderr, " chosen=%d aruco=%d", r.chosen, int(r.aruco.has_value()));
    if (r.fused)
      std::fprintf(stderr, " fused_cam=[%.2f %.2f %.2f] truth_cam=[%.2f %.2f %.2f]", r.fused_cam.x(), r.fused_cam.y(),
                   r.fused_cam.z(), truth_cam.x(), truth_cam.y(), truth_cam.z());
    std::fprintf(stderr, "\n");
  }
  if (!r.leds.empty()) {
    const auto& b = r.leds[static_cast<std::size_t>(std::max(0, r.chosen))];
    if (ray_miss_distance(cam, b.px, s.truth, g) < 0.3) ++lb.ok;
    else ++false_leds;
  }
  if (r.fused) {
    ++fused_fixes;
    const double e = (r.fused->position - s.truth.component).norm();
    fused_err.push_back(e);
    if (e > 1.0) ++false_fixes;
    if (r.aruco) fused_vs_aruco.push_back((r.fused_cam - r.aruco->T_cam_comp.translation()).norm());
  }
  auto& ab = aruco[range_bin(s.truth.camera_range)];
  ++ab.n;
  if (r.aruco) {
    const double e = (r.aruco->T_cam_comp.translation() - truth_cam).norm();
    if (e < 0.1) ++ab.ok;
    aruco_err.push_back(e);
    if (r.aruco_fix && (r.aruco_fix->position - s.truth.component).norm() > 1.0) ++false_fixes;
  }
}

void Score::estimate(const fusion::DockEstimate& e, const Sample& s) {
  if (e.valid && s.truth.camera_range <= 10.0) tracker_err.push_back((e.position - s.truth.component).norm());
}

double Score::reach(const std::map<int, Counts>& bins) {
  double r = 0;
  for (const auto& [edge, c] : bins)
    if (c.n >= 2 && 2 * c.ok >= c.n) r = std::max(r, edge / 100.0);
  return r;
}

double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace dockline::cli
