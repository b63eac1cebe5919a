#pragma once
// Inputs from another process may carry anything its writer put there: a consumer that
// acts on a value (guidance, fusion) checks it first, and hands what fails to
// Context::reject_input (issue 16: malformed samples).
#include <cmath>
#include <cstddef>
#include <initializer_list>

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

}  // namespace dockline
