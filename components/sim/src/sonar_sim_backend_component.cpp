// Registers the simulator's sonar backend (`backend: sim` of sonar_driver::SonarDriver):
// it renders what the sonar would see from the simulator's ground truth, which stands in
// for the sea. This glue is the only place where the sonar path touches the truth.
#include "dockline/core/component.hpp"
#include "dockline/sim/scenario.hpp"
#include "dockline/topics.hpp"
#include "sonar_sim_backend.hpp"
#include "truth_component.hpp"

namespace dockline::sim {
namespace {

std::unique_ptr<sonar_driver::SonarBackend> create(Context& ctx, sonar_driver::SonarSettings& s) {
  auto& p = ctx.params();
  const auto file = p.get<std::string>("sim.scenario");
  if (file.empty()) throw Error("backend 'sim' needs the parameter 'sim.scenario'");
  const Scenario sc = load_scenario(file);
  s.sound_speed = sc.sound_speed;
  const auto seed = static_cast<uint64_t>(p.get<int64_t>("sim.seed"));
  auto b = std::make_unique<SonarSimBackend>(s, sc, vehicle_mounts(p).sonar, seed ? seed : sonar_seed(sc));
  auto* raw = b.get();
  raw->set_silenced([&p] { return p.get<bool>("sim.silent"); });
  ctx.subscribe(topics::kGroundTruth,
                [raw](const MsgPtr<topics::m::GroundTruth>& g) { raw->set_poses(poses_from_truth(*g)); });
  return b;
}

const bool registered = sonar_driver::SonarBackends::add(
    {"sim", "renders pings of the SIL world (follows /sim ground truth)",
     [](ParamSchema& s) {
       s.add_string("sim.scenario", "", "sim backend: the scenario file the simulator runs").read_only()
           .add_int("sim.seed", 0, "", "sim backend: noise seed (0: the scenario's)").range(0, 1e15).read_only()
           .add_bool("sim.silent", false, "sim backend: no pings while true (fault injection: a silent sonar)");
     },
     &create});

}  // namespace
}  // namespace dockline::sim
