#include "dockline/safety/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dockline::safety {

namespace {
// NavState__STATUS_* (navigation.idl); the component checks that they agree.
constexpr uint32_t kNavValid = 1, kDvlValid = 2, kDepthValid = 4, kAltitudeValid = 16;

constexpr const char* kLevelNames[kLevelCount] = {"ok", "informative", "abort_mission", "abort_and_surface",
                                                  "emergency_surface", "stop_thrusters"};
constexpr const char* kRuleNames[kRuleCount] = {"navigation", "depth_sensor", "dvl",         "altitude_sensor",
                                                "max_depth",  "min_altitude", "mission_timeout", "water_leak",
                                                "leak_sensor", "component"};

std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
}  // namespace

const char* level_name(Level l) { return kLevelNames[static_cast<int>(l)]; }
const char* rule_name(Rule r) { return kRuleNames[static_cast<int>(r)]; }

std::optional<Level> parse_level(const std::string& s) {
  for (int i = 0; i < kLevelCount; ++i)
    if (s == kLevelNames[i]) return static_cast<Level>(i);
  return std::nullopt;
}

Supervisor::Supervisor(Config c, double wall_start) : cfg_(std::move(c)), wall_start_(wall_start) {
  st_.depth = NAN;
}

void Supervisor::on_nav(double t, double depth, double altitude, uint32_t bits) {
  nav_t_ = t;
  nav_depth_ = depth, nav_altitude_ = altitude, nav_bits_ = bits;
  auto track = [&](std::optional<double>& since, bool ok) {
    if (ok) since.reset();
    else if (!since) since = t;
  };
  track(dvl_bad_since_, (bits & kDvlValid) != 0);
  track(alt_bad_since_, (bits & kAltitudeValid) != 0 && std::isfinite(altitude));
}

void Supervisor::on_pressure(double t, double depth) {
  press_t_ = t;
  press_depth_ = depth;
}

void Supervisor::on_leaks(double t, const std::vector<std::pair<std::string, bool>>& sensors) {
  leak_t_ = t;
  wet_.clear();
  for (auto& [name, wet] : sensors)
    if (wet) wet_.push_back(name);
}

void Supervisor::on_mission(double, bool running, double elapsed) {
  mission_running_ = running;
  mission_elapsed_ = elapsed;
}

void Supervisor::on_heartbeat(double wall, const std::string& node, bool error, const std::string& reason, double busy_s) {
  auto& h = heard_[node];
  h.busy_s = std::isfinite(busy_s) && busy_s > 0 ? busy_s : 0;
  if (error && !h.error) h.error_since = wall;
  h.wall = wall;
  h.error = error;
  h.reason = reason;
}

const Status& Supervisor::evaluate(double t, double wall) {
  std::vector<Finding> found;
  auto add = [&](Rule r, std::string detail) { found.push_back({r, cfg_.level[static_cast<int>(r)], std::move(detail)}); };
  // Sources are armed by their first sample: before it there is nothing to lose (the
  // component watch catches a source that never starts).
  if (nav_t_) {
    const double age = t - *nav_t_;
    if (age > cfg_.nav_timeout) add(Rule::Navigation, "nav/state " + f1(age) + " s old (limit " + f1(cfg_.nav_timeout) + " s)");
    else if (!(nav_bits_ & kNavValid)) add(Rule::Navigation, "nav/state says the solution is not valid");
  }
  if (press_t_) {
    const double age = t - *press_t_;
    if (age > cfg_.depth_timeout) add(Rule::DepthSensor, "nav/pressure " + f1(age) + " s old (limit " + f1(cfg_.depth_timeout) + " s)");
  }
  if (nav_t_ && !(nav_bits_ & kDepthValid)) add(Rule::DepthSensor, "nav/state says the depth sensor is not valid");
  if (dvl_bad_since_ && t - *dvl_bad_since_ > cfg_.dvl_timeout)
    add(Rule::Dvl, "no DVL bottom lock for " + f1(t - *dvl_bad_since_) + " s (limit " + f1(cfg_.dvl_timeout) + " s)");
  if (alt_bad_since_ && t - *alt_bad_since_ > cfg_.altitude_timeout)
    add(Rule::AltitudeSensor, "no altitude for " + f1(t - *alt_bad_since_) + " s (limit " + f1(cfg_.altitude_timeout) + " s)");
  // Depth: the pressure sensor when it is fresh, else navigation's.
  const bool press_fresh = press_t_ && t - *press_t_ <= cfg_.depth_timeout;
  const bool nav_fresh = nav_t_ && t - *nav_t_ <= cfg_.nav_timeout;
  st_.depth = press_fresh ? press_depth_ : nav_fresh ? nav_depth_ : NAN;
  if (std::isfinite(st_.depth) && st_.depth > cfg_.max_depth)
    add(Rule::MaxDepth, "depth " + f1(st_.depth) + " m beyond " + f1(cfg_.max_depth) + " m");
  if (nav_fresh && (nav_bits_ & kAltitudeValid) && std::isfinite(nav_altitude_) && nav_altitude_ < cfg_.min_altitude)
    add(Rule::MinAltitude, "altitude " + f1(nav_altitude_) + " m below " + f1(cfg_.min_altitude) + " m");
  if (mission_running_ && mission_elapsed_ > cfg_.mission_timeout)
    add(Rule::MissionTimeout, "mission running for " + f1(mission_elapsed_) + " s (limit " + f1(cfg_.mission_timeout) + " s)");
  if (!wet_.empty()) {
    std::string w;
    for (auto& n : wet_) w += (w.empty() ? "" : ", ") + n;
    add(Rule::WaterLeak, "water in " + w);
  }
  if (leak_t_ && t - *leak_t_ > cfg_.leak_timeout)
    add(Rule::LeakSensor, "leak sensors silent for " + f1(t - *leak_t_) + " s (limit " + f1(cfg_.leak_timeout) + " s)");
  for (auto& [node, level] : cfg_.components) {
    auto it = heard_.find(node);
    std::string why;
    if (it == heard_.end()) {
      if (wall - wall_start_ > cfg_.startup_grace) why = node + " never heard of (" + f1(wall - wall_start_) + " s)";
    } else if (wall - it->second.wall > cfg_.heartbeat_timeout) {
      why = node + " silent for " + f1(wall - it->second.wall) + " s (limit " + f1(cfg_.heartbeat_timeout) + " s)";
    } else if (it->second.busy_s > cfg_.busy_timeout) {
      // Alive (it beats) but stuck: its executor has been in one callback this long.
      why = node + " stuck in one callback for " + f1(it->second.busy_s) + " s (limit " + f1(cfg_.busy_timeout) + " s)";
    } else if (it->second.error && wall - it->second.error_since > cfg_.error_timeout) {
      why = node + " in ERROR for " + f1(wall - it->second.error_since) + " s: " + it->second.reason;
    }
    if (!why.empty()) found.push_back({Rule::Component, level, why});
  }
  st_.active = std::move(found);
  st_.active_level = Level::Ok;
  for (auto& f : st_.active) {
    if (f.level > st_.active_level) st_.active_level = f.level;
    // Informative findings are not latched: they are reported while they last.
    if (f.level > st_.level && f.level > Level::Informative) {
      st_.level = f.level;
      st_.reason = std::string(rule_name(f.rule)) + ": " + f.detail;
    }
  }
  st_.surfaced = std::isfinite(st_.depth) && st_.depth < cfg_.surface_depth;
  return st_;
}

void Supervisor::reset(double t, double wall) {
  st_.level = Level::Ok;
  st_.reason.clear();
  evaluate(t, wall);
}

}  // namespace dockline::safety
