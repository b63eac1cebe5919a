#include "test_support.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

extern char** environ;

namespace dockline::testing {

TempDir::TempDir() {
  char t[] = "/tmp/dockline-test-XXXXXX";
  path_ = mkdtemp(t);
}
TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}
std::string TempDir::write(const std::string& name, const std::string& text) const {
  std::string p = path_ + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(p).parent_path());
  std::ofstream(p) << text;
  return p;
}

Child::Child(std::vector<std::string> argv, std::vector<std::string> extra_env) {
  int p[2];
  if (pipe(p) != 0) throw std::runtime_error("pipe");
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);
    dup2(p[1], 1);
    dup2(p[1], 2);
    close(p[0]);
    close(p[1]);
    for (auto& e : extra_env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> av;
    for (auto& a : argv) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    execvp(av[0], av.data());
    _exit(127);
  }
  setpgid(pid_, pid_);
  close(p[1]);
  fd_ = p[0];
  thread_ = std::thread([this] { reader(); });
}

Child::~Child() {
  if (running()) {
    kill(-pid_, SIGKILL);
    wait_exit(10);
  }
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) close(fd_);
}

void Child::reader() {
  char buf[4096];
  while (true) {
    ssize_t n = read(fd_, buf, sizeof buf);
    if (n <= 0) break;
    std::lock_guard lk(m_);
    out_.append(buf, static_cast<std::size_t>(n));
    cv_.notify_all();
  }
}

std::optional<std::string> Child::wait_for(const std::string& text, double timeout_s) {
  std::unique_lock lk(m_);
  std::optional<std::string> line;
  cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] {
    auto p = out_.find(text);
    if (p == std::string::npos) return false;
    auto a = out_.rfind('\n', p);
    auto b = out_.find('\n', p);
    line = out_.substr(a == std::string::npos ? 0 : a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
    return true;
  });
  return line;
}

std::string Child::output() {
  std::lock_guard lk(m_);
  return out_;
}

void Child::signal(int sig) {
  if (pid_ > 0) kill(-pid_, sig);
}

std::optional<int> Child::wait_exit(double timeout_s) {
  if (code_) return code_;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    int st;
    pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      if (thread_.joinable()) thread_.join();
      return code_;
    }
    if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

bool Child::running() { return !code_ && !wait_exit(0); }

CameraLock::CameraLock() : fd_(open("/tmp/dockline-fake-camera.lock", O_CREAT | O_RDWR | O_CLOEXEC, 0666)) {
  if (fd_ < 0 || flock(fd_, LOCK_EX) != 0) throw std::runtime_error("cannot lock /tmp/dockline-fake-camera.lock");
}
CameraLock::~CameraLock() {
  if (fd_ >= 0) close(fd_);  // releases the lock
}

bool wait_until(const std::function<bool()>& pred, double timeout_s, double poll_s) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() > deadline) return pred();
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

std::string unique(const std::string& base) {
  static std::atomic<int> n{0};
  return base + "_" + std::to_string(getpid()) + "_" + std::to_string(n++);
}

std::string dockline_bin() { return DOCKLINE_BIN; }
std::vector<std::string> product_plugin_env() {
  return {"DOCKLINE_PLUGIN_PATH=" + std::string(DOCKLINE_TEST_PLUGIN_DIR) + "/../dockline"};
}
std::string source_dir() { return DOCKLINE_SOURCE_DIR; }

}  // namespace dockline::testing
