#pragma once
// Inputs from another process may carry anything its writer put there: a consumer that
// acts on a value (guidance, fusion) checks it first. A rejected sample is counted as
// dropped and never acted on (issue 16: malformed samples).
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>

namespace dockline {

inline bool all_finite(std::initializer_list<double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

inline bool all_finite(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Says whether a rejection is worth a log line: the first one and every 100th after it.
class RejectLog {
 public:
  bool should_log() { return n_++ % 100 == 0; }
  uint64_t count() const { return n_; }

 private:
  uint64_t n_ = 0;
};

}  // namespace dockline
