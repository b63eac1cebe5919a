#include "dockline/sim/briefing.hpp"

#include <algorithm>
#include <cmath>

#include "dockline/base/rng.hpp"

namespace dockline::sim {

namespace {
constexpr uint64_t kBriefingStream = 0xB81EF;  // keys the briefing's stream apart from the sensors'

// Two independent standard normals (Box-Muller); 1 - u keeps the logarithm finite.
Eigen::Vector2d normal_pair(Rng& r) {
  const double rad = std::sqrt(-2.0 * std::log(1.0 - r.uniform())), a = 2 * M_PI * r.uniform();
  return {rad * std::cos(a), rad * std::sin(a)};
}
}  // namespace

OperatorBriefing operator_briefing(const Scenario& sc) {
  Rng r = Rng::keyed(sc.seed, kBriefingStream, 0);
  const Eigen::Vector2d h = normal_pair(r), z = normal_pair(r);
  OperatorBriefing b;
  b.dock_ne = sc.dock_ne + sc.operator_dock_sigma_h * h;
  b.dock_depth = std::max(0.0, sc.component_depth + sc.operator_depth_sigma * z.x());
  return b;
}

}  // namespace dockline::sim
