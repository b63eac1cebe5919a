#pragma once
// Runs a LaunchPlan: starts processes in dependency order once their
// dependencies are ready, prefixes their output with their names, respawns with
// back-off, and shuts everything down on SIGINT/SIGTERM (SIGINT to each process
// group, SIGKILL after the timeout).
#include <string>

#include "dockline/bringup/launch.hpp"

namespace dockline::bringup {

struct RunOptions {
  std::string dockline_exe;   // the `dockline` binary that runs containers
  bool verbose = false;
};

// Returns the launcher's exit code: 0 when everything ended cleanly, 1 when a
// process failed, a dependency timed out, or a process had to be killed.
int run_launch(const LaunchPlan& plan, const RunOptions& opts);

}  // namespace dockline::bringup
