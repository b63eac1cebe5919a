// dockline mission run, guidance graph: the SIL docking mission as the main job (its
// campaigns, `mission montecarlo | merge`, are in cmd_montecarlo.cpp). `mission run`
// launches bringup/sim.launch.yaml (simulator, simulated camera, vehicle and dock
// computers as separate processes), briefs the vehicle with the operator's believed dock
// position (sim::operator_briefing: off the truth by errors drawn from the seed), starts
// the mission over DDS, watches it against the ground truth and writes a report. The
// verdict (mission_verdict.hpp) needs the guidance's own conclusion and the truth to agree.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "cli.hpp"
#include "dockline/bringup/launch.hpp"
#include "dockline/bringup/spawn.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/executor.hpp"
#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/guidance/docking_sequence.hpp"
#include "dockline/sim/briefing.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/topics.hpp"
#include "fault.hpp"
#include "mission.hpp"
#include "mission_verdict.hpp"
#include "plot_trajectory.hpp"

namespace fs = std::filesystem;

namespace dockline::cli {

namespace m = topics::m;
using guidance::State;

std::atomic<bool> g_interrupted{false};

namespace {

std::string tail_of(const std::string& path, size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "  " + all[i] + "\n";
  return out;
}

struct MissionOptions {
  std::string scenario;
  std::optional<uint64_t> seed;
  // Lockstep (the default): the world waits for every process each step, runs as fast as
  // the machine allows (speed 0) or at most `speed`, and guidance starts by itself
  // (autostart), so a seed gives the same mission. Open loop: paced at `speed`, START sent.
  bool lockstep = true;
  double speed = 0.0;
  std::string report;
  double timeout_s = 0;  // wall; 0: from the scenario's duration
  bool quiet = false;
  bool dry_run = false;  // brief and print the launch, start nothing
  // The sonar backend: sim (rendered in the driver's process) or oculus (the driver's
  // Oculus backend over TCP to the simulator's Oculus server, sim::OculusServer).
  std::string sonar = "sim";
  bool hardware_roi = true;  // the camera driver moves the camera's window to fusion's ROI
  std::optional<Fault> fault;  // one fault injected during the run (fault.hpp)
  // Attach: watch and judge a system that was launched elsewhere (tools/systest.sh: the
  // world, vehicle and dock in containers of their own) instead of launching it.
  bool attach = false;
  // The radio's state by the scenario's comms model (the truth's vehicle depth against
  // comms.surface_depth): "up" or "down", rewritten on each change, for whoever cuts a
  // real link (tools/systest.sh cuts the vehicle's WiFi with it). "": not written.
  std::string radio_file;
};

}  // namespace

// Rewrites the scenario with overrides (seed, Monte Carlo draws) into the report folder.
std::string derived_scenario(const std::string& src, const std::string& dir, const std::function<void(YAML::Node&)>& edit) {
  YAML::Node n;
  try {
    n = YAML::LoadFile(src);
  } catch (const YAML::Exception& e) {
    throw Error(src + ": " + e.what());
  }
  edit(n);
  const std::string out = dir + "/scenario.yaml";
  std::ofstream f(out);
  f << "# derived from " << src << " by dockline mission\n" << YAML::Dump(n) << "\n";
  f.close();
  if (!f) throw Error("cannot write " + out);
  sim::load_scenario(out);  // validates the result with file:line errors
  return out;
}

// Starts `argv` with stdout+stderr to `log`, in its own process group (stop_child's
// SIGKILL reaches all it started); it dies with us.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log) {
  bringup::SpawnOptions so;
  so.argv = argv;
  so.out = bringup::Stream::File;
  so.out_file = log;
  so.err = bringup::Stream::ToStdout;
  so.own_process_group = true;
  so.die_with_parent = true;
  return bringup::spawn(so).pid;
}

namespace {

// The vehicle's namespace in bringup/sim.launch.yaml (its `vehicle_ns` default).
constexpr std::string_view kVehicleNs = "vehicle";

// What a run is, decided before anything starts.
struct MissionSetup {
  std::string report;    // absolute
  std::string scenario;  // the derived one, in the report
  sim::Scenario sc;
  sim::OperatorBriefing briefing;  // all the vehicle is told about the dock
  std::string log;       // the launch's output
  std::vector<std::string> launch_argv;
};

// Validates the scenario first, so that a mistake stops the run with the file's own
// line numbers before any process starts; then derives the launch from it.
MissionSetup prepare_mission(const MissionOptions& o) {
  fs::create_directories(o.report);
  MissionSetup s;
  s.report = fs::absolute(o.report).string();
  sim::load_scenario(o.scenario);
  s.scenario = derived_scenario(o.scenario, s.report, [&](YAML::Node& n) {
    if (o.seed) n["seed"] = *o.seed;
  });
  s.sc = sim::load_scenario(s.scenario);
  const sim::Scenario& sc = s.sc;
  // Where the vehicle expects the dock: the operator's belief, never the scenario's truth.
  // The dock is told the depth to hold (the scenario's component depth: its set-point).
  s.briefing = sim::operator_briefing(sc);
  const sim::OperatorBriefing& b = s.briefing;
  const std::string lk =
      "[" + fmt("%.3f", b.dock_ne.x()) + ", " + fmt("%.3f", b.dock_ne.y()) + ", " + fmt("%.3f", b.dock_depth) + "]";
  const std::string share = bringup::share_dir();
  // Set before our runtime starts: the launched processes and this one share loopback DDS.
  // (sim.launch.yaml gives its processes the same configuration.)
  const std::string loopback = "file://" + share + "/config/dds/loopback.xml";
  if (!getenv("CYCLONEDDS_URI")) setenv("CYCLONEDDS_URI", loopback.c_str(), 1);
  s.log = s.report + "/launch.log";
  s.launch_argv = {self_exe(), "launch", share + "/bringup/sim.launch.yaml", "scenario:=" + s.scenario,
                   "speed:=" + fmt("%.3f", o.speed), "lockstep:=" + std::string(o.lockstep ? "true" : "false"),
                   "autostart:=" + std::string(o.lockstep ? "true" : "false"),
                   "camera_fps:=" + fmt("%.2f", 4.0 * std::max(o.speed, 0.25)),
                   "dock_depth:=" + fmt("%.3f", b.dock_depth), "last_known_dock:=" + lk,
                   "dock_set_depth:=" + fmt("%.3f", sc.component_depth), "sonar_backend:=" + o.sonar,
                   "camera_hardware_roi:=" + std::string(o.hardware_roi ? "true" : "false")};
  // Faults that the launch prepares: the lossy process's own DDS configuration (the
  // launch file's loopback.xml, and the loss), or runtime fault injection in the process
  // of a component to stall (nowhere else).
  if (o.fault && o.fault->kind == "loss")
    s.launch_argv.insert(s.launch_argv.end(),
                         {"--env", o.fault->node + ":CYCLONEDDS_URI=" + lossy_dds_uri(loopback, o.fault->loss_pct)});
  if (o.fault && o.fault->kind == "stall")
    s.launch_argv.insert(s.launch_argv.end(), {"--env", o.fault->node + ":DOCKLINE_FAULT_INJECTION=1"});
  return s;
}

// What the mission is seen doing over DDS: its status and guidance state (what the
// software believes), the ground truth (time, latch, offset, contacts) and what the
// trajectory plot draws. Fields are guarded by `mu`.
class MissionWatch {
 public:
  std::mutex mu;
  TrajectoryData traj;
  int state = -1, retries = 0;
  std::string state_name = "-", reason, latched_by = "-";
  uint64_t last_request_id = 0;
  bool command_ok = false;
  double sim_t = 0, latch_t = NAN, final_offset = NAN, dist = NAN;
  double start_stamp = NAN;  // [s] simulated: when the guidance left IDLE (from its status)
  // [s] simulated: the stamp of the guidance's concluding status (RECOVERED, ABORTED,
  // FAILED); truth after it is not the mission's (the watcher may see more of it or less).
  double end_stamp = INFINITY;
  // Every truth sample up to the end, for trajectory.tsv (the same seed in lockstep gives
  // the same file, bit for bit).
  std::vector<std::pair<double, std::string>> truth_rows;  // stamp, row
  // Contacts, from the truth: every one, however short (see on_truth).
  int contacts = 0, hard = 0;
  double max_contact = 0, last_contact = 0, latch_contact = NAN;  // [m/s]
  bool truth_latched = false;          // the latest truth sample
  Eigen::Vector3d true_dock{NAN, NAN, NAN};  // the latest truth sample
  // The fused dock estimate when it was last valid, and the truth at that moment; frozen
  // at the latch (the lift moves the component afterwards).
  std::optional<Eigen::Vector3d> estimate, estimate_truth;
  std::optional<Eigen::Vector3d> nav_error;  // the vehicle's navigation minus the truth, then
  // The safety supervisor's account (safety/status): its level, why, and whether it
  // believes the vehicle surfaced.
  int safety_level = -1;
  std::string safety = "-", safety_reason;
  bool surfaced = false;
  double surfaced_stamp = INFINITY;  // [s] simulated: the first status that said surfaced
  // The truth also after the mission's end (a vehicle surfacing after an abort): the
  // latest stamp, and every sample's depth, so that the depth at the decision is the
  // same whenever the watcher looked.
  double clock_t = 0;
  std::vector<std::pair<double, double>> depth_rows;  // stamp, vehicle depth
  double decided_t = NAN;  // [s] simulated: when the run was decided (mission_decided)
  // The docking component's true depth (its magnet face) until the latch: how well the
  // winch held it, whatever happened to the dock computer's links meanwhile.
  double dock_depth_min = INFINITY, dock_depth_max = -INFINITY;
  std::map<std::string, int> pids;  // component -> the pid of its process (heartbeats)

  MissionWatch(Executor& exec, std::string title)
      : s_status_(topic_in(kVehicleNs, topics::kMissionStatus), topics::kMissionStatus.qos, exec,
                  [this](const MsgPtr<m::MissionStatus>& s) { on_status(*s); }),
        s_state_(topic_in(kVehicleNs, topics::kGuidanceState), topics::kGuidanceState.qos, exec,
                 [this](const MsgPtr<m::GuidanceState>& s) { on_state(*s); }),
        s_truth_(topic_in(kVehicleNs, topics::kGroundTruth), topics::kGroundTruth.qos, exec,
                 [this](const MsgPtr<m::GroundTruth>& g) { on_truth(*g); }),
        s_fix_(topic_in(kVehicleNs, topics::kDockFix), topics::kDockFix.qos, exec, [this](const MsgPtr<m::DockFix>& f) {
          std::lock_guard lk(mu);
          if (f->source < 4) traj.fixes[f->source].push_back({f->position_ned[0], f->position_ned[1], f->position_ned[2]});
        }),
        s_est_(topic_in(kVehicleNs, topics::kDockEstimate), topics::kDockEstimate.qos, exec,
               [this](const MsgPtr<m::DockEstimate>& e) {
                 std::lock_guard lk(mu);
                 if (!e->valid) return;
                 traj.estimates.push_back({e->position[0], e->position[1], e->position[2]});
                 if (!std::isnan(latch_t)) return;
                 estimate = traj.estimates.back();
                 if (std::isfinite(true_dock.x())) estimate_truth = true_dock;
                 if (nav_ && truth_vehicle_) nav_error = *nav_ - *truth_vehicle_;
               }),
        s_safety_(topic_in(kVehicleNs, topics::kSafetyStatus), topics::kSafetyStatus.qos, exec,
                  [this](const MsgPtr<m::SafetyStatus>& s) {
                    std::lock_guard lk(mu);
                    safety_level = s->level;
                    safety = std::string(get_string(s->level_name));
                    safety_reason = std::string(get_string(s->reason));
                    surfaced = s->surfaced;
                    if (surfaced && safety_level >= dockline_msgs_msg_dds__SafetyStatus__LEVEL_ABORT_AND_SURFACE &&
                        std::isinf(surfaced_stamp))
                      surfaced_stamp = static_cast<double>(s->header.stamp_ns) * 1e-9;
                  }),
        s_hb_(topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec,
              [this](const MsgPtr<m::Heartbeat>& h) {
                std::lock_guard lk(mu);
                pids[std::string(get_string(h->node))] = h->pid;
              }),
        s_nav_(topic_in(kVehicleNs, topics::kNavState), topics::kNavState.qos, exec, [this](const MsgPtr<m::NavState>& n) {
          std::lock_guard lk(mu);
          Eigen::Vector3d p(n->north, n->east, n->depth);
          nav_ = p;
          if (traj.vehicle_nav.empty() || (traj.vehicle_nav.back() - p).norm() > 0.05) traj.vehicle_nav.push_back(p);
        }) {
    std::lock_guard lk(mu);
    traj.title = std::move(title);
  }

 private:
  void on_status(const m::MissionStatus& s) {
    std::lock_guard lk(mu);
    if (s.state > 0 && state <= 0) start_stamp = static_cast<double>(s.header.stamp_ns) * 1e-9 - s.elapsed;
    if (s.state < guidance::kStateCount && guidance::is_terminal(static_cast<State>(s.state)) && s.state > 0 &&
        std::isinf(end_stamp))
      end_stamp = static_cast<double>(s.header.stamp_ns) * 1e-9;
    state = s.state;
    retries = static_cast<int>(s.retries);
    reason = std::string(get_string(s.message));
    last_request_id = s.last_request_id;
    command_ok = s.last_command_ok;
  }
  void on_state(const m::GuidanceState& s) {
    std::lock_guard lk(mu);
    std::string n(get_string(s.state_name));
    if (n != state_name && !traj.vehicle_truth.empty())
      traj.events.push_back({traj.vehicle_truth.back(), fmt("%6.1f s  ", sim_t) + n});
    state_name = n;
    // The first latch the guidance believed in, and on what (its transition's reason).
    if (n == "LATCHED" && latched_by == "-") {
      const std::string why(get_string(s.last_transition_reason));
      latched_by = why.starts_with("own sensors") ? "own" : why.starts_with("the dock confirms") ? "dock" : "other";
    }
    Eigen::Vector3d g(s.goal_position[0], s.goal_position[1], s.goal_position[2]);
    if (traj.goals.empty() || (traj.goals.back() - g).norm() > 0.05) traj.goals.push_back(g);
  }
  void on_truth(const m::GroundTruth& g) {
    const double plate_z = 0.115, magnet_z = 0.25;  // vehicle latch plate above its origin, magnet below the centre
    std::lock_guard lk(mu);
    clock_t = std::max(clock_t, static_cast<double>(g.header.stamp_ns) * 1e-9);
    depth_rows.emplace_back(static_cast<double>(g.header.stamp_ns) * 1e-9, g.vehicle_position[2]);
    if (static_cast<double>(g.header.stamp_ns) * 1e-9 > end_stamp) return;
    sim_t = static_cast<double>(g.header.stamp_ns) * 1e-9;
    Eigen::Vector3d v(g.vehicle_position[0], g.vehicle_position[1], g.vehicle_position[2]);
    Eigen::Vector3d d(g.dock_position[0], g.dock_position[1], g.dock_position[2]);
    char row[320];
    std::snprintf(row, sizeof row, "%.3f\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%d\t%.17g",
                  sim_t, v.x(), v.y(), v.z(), g.vehicle_rpy[2], d.x(), d.y(), d.z(), g.latched ? 1 : 0, g.contact_speed);
    truth_rows.emplace_back(sim_t, row);
    if (traj.vehicle_truth.empty() || (traj.vehicle_truth.back() - v).norm() > 0.05) {
      traj.vehicle_truth.push_back(v);
      traj.dock_truth.push_back(d);
    }
    true_dock = d;
    truth_vehicle_ = v;
    dist = (v - d).norm();
    // A new contact: the flag rising, or the speed of the last contact changing (the truth
    // keeps it until the next one), so a touch shorter than a truth period still counts.
    const bool new_contact = (g.contact && !was_contact_) || (g.contact_speed > 0 && g.contact_speed != seen_speed_);
    if (new_contact) {
      ++contacts;
      last_contact = g.contact_speed;
      max_contact = std::max(max_contact, g.contact_speed);
      if (g.contact_speed > kHardContactSpeed) ++hard;
    }
    was_contact_ = g.contact;
    seen_speed_ = g.contact_speed;
    truth_latched = g.latched;
    // Offset of the latch plate from the magnet's axis just before the latch (once
    // latched, the sim holds the plate on the magnet).
    const Eigen::Vector3d plate = v - Eigen::Vector3d(0, 0, plate_z);
    const Eigen::Vector3d mag = d + Eigen::Vector3d(0, 0, magnet_z);
    if (!g.latched) approach_offset_ = (plate - mag).head<2>().norm();
    if (std::isnan(latch_t) && !g.latched) {
      dock_depth_min = std::min(dock_depth_min, d.z());
      dock_depth_max = std::max(dock_depth_max, d.z());
    }
    if (g.latched && std::isnan(latch_t)) {
      latch_t = sim_t;
      final_offset = approach_offset_;
      latch_contact = last_contact;
    }
  }

  bool was_contact_ = false;
  double seen_speed_ = 0, approach_offset_ = NAN;
  std::optional<Eigen::Vector3d> nav_, truth_vehicle_;  // the latest of each
  Subscription<m::MissionStatus> s_status_;
  Subscription<m::GuidanceState> s_state_;
  Subscription<m::GroundTruth> s_truth_;
  Subscription<m::DockFix> s_fix_;
  Subscription<m::DockEstimate> s_est_;
  Subscription<m::SafetyStatus> s_safety_;
  Subscription<m::Heartbeat> s_hb_;
  Subscription<m::NavState> s_nav_;
};

// START, re-sent each second until the guidance echoes the request as accepted: it may
// not be up yet, and a command sent before discovery completes is lost.
class StartCommand {
 public:
  // `autostart`: the guidance starts by itself (lockstep); the start is its first status
  // out of IDLE, timed by the status itself (stamp minus elapsed), not by when we saw it.
  explicit StartCommand(bool autostart)
      : autostart_(autostart), pub_(topic_in(kVehicleNs, topics::kMissionCommand), topics::kMissionCommand.qos) {}
  bool started() const { return started_; }
  double start_t() const { return start_t_; }
  // One step, with `w` locked; the reason when the guidance refused it for a minute.
  std::optional<std::string> step(const MissionWatch& w, double wall) {
    if (autostart_) {
      if (!started_ && w.state > 0) started_ = true, start_t_ = w.start_stamp;
      return std::nullopt;
    }
    if (started_ || w.state < 0 || wall - last_send_ <= 1.0) return std::nullopt;  // not heard from the mission yet
    const bool echoed = request_id_ != 0 && w.last_request_id == request_id_;
    if (echoed && w.command_ok) {
      started_ = true;
      start_t_ = w.sim_t;
    } else if (echoed && wall > 60) {
      return "START refused: " + w.reason;
    } else {
      auto c = make_msg<m::MissionCommand>();
      c->request_id = ++attempt_id_;
      request_id_ = attempt_id_;
      c->command = dockline_msgs_msg_dds__MissionCommand__COMMAND_START;
      set_string(c->client, "dockline mission run");
      set_string(c->argument, "");
      pub_.publish(std::move(c));
      last_send_ = wall;
    }
    return std::nullopt;
  }

 private:
  bool autostart_;
  Publisher<m::MissionCommand> pub_;
  uint64_t attempt_id_ = static_cast<uint64_t>(getpid()) * 1000, request_id_ = 0;  // unique across runs
  bool started_ = false;
  double last_send_ = -1, start_t_ = NAN;
};

// The run's fault (fault.hpp), injected when the simulated time reaches it. Only a process
// of this launch is signalled: the heartbeat's pid must be a child of our launcher.
class FaultInjector {
 public:
  FaultInjector(std::optional<Fault> f, pid_t launcher, std::string report)
      : f_(std::move(f)), launcher_(launcher), report_(std::move(report)) {}
  // One step, with `w` locked.
  void step(MissionWatch& w, double wall) {
    if (!f_ || done_) return;
    const double t = std::max(w.sim_t, w.clock_t);
    if (!injected_) {
      if (t < f_->at_s) return;
      injected_ = true;
      at_sim_ = t;
      if (f_->kind == "param") {
        set_param(f_->name, f_->value);
        text_ = f_->node + " " + f_->name + " := " + f_->value + " at " + fmt("%.1f", t) + " s";
        if (!f_->restores) done_ = true;
        return;
      }
      if (f_->kind == "stall") {
        set_param("fault.stall", fmt("%.1f", f_->for_s));
        text_ = f_->node + " stalled in a callback at " + fmt("%.1f", t) + " s for " + fmt("%.0f", f_->for_s) + " s wall";
        done_ = true;
        return;
      }
      if (f_->kind == "loss") {  // set up by the launch
        text_ = fmt("%.0f", f_->loss_pct) + " % of the packets sent by " + f_->node + "'s process dropped, all run";
        done_ = true;
        return;
      }
      auto it = w.pids.find(f_->node);
      if (it == w.pids.end()) return fail("no heartbeat of " + f_->node + " yet");
      pid_ = it->second;
      if (parent_of(pid_) != launcher_) return fail("pid " + std::to_string(pid_) + " of " + f_->node + " is not a process of this launch");
      if (f_->kind == "kill") {
        ::kill(pid_, SIGKILL);
        text_ = "SIGKILL to " + f_->node + "'s process (pid " + std::to_string(pid_) + ") at " + fmt("%.1f", t) + " s";
        done_ = true;
      } else {
        ::kill(pid_, SIGSTOP);
        until_wall_ = wall + f_->for_s;
        text_ = "SIGSTOP to " + f_->node + "'s process (pid " + std::to_string(pid_) + ") at " + fmt("%.1f", t) + " s for " +
                fmt("%.0f", f_->for_s) + " s wall";
      }
      return;
    }
    if (f_->kind == "hang" && wall >= until_wall_) {
      ::kill(pid_, SIGCONT);
      done_ = true;
    } else if (f_->kind == "param" && t >= at_sim_ + f_->for_s) {
      set_param(f_->name, f_->restore);
      text_ += ", back to " + f_->restore + " at " + fmt("%.1f", t) + " s";
      done_ = true;
    }
  }
  // At the end: a stopped process goes on (so that the launcher can stop it); the
  // parameter setters are reaped.
  void finish() {
    if (f_ && f_->kind == "hang" && injected_ && !done_ && pid_ > 0) ::kill(pid_, SIGCONT);
    for (pid_t p : setters_) bringup::stop_child(p, SIGTERM, 5);
  }
  const std::string& text() const { return text_; }

 private:
  void fail(const std::string& why) {
    text_ = "not injected: " + why;
    done_ = true;
  }
  void set_param(const std::string& name, const std::string& v) {
    setters_.push_back(spawn_logged({self_exe(), "param", "set", f_->node, name, v},
                                    report_ + "/fault_param_" + std::to_string(setters_.size()) + ".log"));
  }
  static pid_t parent_of(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(in, line);
    const auto close = line.rfind(')');  // the command name may hold spaces
    if (close == std::string::npos) return -1;
    std::istringstream rest(line.substr(close + 2));
    char state;
    pid_t ppid = -1;
    rest >> state >> ppid;
    return ppid;
  }
  std::optional<Fault> f_;
  pid_t launcher_;
  std::string report_, text_;
  bool injected_ = false, done_ = false;
  pid_t pid_ = 0;
  double until_wall_ = 0, at_sim_ = 0;
  std::vector<pid_t> setters_;
};

// Whether the run is over, with `w` locked: the guidance ended it (aborted, failed,
// recovered), it stayed latched without being lifted for 60 s, or time ran out. The
// verdict comes later (collect_result), from the guidance's final state and the truth.
bool mission_decided(MissionWatch& w, double duration_s, double& latched_since, MissionResult& r) {
  const auto s = static_cast<State>(w.state);
  // The safety supervisor took the vehicle to the surface: over when it believes it there
  // (whatever guidance says, or cannot say because it is dead), or 120 s after guidance
  // concluded.
  const bool surfacing = w.safety_level >= dockline_msgs_msg_dds__SafetyStatus__LEVEL_ABORT_AND_SURFACE;
  if (surfacing && std::isfinite(w.surfaced_stamp)) {
    r.reason = "safety " + w.safety + ": surfaced (" + w.safety_reason + ")";
    w.end_stamp = std::min(w.end_stamp, w.surfaced_stamp);
    w.decided_t = w.surfaced_stamp;
    return true;
  }
  if (s == State::Aborted || s == State::Failed || s == State::Recovered) {
    if (surfacing && w.clock_t - w.end_stamp < 120 && w.clock_t < duration_s - 0.5) return false;
    r.reason = w.reason;
    w.decided_t = surfacing ? std::min(w.end_stamp + 120, duration_s - 0.5) : w.end_stamp;
    return true;
  }
  if (s == State::Latched && std::isnan(latched_since)) latched_since = w.sim_t;
  // The end is the threshold crossed, not when we noticed (the trajectory stops there).
  if (!std::isnan(latched_since) && w.sim_t - latched_since > 60) {
    r.reason = "latched; not lifted to the platform within 60 s";
    w.end_stamp = std::min(w.end_stamp, latched_since + 60);
    w.decided_t = w.end_stamp;
    return true;
  }
  if (std::max(w.sim_t, w.clock_t) >= duration_s - 0.5) {
    r.reason = "scenario duration reached in " + w.state_name;
    w.end_stamp = std::min(w.end_stamp, duration_s - 0.5);
    w.decided_t = w.end_stamp;
    return true;
  }
  return false;
}

// The scenario's radio (comms.dock_to_vehicle: always, never, or shallower than
// comms.surface_depth) as a file that says "up" or "down", replaced atomically on each
// change (a reader never sees half a word).
class RadioFile {
 public:
  RadioFile(std::string path, const sim::Scenario& sc)
      : path_(std::move(path)), mode_(sc.comms_dock_to_vehicle), surface_(sc.comms_surface_depth) {}
  void step(double vehicle_depth) {
    if (path_.empty()) return;
    const bool up = mode_ == "always" || (mode_ == "surface" && vehicle_depth < surface_);
    if (known_ && up == up_) return;
    known_ = true;
    up_ = up;
    const std::string tmp = path_ + ".tmp";
    {
      std::ofstream f(tmp);
      f << (up ? "up" : "down") << "\n";
      if (!f) throw Error("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), path_.c_str()) != 0) throw Error("cannot replace " + path_ + ": " + std::strerror(errno));
  }

 private:
  std::string path_, mode_;
  double surface_;
  bool known_ = false, up_ = false;
};

// Watches the running mission every 100 ms until it is decided, the launch ends by
// itself, the user interrupts or the wall-time limit passes. Returns the launcher's
// exit code when it ended by itself.
std::optional<int> monitor_mission(const MissionOptions& o, const MissionSetup& s, pid_t launcher, MissionWatch& w,
                                   StartCommand& start, FaultInjector& fault, MissionResult& r) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  // Lockstep runs at least at real time here; open loop at `speed`.
  const double pace = o.lockstep ? std::max(o.speed, 1.0) : std::max(o.speed, 0.1);
  const double wall_limit = o.timeout_s > 0 ? o.timeout_s : s.sc.duration_s / pace * 3 + 120;
  const bool tty = isatty(2);
  double last_print = -1, latched_since = NAN;
  RadioFile radio(o.radio_file, s.sc);
  std::optional<int> launcher_exit;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (launcher > 0 && (launcher_exit = bringup::child_exited(launcher))) break;
    if (g_interrupted) {
      r.reason = "interrupted";
      break;
    }
    if (wall() > wall_limit) {
      r.reason = "no result within " + fmt("%.0f", wall_limit) + " s wall time";
      break;
    }
    std::lock_guard lk(w.mu);
    if (auto refused = start.step(w, wall())) {
      r.reason = *refused;
      break;
    }
    fault.step(w, wall());
    if (!w.depth_rows.empty()) radio.step(w.depth_rows.back().second);
    if (!o.quiet && wall() - last_print >= (tty ? 0.5 : 5.0)) {
      last_print = wall();
      std::fprintf(stderr, "%s[%-16s] sim %6.1f s  distance to dock %6.2f m  retries %d%s", tty ? "\r" : "",
                   w.state_name.c_str(), w.sim_t, w.dist, w.retries, tty ? "   " : "\n");
    }
    if (start.started() && mission_decided(w, s.sc.duration_s, latched_since, r)) break;
  }
  if (!o.quiet && tty) std::fputc('\n', stderr);
  return launcher_exit;
}

// What the software believed beside what the truth shows, for the report.
struct BeliefAndTruth {
  Eigen::Vector3d believed_dock{NAN, NAN, NAN};  // the operator's briefing: north, east, depth
  Eigen::Vector3d true_dock{NAN, NAN, NAN};      // the scenario: platform north, east, component depth
  std::optional<Eigen::Vector3d> estimate, estimate_truth;  // the last valid fused estimate; the truth then
  std::optional<Eigen::Vector3d> nav_error;                 // the vehicle's navigation minus the truth, then
  double latch_t = NAN;                          // [s] simulated, when the truth first showed the latch
  double dock_depth_min = NAN, dock_depth_max = NAN;  // [m] the component's true depth until the latch
};

BeliefAndTruth belief_and_truth(const MissionSetup& s) {
  BeliefAndTruth bt;
  bt.believed_dock = {s.briefing.dock_ne.x(), s.briefing.dock_ne.y(), s.briefing.dock_depth};
  bt.true_dock = {s.sc.dock_ne.x(), s.sc.dock_ne.y(), s.sc.component_depth};
  return bt;
}

// The numbers of the result from what was watched, the verdict, and the trajectory plot.
void collect_result(MissionWatch& w, const StartCommand& start, const std::string& report, MissionResult& r,
                    BeliefAndTruth& bt) {
  std::lock_guard lk(w.mu);
  r.retries = w.retries;
  r.contacts = w.contacts;
  r.hard_contacts = w.hard;
  r.max_contact_speed_mps = w.max_contact;
  r.contact_speed_mps = !std::isnan(w.latch_contact) ? w.latch_contact : w.last_contact;
  r.final_offset_m = w.final_offset;
  // The latch, else the guidance's conclusion or the threshold that ended the run (not the
  // latest truth we happened to see).
  const double end_t = !std::isnan(w.latch_t) ? w.latch_t : std::isfinite(w.end_stamp) ? w.end_stamp : w.sim_t;
  r.time_s = std::isnan(start.start_t()) ? NAN : end_t - start.start_t();
  r.guidance = w.state >= 0 && w.state < guidance::kStateCount ? guidance::state_name(static_cast<State>(w.state))
                                                                : w.state_name;
  r.truth = w.truth_latched ? "latched" : "free";
  r.safety = w.safety;
  r.safety_reason = w.safety_reason;
  r.surfaced = w.surfaced;
  r.latched_by = w.latched_by;
  // The truth's depth when the run was decided (else the latest seen).
  const double at = std::isnan(w.decided_t) ? w.clock_t : w.decided_t;
  for (auto& [stamp, depth] : w.depth_rows)
    if (stamp <= at + 1e-9) r.truth_depth_m = depth;
  const MissionVerdict v = mission_verdict({r.guidance, w.truth_latched, w.max_contact});
  r.result = v.result;
  r.why = v.why;
  bt.estimate = w.estimate;
  bt.estimate_truth = w.estimate_truth;
  bt.nav_error = w.nav_error;
  bt.latch_t = w.latch_t;
  if (std::isfinite(w.dock_depth_min)) bt.dock_depth_min = w.dock_depth_min, bt.dock_depth_max = w.dock_depth_max;
  {
    std::ofstream t(report + "/trajectory.tsv");
    t << "time_s\tnorth_m\teast_m\tdown_m\tyaw_rad\tdock_north_m\tdock_east_m\tdock_down_m\tlatched\tcontact_speed_mps\n";
    for (auto& [stamp, row] : w.truth_rows)
      if (stamp <= w.end_stamp) t << row << "\n";
  }
  try {
    plot_trajectory(w.traj, report + "/trajectory.png");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mission: no trajectory plot: %s\n", e.what());
  }
}

std::string ned_text(const Eigen::Vector3d& p) {
  return "[" + fmt("%.2f", p.x()) + ", " + fmt("%.2f", p.y()) + ", " + fmt("%.2f", p.z()) + "]";
}
std::string off_text(const Eigen::Vector3d& believed, const Eigen::Vector3d& truth) {
  return "off by " + fmt("%.2f", (believed - truth).head<2>().norm()) + " m horizontally, " +
         fmt("%+.2f", believed.z() - truth.z()) + " m in depth";
}

// The report for a human, printed before the result line: the briefing against the
// scenario's dock, the estimate at the latch (or the last one) against the truth, what the
// truth saw and the verdict.
std::vector<std::string> report_lines(const MissionResult& r, const MissionSetup& s, const BeliefAndTruth& bt) {
  std::vector<std::string> l;
  l.push_back("mission: briefing: dock believed at " + ned_text(bt.believed_dock) + " m (north, east, depth), truly at " +
              ned_text(bt.true_dock) + " m: " + off_text(bt.believed_dock, bt.true_dock) + " (operator errors: " +
              fmt("%.1f", s.sc.operator_dock_sigma_h) + " m, " + fmt("%.2f", s.sc.operator_depth_sigma) + " m std)");
  if (bt.estimate && bt.estimate_truth)
    l.push_back("mission: estimate: fused dock estimate " + std::string(std::isfinite(bt.latch_t) ? "at the latch " : "at the end ") +
                ned_text(*bt.estimate) + " m (navigation frame), truth then " +
                ned_text(*bt.estimate_truth) + " m: " + off_text(*bt.estimate, *bt.estimate_truth) +
                (bt.nav_error ? "; the vehicle's navigation was off by " + fmt("%.2f", bt.nav_error->head<2>().norm()) +
                                    " m horizontally then"
                              : std::string()));
  else
    l.push_back("mission: estimate: no valid dock estimate");
  std::string t = "mission: truth: the vehicle " + std::string(r.truth == "latched" ? "held by the magnet" : "free") +
                  " at the end";
  if (std::isfinite(bt.latch_t)) t += " (first latched at " + fmt("%.1f", bt.latch_t) + " s)";
  t += "; " + std::to_string(r.contacts) + " contact(s), fastest " + fmt("%.3f", r.max_contact_speed_mps) + " m/s, " +
       std::to_string(r.hard_contacts) + " hard (> " + fmt("%.2f", kHardContactSpeed) + " m/s)";
  l.push_back(t);
  l.push_back("mission: guidance: ended in " + r.guidance + " after " + std::to_string(r.retries) + " retries (" +
              (r.reason.empty() ? std::string("no reason given") : r.reason) + ")");
  l.push_back("mission: safety: supervisor at " + r.safety + (r.safety_reason.empty() ? "" : " (" + r.safety_reason + ")") +
              (r.surfaced ? ", believes the vehicle surfaced" : "") + "; the truth has the vehicle at " +
              fmt("%.2f", r.truth_depth_m) + " m depth at the end");
  if (std::isfinite(bt.dock_depth_min))
    l.push_back("mission: dock: the component (set to " + fmt("%.2f", s.sc.component_depth) + " m) truly between " +
                fmt("%.3f", bt.dock_depth_min) + " and " + fmt("%.3f", bt.dock_depth_max) + " m deep " +
                (std::isfinite(bt.latch_t) ? "until the latch" : "all run"));
  if (!r.fault.empty()) l.push_back("mission: fault: " + r.fault);
  l.push_back("mission: verdict: " + r.result + ": " + r.why);
  return l;
}

// metrics.json: the result for scripts (Monte Carlo reads hard_contacts, reason and why
// from it), JSON (json_begin).
void write_metrics(const MissionResult& r, const MissionSetup& s, const BeliefAndTruth& bt, double speed) {
  YAML::Emitter j;
  json_begin(j);
  auto num = [&](const char* k, double v) { json_number(j, k, v); };
  auto vec = [&](const char* k, const std::optional<Eigen::Vector3d>& v) {
    j << YAML::Key << k << YAML::Value;
    if (!v) {
      j << YAML::_Null();
      return;
    }
    j << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i) std::isfinite((*v)[i]) ? (j << (*v)[i]) : (j << YAML::_Null());
    j << YAML::EndSeq;
  };
  json_string(j, "result", r.result);
  json_string(j, "why", r.why);
  json_string(j, "guidance", r.guidance);
  json_string(j, "truth", r.truth);
  json_string(j, "reason", r.reason);  // the guidance's own words, whatever they hold
  num("time_s", r.time_s);
  num("final_offset_m", r.final_offset_m);
  num("contact_speed_mps", r.contact_speed_mps);
  num("max_contact_speed_mps", r.max_contact_speed_mps);
  j << YAML::Key << "contacts" << YAML::Value << r.contacts;
  j << YAML::Key << "hard_contacts" << YAML::Value << r.hard_contacts << YAML::Key << "retries" << YAML::Value << r.retries;
  vec("believed_dock", bt.believed_dock);
  vec("true_dock", bt.true_dock);
  // The fused estimate at the latch (at the end if there was none) and the truth then.
  vec("final_estimate", bt.estimate);
  vec("final_estimate_truth", bt.estimate_truth);
  num("final_estimate_error_m", bt.estimate && bt.estimate_truth ? (*bt.estimate - *bt.estimate_truth).norm() : NAN);
  num("final_nav_error_m", bt.nav_error ? bt.nav_error->norm() : NAN);
  num("dock_depth_min_m", bt.dock_depth_min);
  num("dock_depth_max_m", bt.dock_depth_max);
  json_string(j, "safety", r.safety);
  json_string(j, "safety_reason", r.safety_reason);
  j << YAML::Key << "surfaced" << YAML::Value << r.surfaced;
  num("truth_depth_m", r.truth_depth_m);
  json_string(j, "fault", r.fault);
  num("wall_s", r.wall_s);
  json_string(j, "scenario", s.scenario);
  j << YAML::Key << "seed" << YAML::Value << s.sc.seed;
  j << YAML::Key << "speed" << YAML::Value << speed << YAML::EndMap;
  std::ofstream(s.report + "/metrics.json") << j.c_str() << "\n";
}

void print_result(const MissionResult& r) {
  std::printf(
      "mission result=%s guidance=%s truth=%s time_s=%.1f final_offset_m=%.3f contact_speed_mps=%.3f "
      "max_contact_speed_mps=%.3f retries=%d safety=%s surfaced=%d truth_depth_m=%.2f latched_by=%s wall_s=%.1f\n",
      r.result.c_str(), r.guidance.c_str(), r.truth.c_str(), r.time_s, r.final_offset_m, r.contact_speed_mps,
      r.max_contact_speed_mps, r.retries, r.safety.c_str(), r.surfaced ? 1 : 0, r.truth_depth_m, r.latched_by.c_str(), r.wall_s);
  std::fflush(stdout);
}

}  // namespace

MissionResult parse_result(const std::string& line) {
  MissionResult r;
  std::istringstream in(line);
  for (std::string w; in >> w;) {
    const auto eq = w.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = w.substr(0, eq), v = w.substr(eq + 1);
    auto num = [&] { return std::strtod(v.c_str(), nullptr); };
    if (k == "result") r.result = v;
    else if (k == "guidance") r.guidance = v;
    else if (k == "truth") r.truth = v;
    else if (k == "time_s") r.time_s = num();
    else if (k == "final_offset_m") r.final_offset_m = num();
    else if (k == "contact_speed_mps") r.contact_speed_mps = num();
    else if (k == "max_contact_speed_mps") r.max_contact_speed_mps = num();
    else if (k == "retries") r.retries = static_cast<int>(num());
    else if (k == "safety") r.safety = v;
    else if (k == "surfaced") r.surfaced = v == "1";
    else if (k == "truth_depth_m") r.truth_depth_m = num();
    else if (k == "latched_by") r.latched_by = v;
    else if (k == "wall_s") r.wall_s = num();
  }
  return r;
}

namespace {

MissionResult run_mission(const MissionOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const MissionSetup s = prepare_mission(o);
  BeliefAndTruth bt = belief_and_truth(s);
  if (o.dry_run) {
    std::printf("%s\nmission: dry run: would launch", report_lines(MissionResult{}, s, bt)[0].c_str());
    for (auto& a : s.launch_argv) std::printf(" %s", a.c_str());
    std::printf("\n");
    MissionResult r;
    r.reason = "dry run";
    return r;
  }
  if (!o.quiet)
    std::fprintf(stderr, "mission: scenario %s (seed %llu), %s, report %s\n", o.scenario.c_str(),
                 static_cast<unsigned long long>(s.sc.seed),
                 o.lockstep ? (o.speed > 0 ? ("lockstep, at most " + fmt("%.1f", o.speed) + "x").c_str() : "lockstep, as fast as it goes")
                            : ("open loop at " + fmt("%.1f", o.speed) + "x").c_str(),
                 s.report.c_str());
  init_runtime("mission");
  Executor exec("mission", Runtime::get().clock());
  // Readers and the command writer exist before the launch, so nothing it says is missed.
  MissionWatch watch(exec, "dockline mission: " + s.sc.name + " (seed " + std::to_string(s.sc.seed) + ")");
  StartCommand start(o.lockstep);
  exec.start_thread();
  const pid_t launcher = o.attach ? -1 : spawn_logged(s.launch_argv, s.log);
  MissionResult r;
  auto prev_sigint = std::signal(SIGINT, [](int) { g_interrupted = true; });
  FaultInjector fault(o.fault, launcher, s.report);
  const std::optional<int> launcher_exit = monitor_mission(o, s, launcher, watch, start, fault, r);
  fault.finish();
  r.fault = o.fault ? o.fault->spec + ": " + (fault.text().empty() ? std::string("not reached") : fault.text()) : "";
  std::signal(SIGINT, prev_sigint);
  exec.stop();
  if (launcher_exit) {
    if (r.reason.empty()) r.reason = "the launch ended early (exit " + std::to_string(*launcher_exit) + ")";
    std::fprintf(stderr, "mission: the launch ended before the mission did; last lines of %s:\n%s", s.log.c_str(),
                 tail_of(s.log, 15).c_str());
  } else if (launcher > 0) {
    bringup::stop_child(launcher, SIGINT, 25);  // the launcher shuts its processes down
  }
  collect_result(watch, start, s.report, r, bt);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  write_metrics(r, s, bt, o.speed);
  for (auto& line : report_lines(r, s, bt)) std::printf("%s\n", line.c_str());
  if (!o.quiet) std::fprintf(stderr, "mission: report in %s\n", s.report.c_str());
  return r;
}

int mission_run(Args& a) {
  MissionOptions o;
  o.scenario = a.option("--scenario").value_or("");
  if (o.scenario.empty())
    throw Error("usage: dockline mission run --scenario FILE [--seed N] [--open-loop] [--speed X] [--sonar sim|oculus] "
                "[--full-frames] [--fault SPEC] [--report DIR] [--dry-run] [--attach] [--radio-file F]");
  if (auto s = a.option("--seed")) o.seed = static_cast<uint64_t>(std::stoull(*s));
  o.lockstep = !a.flag("--open-loop");
  o.speed = a.number("--speed", o.lockstep ? 0.0 : 2.0, 0, 100);
  if (!o.lockstep && o.speed <= 0) throw Error("--speed: an open-loop mission needs a pace > 0 (simulated seconds per wall second)");
  o.report = a.option("--report").value_or("mission-report");
  o.timeout_s = a.number("--timeout", 0, 0, 86400);
  o.quiet = a.flag("--quiet");
  o.dry_run = a.flag("--dry-run");
  o.sonar = a.option("--sonar").value_or("sim");
  o.hardware_roi = !a.flag("--full-frames");
  if (auto f = a.option("--fault")) o.fault = parse_fault(*f);
  o.attach = a.flag("--attach");
  o.radio_file = a.option("--radio-file").value_or("");
  if (!o.radio_file.empty()) {
    const fs::path dir = fs::absolute(o.radio_file).parent_path();
    if (!fs::is_directory(dir)) throw Error("--radio-file: no folder " + dir.string() + " to write " + o.radio_file + " in");
  }
  if (o.attach && o.fault) throw Error("--fault: faults are injected into processes this run launches, and --attach launches none");
  if (o.sonar != "sim" && o.sonar != "oculus") throw Error("--sonar: '" + o.sonar + "' is not a sonar backend of the SIL (sim or oculus)");
  a.no_more_options();
  MissionResult r = run_mission(o);
  if (o.dry_run) return 0;
  print_result(r);
  return r.result == "docked" ? 0 : 1;
}

}  // namespace

int cmd_mission(Args a) {
  const std::string what = a.rest().empty() ? "" : a.rest()[0];
  if (!a.rest().empty()) a.rest().erase(a.rest().begin());
  if (what == "run") return mission_run(a);
  if (what == "montecarlo") return mission_montecarlo(a);
  if (what == "merge") return mission_merge(a);
  if (what == "faults") return mission_faults(a);
  throw Error("usage: dockline mission run --scenario FILE [--seed N] [--open-loop] [--speed X] [--report DIR] [--dry-run]\n"
              "       dockline mission montecarlo --scenario FILE --runs N --seed S [--jobs J] [--shard K/N]\n"
              "       dockline mission faults --scenario FILE --runs N --seed S [--jobs J]\n"
              "                                   [--open-loop] [--speed X] [--report DIR] [--rerun SEED] [--dry-run]\n"
              "       dockline mission merge DIR... [--report OUT]");
}

int cmd_guidance(Args a) {
  if (a.rest().empty() || a.rest()[0] != "graph") throw Error("usage: dockline guidance graph -o FILE.png|FILE.dot [--wait S]");
  a.rest().erase(a.rest().begin());
  const std::string out = a.option("-o").value_or("");
  const double wait = a.number("--wait", 2.0, 0, 60);
  const std::string ns = a.option("--ns").value_or("vehicle");
  a.no_more_options();
  if (out.empty()) throw Error("guidance graph: -o FILE.png or FILE.dot needed");
  // The active state, when a guidance component is running (its state is latched).
  std::optional<State> active;
  if (wait > 0) {
    init_runtime("guidance");
    Executor exec("graph", Runtime::get().clock());
    std::atomic<int> st{-1};
    Subscription<m::GuidanceState> s(topic_in(ns, topics::kGuidanceState), topics::kGuidanceState.qos, exec,
                                     [&](const MsgPtr<m::GuidanceState>& g) { st = g->state; });
    exec.start_thread();
    for (double t = 0; t < wait && st < 0; t += 0.05) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    exec.stop();
    if (st >= 0 && st < guidance::kStateCount) active = static_cast<State>(st.load());
  }
  const bool dot = out.size() > 4 && out.compare(out.size() - 4, 4, ".dot") == 0;
  if (dot) {
    std::ofstream f(out);
    f << guidance::to_dot(active);
    if (!f) throw Error("cannot write " + out);
  } else {
    guidance::write_state_graph_png(out, active);
  }
  std::printf("%s: docking sequence%s\n", out.c_str(),
              active ? (std::string(", active state ") + guidance::state_name(*active)).c_str() : " (no running guidance seen)");
  return 0;
}

}  // namespace dockline::cli
