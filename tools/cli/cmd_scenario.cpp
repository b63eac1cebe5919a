// scenario keys | check FILE: the SIL world description, documented and validated.
#include <cstdio>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/sim/scenario.hpp"

namespace dockline::cli {

int cmd_scenario(Args a) {
  a.no_more_options();
  auto& r = a.rest();
  if (r.size() == 1 && r[0] == "keys") {
    for (auto& s : sim::scenario_schema().specs()) {
      std::string def = s.default_value ? to_yaml_text(*s.default_value) : "(required)";
      std::string range;
      if (s.min || s.max) range = " [" + (s.min ? bound_text(s, *s.min) : "") + ", " + (s.max ? bound_text(s, *s.max) : "") + "]";
      std::printf("%-30s %-9s %-6s %-10s%s  %s\n", s.name.c_str(), param_type_name(s.type), s.unit.c_str(), def.c_str(),
                  range.c_str(), s.description.c_str());
    }
    return 0;
  }
  if (r.size() == 2 && r[0] == "check") {
    try {
      auto sc = sim::load_scenario(r[1]);
      std::printf("%s: ok (%s): vehicle at [%.1f, %.1f, %.1f] m, component at %.2f m, Hs %.2f m\n", r[1].c_str(),
                  sc.name.c_str(), sc.vehicle_start.x(), sc.vehicle_start.y(), sc.vehicle_start.z(), sc.component_depth,
                  sc.wave_hs);
      return 0;
    } catch (const Error& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  }
  throw Error("usage: dockline scenario keys | dockline scenario check FILE");
}

}  // namespace dockline::cli
