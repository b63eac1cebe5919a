#pragma once
// Shared helpers of the `dockline` command line tool.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dockline/core/names.hpp"
#include "dockline/core/topic.hpp"

namespace dockline::cli {

// Argument list with simple option parsing: flags and "--key value" pairs.
class Args {
 public:
  Args(std::vector<std::string> a) : a_(std::move(a)) {}
  bool flag(const std::string& name);                       // removes it when present
  std::optional<std::string> option(const std::string& name, const std::string& alt = "");
  double number(const std::string& name, double def, double lo, double hi);
  std::vector<std::string>& rest() { return a_; }
  void no_more_options() const;                             // throws on a leftover "--x"

 private:
  std::vector<std::string> a_;
};

// The path of this dockline binary, for the child processes commands start.
std::string self_exe();

// One number in printf notation ("%.3f", "%6.1f s"): the CLI's number formatter.
std::string fmt(const char* printf_format, double x);

// A declared topic's absolute name in namespace `ns` (core's rule; the CLI is no node).
template <class T>
std::string topic_in(std::string_view ns, const Topic<T>& t) {
  return resolve_name(ns, "", t.name);
}

// Initialises the runtime for a tool (domain from $ROS_DOMAIN_ID, process name).
void init_runtime(const std::string& tool);

int cmd_launch(Args a);
int cmd_container(Args a);
int cmd_run(Args a);
int cmd_component(Args a);
int cmd_topic(Args a);
int cmd_node(Args a);
int cmd_param(Args a);
int cmd_bench(Args a);
int cmd_snapshot(Args a);
int cmd_scenario(Args a);
int cmd_eval(Args a);
int cmd_mission(Args a);   // cmd_mission.cpp: mission run|montecarlo
int cmd_guidance(Args a);  // cmd_mission.cpp: guidance graph
int cmd_record(Args a);    // cmd_record.cpp: record
int cmd_bag(Args a);       // cmd_record.cpp: bag info|recover
int cmd_play(Args a);      // cmd_record.cpp: play
int cmd_foxglove_bridge(Args a);  // cmd_record.cpp: foxglove-bridge
int cmd_security(Args a);  // cmd_security.cpp: security create_keystore|create_enclave
int cmd_plot(Args a);      // cmd_plot.cpp: plot trajectory|sonar|camera|heave

// Sub-commands implemented in their own files.
int eval_perception(Args& a);  // eval_perception.cpp
int eval_winch(Args& a);       // eval_winch.cpp
int eval_table3(Args& a);      // eval_table3.cpp
int bench_sim(Args& a);        // bench_sim.cpp
int bench_perception(Args& a); // bench_perception.cpp
int bench_record(Args& a);     // cmd_record.cpp
int bench_camera(Args& a);     // bench_camera.cpp

}  // namespace dockline::cli
