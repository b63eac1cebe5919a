// eval perception: the vehicle's perception pipeline (dockline's settings) on a straight
// approach at constant depth in the SIL world, every detector on every sample, scored
// against the simulator's ground truth. The pipeline sees only the sensors, the
// navigation and the operator's briefing (approach.hpp). Prints a table per range bin,
// what the software believed beside the truth, and one key=value line.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/core.hpp>

#include "approach.hpp"
#include "cli.hpp"
#include "dockline/base/error.hpp"

namespace dockline::cli {


int eval_perception(Args& a) {
  std::string scenario = a.option("--scenario").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/scenarios/default.yaml");
  std::string calib = a.option("--calibration").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/calibration/manta_g917.yaml");
  auto seed = a.option("--seed");
  auto start_opt = a.option("--start");
  double speed = a.number("--speed", 1.0, 0.1, 1.5);
  a.no_more_options();
  cv::setNumThreads(1);
  ApproachConfig ac;
  ac.sc = sim::load_scenario(scenario);
  if (seed) ac.sc.seed = std::stoull(*seed);
  const double own_start = (Eigen::Vector2d(ac.sc.vehicle_start.x(), ac.sc.vehicle_start.y()) - ac.sc.dock_ne).norm();
  ac.start = start_opt ? std::stod(*start_opt) : own_start;
  if (!(ac.start >= 3 && ac.start <= 200)) throw Error("--start: expected 3..200 m, got " + fmt("%g", ac.start));
  ac.speed = speed;
  ac.calibration = calib;
  ac.mounts = load_vehicle_mounts(std::string(DOCKLINE_SOURCE_DIR) + "/config/vehicle.yaml");
  Approach world(ac);
  const PinholeCamera cam = world.intrinsics().pinhole();
  const sim::OperatorBriefing brief = sim::operator_briefing(ac.sc);

  PerceptionConfig pc;
  pc.name = "dockline";
  pc.fix.mounts = ac.mounts;
  pc.fix.fls_half_aperture = 25 * M_PI / 180;  // the fan reaches 15° below level (5° tilt + 10°); margin for pitch
  Perception vehicle(pc, cam, brief);
  // The same LED search without the window: what surface light does to the fixes (Fig. 12b).
  PerceptionConfig nc = pc;
  nc.roi = false, nc.aruco = false;
  Perception no_roi(nc, cam, brief);

  Score score, score_no_roi;
  const DockGeometry geom;
  Sample s;
  Eigen::Vector3d last_est = Eigen::Vector3d::Constant(NAN), last_truth = Eigen::Vector3d::Zero();
  while (world.next(s)) {
    if (s.kind == Sample::Kind::Ping) {
      score.ping(vehicle.ping(*s.data, world.beam_azimuths(), world.bin_ranges(), s.nav, s.t), s);
      no_roi.ping(*s.data, world.beam_azimuths(), world.bin_ranges(), s.nav, s.t);
      const auto e = vehicle.estimate(s.t);
      score.estimate(e, s);
      if (e.valid) last_est = e.position;
      last_truth = s.truth.component;
      if (std::getenv("DOCKLINE_EVAL_TRACE") && std::lround(s.t * 10) % 10 == 0)
        std::fprintf(stderr, "t=%.1f sonar_r=%.1f est=[%.2f %.2f %.2f] valid=%d truth=[%.2f %.2f %.2f]\n", s.t,
                     s.truth.sonar_range, e.position.x(), e.position.y(), e.position.z(), e.valid,
                     s.truth.component.x(), s.truth.component.y(), s.truth.component.z());
    } else {
      score.frame(vehicle.frame(*s.data, s.nav, s.t), s, cam, geom);
      score_no_roi.frame(no_roi.frame(*s.data, s.nav, s.t), s, cam, geom);
    }
  }
  print_bins(score);
  std::printf("briefing: dock believed at [%.2f %.2f] depth %.2f m; truth [%.2f %.2f] depth %.2f m\n", brief.dock_ne.x(),
              brief.dock_ne.y(), brief.dock_depth, ac.sc.dock_ne.x(), ac.sc.dock_ne.y(), ac.sc.component_depth);
  std::printf("final estimate: [%.2f %.2f %.2f]; truth [%.2f %.2f %.2f]\n", last_est.x(), last_est.y(), last_est.z(),
              last_truth.x(), last_truth.y(), last_truth.z());
  std::printf("eval-perception fls_range_m=%.1f led_range_m=%.1f aruco_range_m=%.1f fused_fixes=%d fused_err_p50_m=%.3f "
              "fused_vs_aruco_p50_m=%.3f aruco_err_p50_m=%.3f tracker_err_p50_m=%.3f false_dock_fixes=%d "
              "false_dock_fixes_no_roi=%d false_fls_only_fixes=%d\n",
              Score::reach(score.fls), Score::reach(score.led), Score::reach(score.aruco), score.fused_fixes,
              median(score.fused_err), median(score.fused_vs_aruco), median(score.aruco_err), median(score.tracker_err),
              score.false_fixes, score_no_roi.false_fixes, score.false_fls_only);
  return 0;
}

int cmd_eval(Args a) {
  const std::string what = a.rest().empty() ? "" : a.rest()[0];
  if (what != "perception" && what != "winch" && what != "table3")
    throw Error("usage: dockline eval perception [--scenario F] [--seed N] [--start M] [--speed MPS]\n"
                "       dockline eval table3 [--seed N] [--rows pool,sea]\n"
                "       dockline eval winch [--sensors pressure|pressure+imu] [--hs M] [--tp S] [--duration S] [--seed N]");
  a.rest().erase(a.rest().begin());
  if (what == "winch") return eval_winch(a);
  if (what == "table3") return eval_table3(a);
  return eval_perception(a);
}

}  // namespace dockline::cli
