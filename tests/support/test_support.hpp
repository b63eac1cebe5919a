#pragma once
// Helpers for dockline's tests: temporary files, child processes with captured
// output, and waiting on conditions with a deadline.
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dockline::testing {

// A fresh temporary folder, removed with the object.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

// A child process in its own process group; stdout and stderr are captured together.
class Child {
 public:
  explicit Child(std::vector<std::string> argv, std::vector<std::string> extra_env = {});
  ~Child();  // SIGKILLs the group if still running
  pid_t pid() const { return pid_; }
  // Waits until a line containing `text` was printed; returns it.
  std::optional<std::string> wait_for(const std::string& text, double timeout_s);
  std::string output();
  void signal(int sig);          // to the whole process group
  // Exit code (128+signal when killed), or nullopt if still running after the timeout.
  std::optional<int> wait_exit(double timeout_s);
  bool running();

 private:
  void reader();
  pid_t pid_ = -1;
  int fd_ = -1;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  std::string out_;
  std::optional<int> code_;
};

// Held while a test serves or reads a GigE Vision camera on 127.0.0.1: two cameras on one
// address answer at once and confuse clients. Also guards against test runs outside ctest.
class CameraLock {
 public:
  CameraLock();
  ~CameraLock();
  CameraLock(const CameraLock&) = delete;
  CameraLock& operator=(const CameraLock&) = delete;

 private:
  int fd_ = -1;
};

// Polls `pred` until true or the timeout; returns its last value.
bool wait_until(const std::function<bool()>& pred, double timeout_s, double poll_s = 0.02);

// A name no other test case (or parallel test process) uses.
std::string unique(const std::string& base);

std::string dockline_bin();
// Environment for a child that must load the product's components (not only the test ones).
std::vector<std::string> product_plugin_env();
std::string source_dir();

}  // namespace dockline::testing
