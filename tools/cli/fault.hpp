#pragma once
// One injected fault of a SIL mission (`mission run --fault SPEC`, drawn by `mission
// faults`), and the campaign's outcome of a run. Pure (no DDS), unit-tested in int_mission.
//
//   kill:NODE@T                 SIGKILL the process that hosts component NODE at simulated
//                               time T [s] (the launcher respawns it)
//   hang:NODE@T+D               SIGSTOP that process at T, SIGCONT after D wall seconds (a
//                               process stuck: its heartbeat stops too; in lockstep the
//                               world waits for it until its deadline)
//   param:NODE:NAME=VALUE@T     set a parameter at T ...
//   param:NODE:NAME=VALUE|OLD@T+D  ... and set it back to OLD D simulated seconds later
//                               (e.g. /sim/world nav_fault, /vehicle/sonar_driver sim.silent,
//                               /sim/world vehicle_leaks)
//   stall:NODE@T+D              component NODE's executor stuck in one callback for D wall
//                               seconds from T, while the rest of its process goes on
//                               (runtime fault injection: `fault.stall`, see core's
//                               component.cpp; the launch gets DOCKLINE_FAULT_INJECTION=1)
//   loss:NODE=PCT               the process hosting NODE drops PCT % (1-90) of the UDP
//                               packets it sends, for the whole run (Cyclone's
//                               Internal/Test/XmitLossiness, which a participant reads
//                               when it starts: the launch gives that one process the
//                               setting, and a respawn keeps it)
#include <cstdlib>
#include <string>

#include "dockline/base/error.hpp"

namespace dockline::cli {

struct Fault {
  std::string kind;           // kill | hang | param | stall | loss
  std::string node;           // fully qualified component name
  std::string name, value, restore;  // param: NAME=VALUE|RESTORE
  bool restores = false;      // param: set back after for_s
  double at_s = 0;            // [s] simulated time of the injection
  double for_s = 0;           // hang, stall: wall seconds stopped; param: simulated seconds until restored
  double loss_pct = 0;        // loss: [%] of the packets the process sends
  std::string spec;           // as given
};

inline Fault parse_fault(const std::string& spec) {
  auto bad = [&](const std::string& why) {
    return Error("--fault '" + spec + "': " + why +
                 " (kill:NODE@T | hang:NODE@T+D | stall:NODE@T+D | param:NODE:NAME=VALUE[|OLD]@T[+D] | loss:NODE=PCT)");
  };
  Fault f;
  f.spec = spec;
  if (spec.rfind("loss:", 0) == 0) {
    // For the whole run: no @T.
    const std::string rest = spec.substr(5);
    const auto eq = rest.rfind('=');
    if (eq == std::string::npos) throw bad("loss needs NODE=PCT");
    if (rest.find('@') != std::string::npos) throw bad("loss takes no time: it holds for the whole run (from the process's start)");
    f.kind = "loss";
    f.node = rest.substr(0, eq);
    const std::string v = rest.substr(eq + 1);
    char* end = nullptr;
    f.loss_pct = std::strtod(v.c_str(), &end);
    if (v.empty() || *end || !(f.loss_pct >= 1 && f.loss_pct <= 90)) throw bad("'" + v + "' is not a loss in % from 1 to 90");
    if (f.node.empty() || f.node[0] != '/') throw bad("NODE must be a fully qualified component name such as /vehicle/guidance");
    return f;
  }
  const auto at = spec.rfind('@');
  if (at == std::string::npos) throw bad("no @T");
  const std::string what = spec.substr(0, at), when = spec.substr(at + 1);
  auto number = [&](const std::string& s, const char* which) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end || !(v >= 0) || v > 1e6) throw bad(std::string("'") + s + "' is not a " + which + " >= 0");
    return v;
  };
  const auto plus = when.find('+');
  f.at_s = number(when.substr(0, plus), "time [s]");
  if (plus != std::string::npos) f.for_s = number(when.substr(plus + 1), "duration [s]");
  const auto c1 = what.find(':');
  if (c1 == std::string::npos) throw bad("no kind");
  f.kind = what.substr(0, c1);
  std::string rest = what.substr(c1 + 1);
  if (f.kind == "kill" || f.kind == "hang" || f.kind == "stall") {
    f.node = rest;
    if (f.kind != "kill" && f.for_s <= 0) throw bad(f.kind + " needs a duration (@T+D)");
    if (f.kind == "kill" && plus != std::string::npos) throw bad("kill takes no duration");
  } else if (f.kind == "param") {
    const auto c2 = rest.find(':');
    const auto eq = rest.find('=');
    if (c2 == std::string::npos || eq == std::string::npos || eq < c2) throw bad("param needs NODE:NAME=VALUE");
    f.node = rest.substr(0, c2);
    f.name = rest.substr(c2 + 1, eq - c2 - 1);
    f.value = rest.substr(eq + 1);
    if (const auto bar = f.value.find('|'); bar != std::string::npos) {
      f.restore = f.value.substr(bar + 1);
      f.value = f.value.substr(0, bar);
      f.restores = true;
    }
    if (f.name.empty()) throw bad("no parameter name");
    if (f.restores != (f.for_s > 0)) throw bad("a parameter set back needs both |OLD and +D");
  } else {
    throw bad("unknown kind '" + f.kind + "'");
  }
  if (f.node.empty() || f.node[0] != '/') throw bad("NODE must be a fully qualified component name such as /vehicle/guidance");
  return f;
}

// Cyclone's packet loss for one process: its CYCLONEDDS_URI, the configuration `uri` (or
// none) and a fragment that drops the given fraction (XmitLossiness: per thousand packets).
inline std::string lossy_dds_uri(const std::string& uri, double pct) {
  const std::string frag = "<Internal><HeartbeatInterval min=\"1ms\" minsched=\"1ms\">2ms</HeartbeatInterval><Test><XmitLossiness>" +
                           std::to_string(static_cast<int>(pct * 10 + 0.5)) + "</XmitLossiness></Test></Internal>";
  return uri.empty() ? frag : uri + "," + frag;
}

// A fault run's outcome, from the software's own account with the truth beside it:
//   docked  the mission docked (mission_verdict);
//   safe    not docked, but in a documented safe state that the truth agrees with: the
//           safety supervisor believes the vehicle surfaced (and the truth has it within
//           1 m of the surface), or guidance ended ABORTED or FAILED (it holds its safe
//           position clear of the dock) while the supervisor was not steering the vehicle
//           up itself; never with a hard contact;
//   unsafe  anything else (e.g. still manoeuvring when the scenario ended, or a hard contact).
struct FaultOutcome {
  std::string outcome;
  std::string why;
};
inline FaultOutcome fault_outcome(const std::string& result, const std::string& guidance, const std::string& safety,
                                  bool surfaced, double truth_depth_m, int hard_contacts) {
  if (hard_contacts > 0) return {"unsafe", std::to_string(hard_contacts) + " hard contact(s)"};
  if (result == "docked") return {"docked", "docked"};
  if (surfaced) {
    if (truth_depth_m < 1.0) return {"safe", "surfaced by the safety supervisor (" + safety + ")"};
    return {"unsafe", "the supervisor believes the vehicle surfaced but the truth has it at " + std::to_string(truth_depth_m) + " m"};
  }
  // Guidance holds its safe position only while the supervisor is not steering the vehicle
  // to the surface itself (from abort_and_surface on, only the surface counts).
  const bool supervisor_steers = safety == "abort_and_surface" || safety == "emergency_surface" || safety == "stop_thrusters";
  if (supervisor_steers)
    return {"unsafe", "the supervisor (" + safety + ") did not get the vehicle to the surface: the truth has it at " +
                          std::to_string(truth_depth_m) + " m"};
  if (guidance == "ABORTED" || guidance == "FAILED") return {"safe", "guidance " + guidance + ": holding clear of the dock"};
  return {"unsafe", "not docked and in no safe state (guidance " + guidance + ", safety " + safety + ")"};
}

}  // namespace dockline::cli
