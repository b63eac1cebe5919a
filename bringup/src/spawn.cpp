#include "dockline/bringup/spawn.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "dockline/core/error.hpp"

extern char** environ;

namespace dockline::bringup {

namespace {

// The child's end (fd 1 or 2 is dup2'ed from it) and, for a pipe, the parent's end.
struct Ends {
  int child = -1, parent = -1;
};

Ends open_stream(Stream s, const std::string& file) {
  Ends e;
  int p[2];
  switch (s) {
    case Stream::Inherit:
    case Stream::ToStdout: break;
    case Stream::Pipe:
      if (pipe2(p, O_CLOEXEC) != 0) throw Error(std::string("pipe: ") + std::strerror(errno));
      e.parent = p[0], e.child = p[1];
      break;
    case Stream::File:
      e.child = open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (e.child < 0) throw Error("cannot write " + file + ": " + std::strerror(errno));
      break;
    case Stream::Null:
      e.child = open("/dev/null", O_WRONLY | O_CLOEXEC);
      if (e.child < 0) throw Error(std::string("/dev/null: ") + std::strerror(errno));
      break;
  }
  return e;
}

void close_ends(Ends& e, bool parent_too) {
  if (e.child >= 0) close(e.child), e.child = -1;
  if (parent_too && e.parent >= 0) close(e.parent), e.parent = -1;
}

}  // namespace

Child spawn(const SpawnOptions& o) {
  if (o.argv.empty()) throw Error("spawn: no command");
  // Built before fork(): after it, a child of a process with threads may only make
  // async-signal-safe calls until exec.
  std::vector<char*> av, ev;
  for (auto& a : o.argv) av.push_back(const_cast<char*>(a.c_str()));
  av.push_back(nullptr);
  if (o.env) {
    for (auto& e : *o.env) ev.push_back(const_cast<char*>(e.c_str()));
    ev.push_back(nullptr);
  }
  const std::string cannot_run = "cannot run '" + o.argv[0] + "': ";
  Ends out = open_stream(o.out, o.out_file), err;
  try {
    err = open_stream(o.err, o.err_file);
  } catch (...) {
    close_ends(out, true);
    throw;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    int e = errno;
    close_ends(out, true), close_ends(err, true);
    throw Error(std::string("fork: ") + std::strerror(e));
  }
  if (pid == 0) {
    if (o.own_process_group) setpgid(0, 0);
    if (o.die_with_parent) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);  // the parent died before prctl took effect
    }
    if (o.default_signals) {
      signal(SIGINT, SIG_DFL);
      signal(SIGTERM, SIG_DFL);
      signal(SIGPIPE, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
    }
    if (out.child >= 0) dup2(out.child, 1);
    if (err.child >= 0) dup2(err.child, 2);
    if (o.err == Stream::ToStdout) dup2(1, 2);
    if (o.env) environ = ev.data();  // execvp looks argv[0] up on the new PATH
    execvp(av[0], av.data());
    const char* why = std::strerror(errno);
    [[maybe_unused]] ssize_t n = write(2, cannot_run.data(), cannot_run.size());
    n = write(2, why, std::strlen(why));
    n = write(2, "\n", 1);
    _exit(127);
  }
  if (o.own_process_group) setpgid(pid, pid);  // also here: no race with a signal to -pid
  close_ends(out, false), close_ends(err, false);
  return Child{pid, out.parent, err.parent};
}

int exit_code(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 255;
}

int wait_child(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(std::string("waitpid: ") + std::strerror(errno));
  return exit_code(status);
}

std::optional<int> child_exited(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, WNOHANG) == pid) return exit_code(status);
  return std::nullopt;
}

int stop_child(pid_t pid, int sig, double timeout_s) {
  kill(pid, sig);
  for (double t = 0; t < timeout_s; t += 0.1) {
    if (auto code = child_exited(pid)) return *code;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(-pid, SIGKILL);  // its group, where it has one
  kill(pid, SIGKILL);
  return wait_child(pid);
}

}  // namespace dockline::bringup
