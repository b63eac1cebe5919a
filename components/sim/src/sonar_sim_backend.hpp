#pragma once
#include <functional>
// The simulator's sonar backend for sonar_driver::SonarDriver: renders pings of the
// simulated world (scenario + the latest poses) with the FLS model. Registered as
// `sim` by sonar_sim_backend_component.cpp, which feeds it the world's poses.
#include <mutex>
#include <optional>

#include "dockline/base/frames.hpp"
#include "dockline/sim/fls_model.hpp"
#include "dockline/sim/scene.hpp"
#include "dockline/sonar_driver/sonar_backend.hpp"

namespace dockline::sim {

class SonarSimBackend : public sonar_driver::SonarBackend {
 public:
  SonarSimBackend(const sonar_driver::SonarSettings& s, const Scenario& sc, const SensorMount& mount, uint64_t seed);
  std::string name() const override { return "sim"; }
  bool live() const override { return false; }
  double max_ping_rate() const override { return model_.max_ping_rate(); }
  bool ping(uint64_t n, int64_t t_ns, sonar_driver::SonarPing& out) override;
  void set_poses(const WorldPoses& w);
  // Fault injection: while this says so, no ping comes (a sonar gone silent).
  void set_silenced(std::function<bool()> f) { silenced_ = std::move(f); }
  const FlsModel& model() const { return model_; }

 private:
  static FlsConfig config(const sonar_driver::SonarSettings& s, const Scenario& sc, uint64_t seed);
  FlsModel model_;
  FlsSceneBuilder builder_;
  SensorMount mount_;
  std::mutex m_;
  std::optional<WorldPoses> poses_;
  FlsScene scene_;
  std::function<bool()> silenced_;
};

}  // namespace dockline::sim
