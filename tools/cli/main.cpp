// dockline: one binary for running and inspecting the system.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/core/runtime.hpp"

namespace dockline::cli {

static const char* kUsage = R"(usage: dockline COMMAND ...

running
  launch FILE [name:=value ...]      start the processes of a launch file
  run TYPE [--name N] [--ns NS] [--params-file F ...] [-p key:=value ...]
                                     run one component alone in this process
  container --spec FILE              (used by launch) run the components of a spec
  component list [-v]                registered component types and their parameters
  component params TYPE              a component's parameters as a Markdown table (READMEs embed it)

introspection (reads the DDS graph directly, no daemon)
  topic list [-v]                    topics with types, writer/reader counts, QoS, hosts
  topic info TOPIC                   writers and readers of one topic
  topic echo TOPIC [-n N] [--json] [--discovered]
                                     print samples of any type (others' types from DDS type discovery)
  topic pub TOPIC 'YAML' [--type T] [--rate HZ] [-n N | --once] [--qos P] [--wait S]
                                     publish a sample given as YAML (field names as topic echo prints)
  topic hz TOPIC [--window S] [-n N] rate, jitter and sizes of a topic
  node list [-v]                     components from their heartbeats
  param list NODE                    parameters of a component
  param get NODE NAME
  param set NODE NAME VALUE          change a parameter at run time (validated)
  snapshot TOPIC -o FILE.png         one sonar ping (fan with range rings) or camera frame as PNG

simulation
  scenario keys                      every scenario key with type, unit, default, range
  scenario check FILE                validate a scenario file (file:line: key: what is wrong)

mission (SIL)
  mission run --scenario F [--seed N] [--speed X] [--report DIR] [--dry-run] [--attach] [--radio-file F]
                                     launch the simulated system, dock once, report (last line key=value);
                                     --attach: judge a system launched elsewhere (tools/systest.sh)
  mission montecarlo --scenario F --runs N --seed S [--jobs J] [--speed X] [--report DIR]
                    [--shard K/N] [--rerun SEED] [--dry-run]
                                     randomised missions around the scenario, docking statistics
                                     (last line key=value); runs.tsv, campaign.json, campaign.png;
                                     --shard: runs k with k % N == K; --rerun: the run of that seed
  mission merge DIR... [--report OUT]
                                     join shards' reports into the campaign's (last line key=value)
  guidance graph -o FILE.png|.dot    the docking state machine (active state highlighted when running)

recording
  record -o FILE.mcap [TOPIC ... | --all] [--duration S] [--split-size MB] [--compression zstd|lz4|none] [--foxglove]
                                     record topics to MCAP (CDR payloads, omgidl schemas; --foxglove:
                                     also images, sonar fans and poses in Foxglove's schemas on /foxglove/...)
  bag info BAG                       topics, types, counts, rates, duration, size, attachments, metadata
  bag echo BAG TOPIC [-n N] [--json] [--full]
                                     print a recording's messages (dockline, ros2msg and omgidl schemas)
  bag recover FILE [-o OUT]          make a cut-off recording readable up to its last complete chunk
  play BAG [--rate R] [--loop] [--topics T ...] [--start S] [--duration S] [--wait-for-readers S] [--no-progress]
                                     republish a recording with its QoS and its clock
  plot trajectory|sonar|camera|heave FILE.mcap [--at S] -o OUT.png
  foxglove-bridge [TOPIC ...] [--address A] [--port P] [--client-queue MB] [--no-foxglove-channels]
                                     serve topics live to Foxglove (WebSocket, foxglove.websocket.v1)

security (DDS Security, SROS2's keystore layout; ROS_SECURITY_ENABLE, _STRATEGY, _KEYSTORE, _ENCLAVE_OVERRIDE)
  security create_keystore DIR [--policy F]   CA, governance and every enclave of the policy (config/security/policy.yaml)
  security create_enclave DIR NAME [--policy F]
                                     one more enclave (key, certificate, signed permissions)

evaluation (last line: key=value pairs)
  eval perception [--scenario F] [--seed N] [--start M] [--speed MPS]
                                     detectors and fusion on a straight approach vs ground truth
  eval table3 [--seed N] [--rows pool,sea] [--bins] [--pool F] [--sea F]
                                     the paper's Table 3 in the calibrated pool and sea, paper beside measured
  eval winch [--sensors pressure|pressure+imu] [--hs M] [--tp S] [--duration S] [--seed N] [--wave-pressure]
                                     heave compensation and kill switch on the simulated dock

benchmarks (last line: key=value pairs)
  bench transport --size BYTES --rate HZ --duration S [--mode inter|intra] [--ddsperf]
                                     (rate 0: as fast as the transport takes; --ddsperf: run
                                     Cyclone's ddsperf with the same settings as the reference)
  bench sim [--scenario F] [--duration S] [--sonar-rate HZ] [--camera-rate HZ]
                                     simulated seconds per wall second with sonar and camera rendering
  bench perception [--seconds S]     detector frame rates on one core (FLS 512x500, 768x2000; camera full res)
  bench record [--duration S]        camera frames at 4 Hz + sonar at 15 Hz from another process into MCAP

environment: ROS_DOMAIN_ID (default 0), CYCLONEDDS_URI (e.g. file://.../config/dds/loopback.xml),
             DOCKLINE_PLUGIN_PATH (extra component folders), DOCKLINE_LOG_LEVEL (info)
)";

bool Args::flag(const std::string& name) {
  for (auto it = a_.begin(); it != a_.end(); ++it)
    if (*it == name) {
      a_.erase(it);
      return true;
    }
  return false;
}

std::optional<std::string> Args::option(const std::string& name, const std::string& alt) {
  for (std::size_t i = 0; i < a_.size(); ++i)
    if (a_[i] == name || (!alt.empty() && a_[i] == alt)) {
      if (i + 1 >= a_.size()) throw Error("option " + a_[i] + " needs a value");
      std::string v = a_[i + 1];
      a_.erase(a_.begin() + static_cast<long>(i), a_.begin() + static_cast<long>(i) + 2);
      return v;
    }
  return std::nullopt;
}

double Args::number(const std::string& name, double def, double lo, double hi) {
  auto v = option(name);
  if (!v) return def;
  char* end = nullptr;
  double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end) throw Error(name + ": '" + *v + "' is not a number");
  if (d < lo || d > hi) throw Error(name + ": " + *v + " is out of range [" + fmt("%.10g", lo) + ", " + fmt("%.10g", hi) + "]");
  return d;
}

void Args::no_more_options() const {
  for (auto& s : a_)
    if (s.size() > 1 && s[0] == '-' && !(s[1] >= '0' && s[1] <= '9')) throw Error("unknown option '" + s + "'");
}

std::string self_exe() {
  char buf[4096];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw Error("cannot find the dockline executable (/proc/self/exe)");
  return std::string(buf, static_cast<size_t>(n));
}

std::string fmt(const char* printf_format, double x) {
  char b[64];
  std::snprintf(b, sizeof b, printf_format, x);
  return b;
}

void init_runtime(const std::string& tool) {
  RuntimeOptions o;
  o.process_name = "dockline " + tool;
  Runtime::init(o);
}

}  // namespace dockline::cli

int main(int argc, char** argv) {
  using namespace dockline::cli;
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty() || a[0] == "-h" || a[0] == "--help" || a[0] == "help") {
    std::fputs(kUsage, a.empty() ? stderr : stdout);
    return a.empty() ? 2 : 0;
  }
  std::string cmd = a[0];
  a.erase(a.begin());
  int rc = 2;
  try {
    if (cmd == "launch") rc = cmd_launch(Args(a));
    else if (cmd == "container") rc = cmd_container(Args(a));
    else if (cmd == "run") rc = cmd_run(Args(a));
    else if (cmd == "component") rc = cmd_component(Args(a));
    else if (cmd == "topic") rc = cmd_topic(Args(a));
    else if (cmd == "node") rc = cmd_node(Args(a));
    else if (cmd == "param") rc = cmd_param(Args(a));
    else if (cmd == "bench") rc = cmd_bench(Args(a));
    else if (cmd == "snapshot") rc = cmd_snapshot(Args(a));
    else if (cmd == "scenario") rc = cmd_scenario(Args(a));
    else if (cmd == "eval") rc = cmd_eval(Args(a));
    else if (cmd == "mission") rc = cmd_mission(Args(a));
    else if (cmd == "guidance") rc = cmd_guidance(Args(a));
    else if (cmd == "record") rc = cmd_record(Args(a));
    else if (cmd == "bag") rc = cmd_bag(Args(a));
    else if (cmd == "play") rc = cmd_play(Args(a));
    else if (cmd == "foxglove-bridge") rc = cmd_foxglove_bridge(Args(a));
    else if (cmd == "security") rc = cmd_security(Args(a));
    else if (cmd == "plot") rc = cmd_plot(Args(a));
    else {
      std::fprintf(stderr, "dockline: unknown command '%s'\n\n%s", cmd.c_str(), kUsage);
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dockline %s: %s\n", cmd.c_str(), e.what());
    rc = 2;
  }
  dockline::Runtime::shutdown();
  return rc;
}
