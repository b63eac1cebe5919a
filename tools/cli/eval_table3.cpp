// eval table3: the pool and sea rows of the paper's Table 3 (§5.2-5.3), measured in the
// calibrated SIL worlds config/scenarios/pool.yaml and sea.yaml with the paper's geometry
// and settings, beside the paper's figures. Then dockline's own settings on the same sea.
//
// Detection range = the farthest range bin (the sensor's true distance to the docking
// component) in which the detector found the dock in at least half of its samples, on a
// straight approach at constant depth, every detector running on every sample.
//
// The paper's settings, as we read them (README "Table 3"):
//   pool: sonar range setting 10 m (Fig. 19a shows 6 m; Table 3's 8 m needs more); the LED
//     search on the image scaled to 196 x 136 px (§5.2 "136 by 196"), inside the FLS window
//     with the deployment depth limits (eq. 16); ArUco on the full 3384 x 2710 frame (a
//     12 cm marker is 4 px wide at 3 m in a 196 px image: no decoder reads that).
//   sea, actual: sonar range 60 m (well beyond 25 m, so the figure is the world's), the LED
//     search as in the pool.
//   sea, after the enhancement: the LED search on the full 3384 x 2710 frame, in a window
//     bounded by the briefed dock depth ± 1 m (§5.3).
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "approach.hpp"
#include "cli.hpp"
#include "dockline/base/error.hpp"

namespace dockline::cli {

namespace {

struct Figure {
  std::string key;
  double paper;
  double measured = NAN;
};

PerceptionConfig paper_low_res(const VehicleMounts& m, double sonar_range) {
  PerceptionConfig p;
  p.fls.max_range = sonar_range;
  p.fix.mounts = m;
  p.fix.fls_half_aperture = 25 * M_PI / 180;  // the fan reaches 15° below level (5° tilt + 10°); margin for pitch
  p.led_width = 196, p.led_height = 136;
  // The detector's own pixel thresholds (min area 20 px², opening radius 1 px) on the
  // smaller image: they are what ends the paper's light detection near 4 m.
  return p;
}

// One straight approach in `scenario`, the pipelines side by side on the same samples.
std::vector<Score> approach(const std::string& scenario, std::optional<uint64_t> seed, double sonar_range, int bins,
                            const std::vector<PerceptionConfig>& pipes, const VehicleMounts& mounts, double speed,
                            sim::OperatorBriefing* brief_out, sim::Scenario* sc_out, bool camera, double start) {
  ApproachConfig ac;
  ac.sc = sim::load_scenario(scenario);
  if (seed) ac.sc.seed = *seed;
  ac.start = start > 0 ? start
                      : (Eigen::Vector2d(ac.sc.vehicle_start.x(), ac.sc.vehicle_start.y()) - ac.sc.dock_ne).norm();
  ac.speed = speed;
  ac.camera_hz = 8;  // 8 frames per 0.5 m bin at 0.5 m/s
  ac.fls.max_range = sonar_range;
  ac.fls.bins = bins;
  ac.calibration = std::string(DOCKLINE_SOURCE_DIR) + "/config/calibration/manta_g917.yaml";
  ac.mounts = mounts;
  ac.camera = camera;
  Approach world(ac);
  const PinholeCamera cam = world.intrinsics().pinhole();
  const sim::OperatorBriefing brief = sim::operator_briefing(ac.sc);
  if (brief_out) *brief_out = brief;
  if (sc_out) *sc_out = ac.sc;
  std::vector<std::unique_ptr<Perception>> p;
  for (const auto& c : pipes) p.push_back(std::make_unique<Perception>(c, cam, brief));
  std::vector<Score> out(pipes.size());
  const DockGeometry geom;
  Sample s;
  while (world.next(s))
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (s.kind == Sample::Kind::Ping) {
        out[i].ping(p[i]->ping(*s.data, world.beam_azimuths(), world.bin_ranges(), s.nav, s.t), s);
        out[i].estimate(p[i]->estimate(s.t), s);
      } else {
        out[i].frame(p[i]->frame(*s.data, s.nav, s.t), s, cam, geom);
      }
    }
  return out;
}

PerceptionConfig depth_bounded(PerceptionConfig p, double margin) {
  p.roi_depth_margin = margin;
  return p;
}
}  // namespace

int eval_table3(Args& a) {
  auto seed_s = a.option("--seed");
  const std::string rows = a.option("--rows").value_or("pool,sea");
  const double speed = a.number("--speed", 0.5, 0.1, 1.5);
  const bool sonar_only = a.flag("--sonar-only");
  const bool show_bins = a.flag("--bins");  // the per-bin table of every pipeline
  // Calibration work: a shorter approach (the FLS figures then mean nothing).
  const double start = a.number("--start", 0, 0, 200);
  const std::string dir = std::string(DOCKLINE_SOURCE_DIR) + "/config/scenarios/";
  const std::string pool_file = a.option("--pool").value_or(dir + "pool.yaml");
  const std::string sea_file = a.option("--sea").value_or(dir + "sea.yaml");  // calibration work: the FLS figures alone, fast
  a.no_more_options();
  cv::setNumThreads(1);
  std::optional<uint64_t> seed;
  if (seed_s) seed = std::stoull(*seed_s);
  const bool pool = rows.find("pool") != std::string::npos, sea = rows.find("sea") != std::string::npos;
  if (!pool && !sea) throw Error("--rows: expected pool, sea or pool,sea; got '" + rows + "'");
  const VehicleMounts mounts = load_vehicle_mounts(std::string(DOCKLINE_SOURCE_DIR) + "/config/vehicle.yaml");

  std::vector<Figure> figs{{"pool_fls_m", 8},      {"pool_light_m", 4}, {"pool_aruco_m", 3},
                           {"sea_fls_m", 25},      {"sea_light_m", 4},  {"sea_aruco_m", 2.5},
                           {"sea_enh_light_m", 5.5}, {"sea_enh_aruco_m", 2.5}};
  auto set = [&](const std::string& k, double v) {
    for (auto& f : figs)
      if (f.key == k) f.measured = v;
  };
  std::vector<std::string> notes;
  std::string dockline_line;
  if (pool) {
    sim::Scenario sc;
    sim::OperatorBriefing b;
    auto s = approach(pool_file, seed, 10.0, 400, {paper_low_res(mounts, 10.0)}, mounts, speed, &b, &sc, !sonar_only, start);
    if (show_bins) std::printf("pool (paper's settings)\n"), print_bins(s[0]);
    set("pool_fls_m", Score::reach(s[0].fls));
    set("pool_light_m", Score::reach(s[0].led));
    set("pool_aruco_m", Score::reach(s[0].aruco));
    notes.push_back(fmt("pool: AUV %.1f m", sc.vehicle_start.z()) + fmt(", dock %.1f m", sc.component_depth) +
                    fmt(", approach from %.1f m (as far as the pool allows)", (sc.vehicle_start.head<2>() - sc.dock_ne).norm()) +
                    fmt("; false dock fixes %.0f", s[0].false_fixes) + fmt(", false LED picks %.0f", s[0].false_leds));
  }
  if (sea) {
    sim::Scenario sc;
    sim::OperatorBriefing b;
    auto actual = paper_low_res(mounts, 60.0);
    auto enhanced = depth_bounded(actual, 1.0);
    enhanced.led_width = enhanced.led_height = 0;
    enhanced.aruco = false;  // the enhancement changed the LED search only: the same ArUco on the same frames
    // dockline's own settings: the full frame, the depth-bounded window, and an LED
    // threshold set from the auto-exposed water (89 DN) rather than near saturation.
    auto own = depth_bounded(actual, 1.0);
    own.led_width = own.led_height = 0;
    own.led.v_min = 150, own.led.v_saturated = 250;
    auto own_noroi = own;
    own_noroi.roi = false, own_noroi.aruco = false;
    auto s = approach(sea_file, seed, 60.0, 1000, {actual, enhanced, own, own_noroi}, mounts, speed, &b, &sc,
                      !sonar_only, start);
    dockline_line = "table3-dockline sea_fls_m=" + fmt("%.1f", Score::reach(s[2].fls)) +
                    " sea_light_m=" + fmt("%.1f", Score::reach(s[2].led)) +
                    " sea_aruco_m=" + fmt("%.1f", Score::reach(s[2].aruco)) +
                    " false_dock_fixes=" + fmt("%.0f", s[2].false_fixes) +
                    " sea_light_noroi_m=" + fmt("%.1f", Score::reach(s[3].led)) +
                    " false_dock_fixes_noroi=" + fmt("%.0f", s[3].false_fixes) +
                    " false_led_picks_noroi=" + fmt("%.0f", s[3].false_leds);
    if (show_bins) std::printf("sea, dockline\n"), print_bins(s[2]), std::printf("sea, dockline without the window\n"), print_bins(s[3]);
    if (show_bins) std::printf("sea, actual\n"), print_bins(s[0]), std::printf("sea, enhanced\n"), print_bins(s[1]);
    set("sea_fls_m", Score::reach(s[0].fls));
    set("sea_light_m", Score::reach(s[0].led));
    set("sea_aruco_m", Score::reach(s[0].aruco));
    set("sea_enh_light_m", Score::reach(s[1].led));
    set("sea_enh_aruco_m", Score::reach(s[0].aruco));
    notes.push_back(fmt("sea: AUV %.1f m", sc.vehicle_start.z()) + fmt(", dock %.1f m", sc.component_depth) +
                    fmt(" (briefed %.2f m)", b.dock_depth) + fmt("; false dock fixes actual %.0f", s[0].false_fixes) +
                    fmt(", enhanced %.0f", s[1].false_fixes) + fmt("; false LED picks actual %.0f", s[0].false_leds) +
                    fmt(", enhanced %.0f", s[1].false_leds));
  }
  std::printf("%-16s %8s %10s %8s\n", "figure", "paper_m", "measured_m", "within");
  for (auto& f : figs) {
    if (std::isnan(f.measured)) continue;
    const bool ok = std::abs(f.measured - f.paper) <= 0.25 * f.paper + 1e-9;
    std::printf("%-16s %8.1f %10.1f %8s\n", f.key.c_str(), f.paper, f.measured, ok ? "yes" : "NO");
  }
  for (auto& n : notes) std::printf("%s\n", n.c_str());
  if (!dockline_line.empty()) std::printf("%s\n", dockline_line.c_str());
  std::ostringstream line;
  line << "table3";
  for (auto& f : figs) line << ' ' << f.key << '=' << (std::isnan(f.measured) ? std::string("nan") : fmt("%.1f", f.measured));
  std::printf("%s\n", line.str().c_str());
  return 0;
}

}  // namespace dockline::cli
