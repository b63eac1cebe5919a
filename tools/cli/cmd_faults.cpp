// dockline mission faults: a fault-injection campaign (issue 16). Run k is the scenario
// with its own seed (hash of the campaign seed and k) and one fault: the kinds take turns
// (k modulo their number), the time and duration are drawn from the run's seed. Each run
// is a `mission run --fault SPEC` (fault.hpp); its outcome is docked, safe or unsafe
// (fault_outcome). Writes faults.tsv and prints
//   faults runs= docked= safe= unsafe= hard_contacts= wall_s=
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/base/rng.hpp"
#include "dockline/sim/scenario.hpp"
#include "fault.hpp"
#include "mission.hpp"

namespace fs = std::filesystem;

namespace dockline::cli {

namespace {

constexpr uint64_t kFaultStream = 0xFA017;

// The faults, in turn. `at`: the injection time is drawn in [at_lo, at_hi) s of simulated
// time (the default mission docks at ~150 s: every phase from GOTO to the lift); `d`: the
// duration in [d_lo, d_hi) (hang, stall: wall seconds; param: simulated seconds; loss: the
// loss in %).
struct FaultKind {
  const char* name;
  const char* pattern;  // {T} and {D} are replaced
  double d_lo, d_hi;
};
const FaultKind kKinds[] = {
    {"kill sonar process", "kill:/vehicle/sonar_driver@{T}", 0, 0},
    {"kill camera process", "kill:/vehicle/camera_driver@{T}", 0, 0},
    {"kill navigation process (fusion, EM locator, guidance)", "kill:/vehicle/guidance@{T}", 0, 0},
    {"kill safety supervisor process", "kill:/vehicle/safety_supervisor@{T}", 0, 0},
    {"kill dock process (winch controller)", "kill:/dock/winch_controller@{T}", 0, 0},
    {"camera vanishes (simulated camera stopped)", "hang:/sim/camera@{T}+{D}", 10, 60},
    {"sonar silent", "param:/vehicle/sonar_driver:sim.silent=true|false@{T}+{D}", 10, 60},
    {"navigation frozen", "param:/sim/world:nav_fault=frozen|none@{T}+{D}", 5, 30},
    {"navigation process stuck", "hang:/vehicle/guidance@{T}+{D}", 5, 30},
    {"water leak in the battery compartment", "param:/sim/world:vehicle_leaks=[battery]@{T}", 0, 0},
    {"guidance stuck in a callback", "stall:/vehicle/guidance@{T}+{D}", 5, 60},
    {"camera detector stuck in a callback", "stall:/vehicle/camera_detector@{T}+{D}", 5, 60},
    // Loss holds for the whole run (Cyclone reads it at the start): {D} is the loss in %.
    {"packet loss on the navigation process", "loss:/vehicle/guidance={D}", 10, 30},
    {"packet loss on the dock process", "loss:/dock/winch_controller={D}", 10, 30},
};
constexpr int kKindCount = sizeof kKinds / sizeof kKinds[0];

struct Run {
  int k = 0;
  uint64_t seed = 0;
  std::string kind, spec;
  bool done = false;
  MissionResult r;
  FaultOutcome o{"unsafe", "not run"};
};

std::string replace(std::string s, const std::string& key, const std::string& v) {
  for (auto p = s.find(key); p != std::string::npos; p = s.find(key, p + v.size())) s.replace(p, key.size(), v);
  return s;
}

Run draw_run(uint64_t campaign_seed, int k, double at_lo, double at_hi) {
  Run w;
  w.k = k;
  w.seed = hash64(campaign_seed, static_cast<uint64_t>(k), kFaultStream) >> 15;
  const FaultKind& f = kKinds[k % kKindCount];
  Rng r = Rng::keyed(w.seed, kFaultStream, 1);
  const double t = r.uniform(at_lo, at_hi), d = r.uniform(f.d_lo, f.d_hi);
  w.kind = f.name;
  w.spec = replace(replace(f.pattern, "{T}", fmt("%.1f", t)), "{D}", fmt("%.0f", d));
  parse_fault(w.spec);  // every drawn spec is a valid one
  return w;
}

void read_run(Run& w, const std::string& dir, int code) {
  const std::string last = last_result_line(dir + "/mission.log");
  w.done = true;
  if (last.empty()) {
    w.o = {"unsafe", "mission run exited " + std::to_string(code) + " without a result line (see " + dir + "/mission.log)"};
    return;
  }
  w.r = parse_result(last);
  try {
    YAML::Node j = YAML::LoadFile(dir + "/metrics.json");
    w.r.hard_contacts = j["hard_contacts"].as<int>();
    w.r.reason = j["reason"].as<std::string>();
    w.r.fault = j["fault"].as<std::string>();
    w.r.safety_reason = j["safety_reason"].as<std::string>();
  } catch (const std::exception& e) {
    w.r.reason = std::string("no metrics.json: ") + e.what();
  }
  w.o = fault_outcome(w.r.result, w.r.guidance, w.r.safety, w.r.surfaced, w.r.truth_depth_m, w.r.hard_contacts);
}

std::string tsv(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n') c = ' ';
  return s;
}

void write_table(const std::string& out, const std::vector<Run>& runs) {
  std::ofstream f(out + "/faults.tsv");
  f << "run\tseed\tfault\tspec\toutcome\twhy\tresult\tguidance\tsafety\tsurfaced\ttruth_depth_m\thard_contacts\ttime_s\t"
       "wall_s\treason\tinjected\n";
  for (auto& w : runs)
    f << w.k << "\t" << w.seed << "\t" << tsv(w.kind) << "\t" << tsv(w.spec) << "\t" << (w.done ? w.o.outcome : "-")
      << "\t" << tsv(w.done ? w.o.why : "not run") << "\t" << w.r.result << "\t" << w.r.guidance << "\t" << w.r.safety
      << "\t" << (w.r.surfaced ? 1 : 0) << "\t" << fmt("%.2f", w.r.truth_depth_m) << "\t" << w.r.hard_contacts << "\t"
      << fmt("%.1f", w.r.time_s) << "\t" << fmt("%.1f", w.r.wall_s) << "\t" << tsv(w.r.reason) << "\t" << tsv(w.r.fault)
      << "\n";
}

}  // namespace

int mission_faults(Args& a) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string usage =
      "usage: dockline mission faults --scenario FILE --runs N --seed S [--jobs J] [--report DIR] [--dry-run]";
  const std::string scenario = a.option("--scenario").value_or("");
  if (scenario.empty()) throw Error(usage);
  const int runs = static_cast<int>(a.number("--runs", kKindCount, 1, 10000));
  const auto seed = static_cast<uint64_t>(a.number("--seed", 1, 0, 1e15));
  const int jobs = static_cast<int>(a.number("--jobs", 1, 1, 16));
  const std::string out = a.option("--report").value_or("faults-report");
  const bool dry = a.flag("--dry-run");
  a.no_more_options();
  if (!a.rest().empty()) throw Error("unexpected '" + a.rest()[0] + "'\n" + usage);
  const sim::Scenario sc = sim::load_scenario(scenario);
  check_side_by_side(jobs, dry);
  fs::create_directories(out);
  // Faults from 10 s in to 10 s before the end of the scenario's time, at most 150 s.
  const double at_hi = std::max(20.0, std::min(150.0, sc.duration_s - 10));
  std::vector<Run> rows;
  for (int k = 0; k < runs; ++k) {
    rows.push_back(draw_run(seed, k, 10.0, at_hi));
    const std::string dir = out + "/run_" + std::to_string(k);
    fs::create_directories(dir);
    // At least 600 s, as the Monte Carlo gives its runs: a fault that costs a retry (back to
    // the start, 50 m) must leave guidance the time to conclude by itself; a run cut off by
    // the scenario's clock is no outcome of the vehicle's.
    derived_scenario(scenario, dir, [&](YAML::Node& n) {
      n["seed"] = rows.back().seed;
      n["duration"] = std::max(sc.duration_s, 600.0);
    });
  }
  write_table(out, rows);
  if (dry) {
    for (auto& w : rows) std::printf("faults: run %d seed=%llu %s\n", w.k, static_cast<unsigned long long>(w.seed), w.spec.c_str());
    std::printf("faults: dry run: %d runs drawn from seed %llu into %s, nothing launched\n", runs,
                static_cast<unsigned long long>(seed), out.c_str());
    return 0;
  }
  std::fprintf(stderr, "faults: %d runs of %s from seed %llu, report %s\n", runs, scenario.c_str(),
               static_cast<unsigned long long>(seed), out.c_str());
  auto dir_of = [&](size_t i) { return out + "/run_" + std::to_string(rows[i].k); };
  MissionPool pool;
  pool.jobs = jobs;
  pool.count = rows.size();
  pool.argv = [&](size_t i) {
    return std::vector<std::string>{self_exe(), "mission", "run", "--scenario", dir_of(i) + "/scenario.yaml",
                                    "--report", dir_of(i), "--quiet", "--fault", rows[i].spec};
  };
  pool.log = [&](size_t i) { return dir_of(i) + "/mission.log"; };
  pool.done = [&](size_t i, int code, size_t finished) {
    Run& w = rows[i];
    read_run(w, dir_of(i), code);
    write_table(out, rows);
    std::fprintf(stderr, "faults: run %d %s: %s (%s) [%zu/%zu]\n", w.k, w.spec.c_str(), w.o.outcome.c_str(),
                 w.o.why.c_str(), finished, rows.size());
  };
  run_missions(pool);
  write_table(out, rows);
  int docked = 0, safe = 0, unsafe = 0, hard = 0, ran = 0;
  for (auto& w : rows) {
    if (!w.done) continue;
    ++ran;
    hard += w.r.hard_contacts;
    docked += w.o.outcome == "docked";
    safe += w.o.outcome == "safe";
    unsafe += w.o.outcome == "unsafe";
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::fprintf(stderr, "faults: faults.tsv in %s\n", out.c_str());
  std::printf("faults runs=%d docked=%d safe=%d unsafe=%d hard_contacts=%d wall_s=%.1f\n", ran, docked, safe, unsafe, hard,
              wall);
  return g_interrupted ? 130 : unsafe > 0 || hard > 0 ? 1 : 0;
}

}  // namespace dockline::cli
