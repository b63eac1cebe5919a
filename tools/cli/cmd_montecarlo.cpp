// dockline mission montecarlo: randomised SIL missions, launched as `mission run` one
// by one (or side by side in network namespaces), and their docking statistics.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/bringup/spawn.hpp"
#include "dockline/sim/scenario.hpp"
#include "mission.hpp"

namespace fs = std::filesystem;

namespace dockline::cli {

namespace {

double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())) - 1))];
}

}  // namespace

int mission_montecarlo(Args& a) {
  const std::string scenario = a.option("--scenario").value_or("");
  if (scenario.empty()) throw Error("usage: dockline mission montecarlo --scenario FILE --runs N --seed S [--jobs J]");
  const int runs = static_cast<int>(a.number("--runs", 10, 1, 10000));
  const auto seed = static_cast<uint64_t>(a.number("--seed", 1, 0, 1e15));
  const int jobs = static_cast<int>(a.number("--jobs", 1, 1, 16));
  const double speed = a.number("--speed", 2.0, 0.1, 20);
  const std::string out = a.option("--report").value_or("montecarlo-report");
  a.no_more_options();
  sim::load_scenario(scenario);
  fs::create_directories(out);
  // Jobs run side by side only in network namespaces of their own (each has its own
  // loopback, so each simulated camera can serve on 127.0.0.1 and DDS never mixes).
  const bool netns = jobs > 1;
  auto have_tools = [] {
    bringup::SpawnOptions so;
    so.argv = {"/bin/sh", "-c", "command -v unshare >/dev/null && command -v ip >/dev/null"};
    return bringup::wait_child(bringup::spawn(so).pid) == 0;
  };
  if (netns && (geteuid() != 0 || !have_tools()))
    throw Error("--jobs > 1 runs each mission in its own network namespace: needs root, unshare and ip");
  struct Run {
    int k;
    pid_t pid = 0;
    std::string dir;
    MissionResult r;
    bool done = false;
  };
  std::vector<Run> all;
  std::mt19937_64 rng(seed);
  for (int k = 0; k < runs; ++k) {
    Run run{k};
    run.dir = out + "/run_" + std::to_string(k);
    fs::create_directories(run.dir);
    // Draws within the ranges: currents up to 0.3 m/s, Hs up to 1 m, turbidity,
    // dock depth 2-5 m, start 30-60 m from the dock at any bearing.
    std::uniform_real_distribution<double> U(0, 1);
    const double cur = 0.3 * U(rng), cdir = 2 * M_PI * U(rng), hs = 1.0 * U(rng), att = 0.05 + 0.35 * U(rng);
    const double depth = 2.0 + 3.0 * U(rng), dist = 30 + 30 * U(rng), bearing = 2 * M_PI * U(rng), wdir = 2 * M_PI * U(rng);
    const uint64_t s = rng();
    derived_scenario(scenario, run.dir, [&](YAML::Node& n) {
      n["seed"] = s % 1000000007ULL;
      n["current"]["north"] = cur * std::cos(cdir);
      n["current"]["east"] = cur * std::sin(cdir);
      n["waves"]["hs"] = hs;
      n["waves"]["direction_deg"] = wdir * 180 / M_PI;
      n["water"]["attenuation"] = att;
      n["dock"]["component_depth"] = depth;
      const double dn = n["dock"]["north"] ? n["dock"]["north"].as<double>() : 0.0;
      const double de = n["dock"]["east"] ? n["dock"]["east"].as<double>() : 0.0;
      n["vehicle"]["start"]["north"] = dn + dist * std::cos(bearing);
      n["vehicle"]["start"]["east"] = de + dist * std::sin(bearing);
      n["vehicle"]["start"]["depth"] = 3.0;
      n["vehicle"]["start"]["yaw_deg"] = 360 * U(rng);
      n["duration"] = std::max(n["duration"] ? n["duration"].as<double>() : 300.0, 600.0);
    });
    all.push_back(run);
  }
  const std::string exe = self_exe();
  auto launch_run = [&](Run& run) {
    std::vector<std::string> cmd = {exe, "mission", "run", "--scenario", run.dir + "/scenario.yaml", "--speed",
                                    fmt("%.3f", speed), "--report", run.dir, "--quiet"};
    if (netns) {
      std::string line = "ip link set lo up && exec";
      for (auto& c : cmd) line += " '" + c + "'";
      cmd = {"/usr/bin/unshare", "--net", "/bin/sh", "-c", line};
    }
    run.pid = spawn_logged(cmd, run.dir + "/mission.log");
  };
  auto parse = [&](Run& run) {
    std::ifstream in(run.dir + "/mission.log");
    std::string line, last;
    while (std::getline(in, line))
      if (line.rfind("mission result=", 0) == 0) last = line;
    MissionResult r;
    if (last.empty()) {
      r.result = "failed";
      r.reason = "no result line (see mission.log)";
    } else {
      r = parse_result(last);
    }
    try {
      YAML::Node j = YAML::LoadFile(run.dir + "/metrics.json");
      r.hard_contacts = j["hard_contacts"].as<int>();
      r.contacts = j["contacts"].as<int>();
    } catch (const std::exception&) {
    }
    run.r = r;
    run.done = true;
  };
  size_t next = 0, finished = 0;
  std::vector<Run*> running;
  auto prev = std::signal(SIGINT, [](int) { g_interrupted = true; });
  while (finished < all.size() && !g_interrupted) {
    while (running.size() < static_cast<size_t>(jobs) && next < all.size()) {
      launch_run(all[next]);
      running.push_back(&all[next++]);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    for (auto it = running.begin(); it != running.end();) {
      if (bringup::child_exited((*it)->pid)) {
        parse(**it);
        ++finished;
        it = running.erase(it);
      } else {
        ++it;
      }
    }
    int docked = 0;
    for (auto& r : all) docked += r.done && r.r.result == "docked";
    const int bar = static_cast<int>(40.0 * static_cast<double>(finished) / static_cast<double>(all.size()));
    std::fprintf(stderr, "\r[%s%s] %zu/%zu runs, %d docked ", std::string(bar, '#').c_str(),
                 std::string(40 - bar, '.').c_str(), finished, all.size(), docked);
  }
  std::fputc('\n', stderr);
  for (auto* r : running) bringup::stop_child(r->pid, SIGINT, 25);
  std::signal(SIGINT, prev);
  // Counted by the verdict of each run (mission_verdict.hpp); a latch the truth saw while
  // the guidance had not concluded it is counted apart, not as docked.
  int docked = 0, aborted = 0, failed = 0, hard = 0, accidental = 0;
  std::vector<double> times, offsets;
  std::ofstream table(out + "/runs.tsv");
  table << "run\tresult\tguidance\ttruth\ttime_s\tfinal_offset_m\tcontact_speed_mps\tmax_contact_speed_mps\tretries"
           "\thard_contacts\twall_s\n";
  for (auto& r : all) {
    if (!r.done) continue;
    docked += r.r.result == "docked", aborted += r.r.result == "aborted", failed += r.r.result == "failed";
    accidental += r.r.truth == "latched" && r.r.guidance != "LATCHED" && r.r.guidance != "RECOVERED";
    hard += r.r.hard_contacts;
    if (r.r.result == "docked") times.push_back(r.r.time_s), offsets.push_back(r.r.final_offset_m);
    table << r.k << "\t" << r.r.result << "\t" << r.r.guidance << "\t" << r.r.truth << "\t" << fmt("%.1f", r.r.time_s) << "\t"
          << fmt("%.3f", r.r.final_offset_m) << "\t" << fmt("%.3f", r.r.contact_speed_mps) << "\t"
          << fmt("%.3f", r.r.max_contact_speed_mps) << "\t" << r.r.retries << "\t" << r.r.hard_contacts << "\t"
          << fmt("%.1f", r.r.wall_s) << "\n";
  }
  std::printf(
      "montecarlo runs=%zu docked=%d aborted=%d failed=%d accidental_latches=%d hard_contacts=%d time_p50_s=%.1f "
      "time_p95_s=%.1f offset_p95_m=%.3f\n",
      finished, docked, aborted, failed, accidental, hard, percentile(times, 0.5), percentile(times, 0.95),
      percentile(offsets, 0.95));
  return g_interrupted ? 130 : 0;
}

}  // namespace dockline::cli
