#pragma once
// Child processes: the one fork/exec of dockline (the launcher, `mission`, `bench`),
// and waiting for and stopping what it started.
#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace dockline::bringup {

// Where a child's standard output or error goes.
enum class Stream {
  Inherit,   // ours
  Pipe,      // a pipe; the parent reads it (Child::out_fd / err_fd)
  File,      // a file, created or truncated (SpawnOptions::out_file / err_file)
  Null,      // /dev/null
  ToStdout,  // stderr only: wherever stdout goes ("2>&1")
};

struct SpawnOptions {
  std::vector<std::string> argv;  // argv[0]: a path, or a name looked up on the (new) PATH
  std::optional<std::vector<std::string>> env;  // "KEY=VALUE" each; none: this process's environment
  Stream out = Stream::Inherit, err = Stream::Inherit;
  std::string out_file, err_file;
  bool own_process_group = false;  // its own group, so a signal to -pid reaches all it starts
  bool die_with_parent = false;    // SIGTERM when this process dies, even by SIGKILL (no orphans)
  bool default_signals = false;    // SIGINT, SIGTERM, SIGPIPE default and nothing blocked
};

struct Child {
  pid_t pid = -1;
  int out_fd = -1, err_fd = -1;  // read ends of Stream::Pipe outputs (close-on-exec), else -1
};

// Starts a child. Everything that allocates happens before fork(), so it is safe in a
// process with threads (DDS). An exec failure is reported on the child's stderr, exit 127.
Child spawn(const SpawnOptions& o);

// The exit code of a wait() status: the code, or 128 + the signal that ended it.
int exit_code(int wait_status);
// Waits for a child to end; its exit code.
int wait_child(pid_t pid);
// Its exit code if the child has ended, without waiting.
std::optional<int> child_exited(pid_t pid);
// Stops a child: `sig` to it, then after `timeout_s` SIGKILL to its process group;
// returns its exit code (137 when it had to be killed).
int stop_child(pid_t pid, int sig, double timeout_s);

}  // namespace dockline::bringup
