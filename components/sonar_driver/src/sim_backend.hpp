#pragma once
// The `sim` sonar backend: renders pings of the simulator's world (scenario + the
// latest ground-truth poses) with the FLS model.
#include <mutex>
#include <optional>

#include "dockline/sim/fls_model.hpp"
#include "dockline/sim/scene.hpp"
#include "sonar_backend.hpp"

namespace dockline::sonar_driver {

class SimBackend : public SonarBackend {
 public:
  SimBackend(const SonarSettings& s, const sim::Scenario& sc, const sim::Mount& mount, uint64_t seed);
  std::string name() const override { return "sim"; }
  double max_ping_rate() const override { return model_.max_ping_rate(); }
  bool ping(uint64_t n, SonarPing& out) override;
  void set_poses(const sim::WorldPoses& w);
  const sim::FlsModel& model() const { return model_; }

 private:
  static sim::FlsConfig config(const SonarSettings& s, const sim::Scenario& sc, uint64_t seed);
  sim::FlsModel model_;
  sim::FlsSceneBuilder builder_;
  sim::Mount mount_;
  std::mutex m_;
  std::optional<sim::WorldPoses> poses_;
  sim::FlsScene scene_;
};

}  // namespace dockline::sonar_driver
