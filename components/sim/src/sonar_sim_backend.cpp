#include "sonar_sim_backend.hpp"

namespace dockline::sim {

using sonar_driver::SonarPing;
using sonar_driver::SonarSettings;

FlsConfig SonarSimBackend::config(const SonarSettings& s, const sim::Scenario& sc, uint64_t seed) {
  FlsConfig c;
  c.beams = s.beams;
  c.bins = s.bins;
  c.min_range = s.min_range;
  c.max_range = s.max_range;
  c.gain_db = s.gain_db;
  c.fov_h = s.fov_h;
  c.fov_v = s.fov_v;
  c = fls_config_for(sc, c);
  c.seed = seed;
  return c;
}

SonarSimBackend::SonarSimBackend(const SonarSettings& s, const Scenario& sc, const SensorMount& mount, uint64_t seed)
    : model_(config(s, sc, seed)), builder_(sc, DockGeometry{}), mount_(mount) {}

void SonarSimBackend::set_poses(const WorldPoses& w) {
  std::lock_guard lk(m_);
  poses_ = w;
}

bool SonarSimBackend::ping(uint64_t n, int64_t, SonarPing& out) {
  WorldPoses w;
  {
    std::lock_guard lk(m_);
    if (!poses_ || (silenced_ && silenced_())) return false;
    w = *poses_;
  }
  builder_.build(w, mount_, scene_);
  model_.render(scene_, n, out.image);
  out.azimuths = model_.beam_azimuths();
  out.ranges = model_.bin_ranges();
  out.range_resolution = model_.range_resolution();
  out.beam_width = model_.beam_width();
  return true;
}

}  // namespace dockline::sim
