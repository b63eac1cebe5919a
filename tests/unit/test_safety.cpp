// The safety supervisor's rules (components/safety, no DDS): each documented rule raises
// its level, levels latch until RESET, informative findings do not.
#include <catch2/catch.hpp>

#include <cmath>

#include "dockline/safety/supervisor.hpp"

using namespace dockline::safety;

namespace {
constexpr uint32_t kAllValid = 1 | 2 | 4 | 8 | 16 | 32;

// A healthy vehicle at 3 m, 10 m above the seabed, with guidance and fusion alive.
struct Healthy {
  Config cfg;
  Supervisor sup;
  Healthy() : cfg(make()), sup(cfg, 0.0) {}
  static Config make() {
    Config c;
    c.heartbeat_timeout = 3.0;
    c.components["/vehicle/guidance"] = Level::AbortAndSurface;
    c.components["/vehicle/fusion"] = Level::Informative;
    return c;
  }
  void feed(double t, double wall, double depth = 3.0, double altitude = 10.0, uint32_t bits = kAllValid) {
    sup.on_nav(t, depth, altitude, bits);
    sup.on_pressure(t, depth);
    sup.on_leaks(t, {{"battery", false}, {"hull", false}});
    sup.on_heartbeat(wall, "/vehicle/guidance", false, "");
    sup.on_heartbeat(wall, "/vehicle/fusion", false, "");
  }
  bool has(Rule r) const {
    for (auto& f : sup.status().active)
      if (f.rule == r) return true;
    return false;
  }
};
}  // namespace

TEST_CASE("a healthy vehicle is at level ok with no rule active") {
  Healthy h;
  for (int i = 0; i < 50; ++i) h.feed(i * 0.1, i * 0.1);
  auto& st = h.sup.evaluate(5.0, 5.0);
  CHECK(st.level == Level::Ok);
  CHECK(st.active.empty());
  CHECK(st.depth == Approx(3.0));
  CHECK_FALSE(st.surfaced);
}

TEST_CASE("navigation older than its timeout is an emergency surface, latched until reset") {
  Healthy h;
  h.feed(0, 0);
  // Everything but navigation keeps coming.
  for (int i = 1; i <= 25; ++i) {
    h.sup.on_pressure(i * 0.1, 3.0);
    h.sup.on_heartbeat(i * 0.1, "/vehicle/guidance", false, "");
    h.sup.on_heartbeat(i * 0.1, "/vehicle/fusion", false, "");
  }
  CHECK(h.sup.evaluate(1.9, 1.9).level == Level::Ok);
  auto& st = h.sup.evaluate(2.5, 2.5);
  CHECK(st.level == Level::EmergencySurface);
  CHECK(h.has(Rule::Navigation));
  CHECK(st.reason.find("navigation: nav/state 2.5 s old") == 0);
  // Navigation back: the rule clears, the level stays until an operator resets it.
  h.feed(2.6, 2.6);
  CHECK(h.sup.evaluate(2.6, 2.6).level == Level::EmergencySurface);
  CHECK_FALSE(h.has(Rule::Navigation));
  h.sup.reset(2.7, 2.7);
  CHECK(h.sup.status().level == Level::Ok);
}

TEST_CASE("a reset while a rule is still active keeps that rule's level") {
  Healthy h;
  h.feed(0, 0, 12.0);  // beyond max_depth 10 m
  CHECK(h.sup.evaluate(0.1, 0.1).level == Level::AbortAndSurface);
  h.sup.reset(0.2, 0.2);
  CHECK(h.sup.status().level == Level::AbortAndSurface);
  CHECK(h.sup.status().reason.find("max_depth: depth 12.0 m beyond 10.0 m") == 0);
}

TEST_CASE("each sensor and limit rule raises its own level") {
  SECTION("depth sensor flagged not valid by navigation") {
    Healthy h;
    h.feed(0, 0, 3.0, 10.0, kAllValid & ~4u);
    CHECK(h.sup.evaluate(0.1, 0.1).level == Level::EmergencySurface);
    CHECK(h.has(Rule::DepthSensor));
  }
  SECTION("DVL without bottom lock for longer than dvl_timeout") {
    Healthy h;
    for (int i = 0; i <= 110; ++i) h.feed(i * 0.1, i * 0.1, 3.0, 10.0, kAllValid & ~2u);
    CHECK(h.has(Rule::Dvl) == false);
    CHECK(h.sup.evaluate(11.0, 11.0).level == Level::AbortAndSurface);
    CHECK(h.has(Rule::Dvl));
  }
  SECTION("altitude lost is informative: reported, not latched") {
    Healthy h;
    for (int i = 0; i <= 110; ++i) h.feed(i * 0.1, i * 0.1, 3.0, NAN, kAllValid);
    auto& st = h.sup.evaluate(11.0, 11.0);
    CHECK(h.has(Rule::AltitudeSensor));
    CHECK(st.active_level == Level::Informative);
    CHECK(st.level == Level::Ok);
  }
  SECTION("too close to the seabed") {
    Healthy h;
    h.feed(0, 0, 3.0, 0.3);
    CHECK(h.sup.evaluate(0.1, 0.1).level == Level::AbortAndSurface);
    CHECK(h.has(Rule::MinAltitude));
  }
  SECTION("a mission running past its timeout") {
    Healthy h;
    h.feed(0, 0);
    h.sup.on_mission(0, true, 901);
    CHECK(h.sup.evaluate(0.1, 0.1).level == Level::AbortAndSurface);
    CHECK(h.has(Rule::MissionTimeout));
    h.sup.on_mission(0.2, false, 901);  // ended: the rule clears
    h.sup.evaluate(0.3, 0.3);
    CHECK_FALSE(h.has(Rule::MissionTimeout));
  }
  SECTION("water in a compartment") {
    Healthy h;
    h.feed(0, 0);
    h.sup.on_leaks(0.05, {{"battery", true}, {"hull", false}});
    auto& st = h.sup.evaluate(0.1, 0.1);
    CHECK(st.level == Level::EmergencySurface);
    CHECK(st.reason == "water_leak: water in battery");
  }
  SECTION("leak sensors that fall silent are informative") {
    Healthy h;
    h.feed(0, 0);
    for (int i = 1; i <= 60; ++i) {
      h.sup.on_nav(i * 0.1, 3.0, 10.0, kAllValid);
      h.sup.on_pressure(i * 0.1, 3.0);
    }
    h.sup.on_heartbeat(6, "/vehicle/guidance", false, "");
    h.sup.on_heartbeat(6, "/vehicle/fusion", false, "");
    auto& st = h.sup.evaluate(6.0, 6.0);
    CHECK(h.has(Rule::LeakSensor));
    CHECK(st.level == Level::Ok);
  }
}

TEST_CASE("watched components: silence and error, each at its own level") {
  SECTION("guidance silent for longer than the heartbeat timeout") {
    Healthy h;
    h.feed(0, 0);
    for (int i = 1; i <= 40; ++i) {
      h.sup.on_nav(i * 0.1, 3.0, 10.0, kAllValid);
      h.sup.on_pressure(i * 0.1, 3.0);
      h.sup.on_leaks(i * 0.1, {});
      h.sup.on_heartbeat(i * 0.1, "/vehicle/fusion", false, "");
    }
    CHECK(h.sup.evaluate(2.9, 2.9).level == Level::Ok);
    auto& st = h.sup.evaluate(4.0, 4.0);
    CHECK(st.level == Level::AbortAndSurface);
    CHECK(st.reason.find("component: /vehicle/guidance silent for 4.0 s") == 0);
  }
  SECTION("guidance beating but stuck in one callback past the busy timeout") {
    Healthy h;
    h.feed(0, 0);
    for (int i = 1; i <= 8; ++i) {
      h.sup.on_nav(i, 3.0, 10.0, kAllValid);
      h.sup.on_pressure(i, 3.0);
      h.sup.on_leaks(i, {});
      h.sup.on_heartbeat(i, "/vehicle/fusion", false, "");
      // Its heartbeats keep coming (the process's own thread), saying how long it is busy.
      h.sup.on_heartbeat(i, "/vehicle/guidance", false, "", i - 1.0);
      if (i <= 6) CHECK(h.sup.evaluate(i, i).level == Level::Ok);
    }
    auto& st = h.sup.evaluate(8.0, 8.0);
    CHECK(st.level == Level::AbortAndSurface);
    CHECK(st.reason == "component: /vehicle/guidance stuck in one callback for 7.0 s (limit 5.0 s)");
  }
  SECTION("a respawn within the heartbeat timeout costs nothing") {
    Healthy h;
    h.feed(0, 0);
    h.feed(2.0, 2.0);  // heard again after 2 s
    CHECK(h.sup.evaluate(2.1, 2.1).level == Level::Ok);
  }
  SECTION("fusion in ERROR past the error timeout is informative") {
    Healthy h;
    h.feed(0, 0);
    for (int i = 1; i <= 7; ++i) {
      h.sup.on_nav(i, 3.0, 10.0, kAllValid);
      h.sup.on_pressure(i, 3.0);
      h.sup.on_leaks(i, {});
      h.sup.on_heartbeat(i, "/vehicle/guidance", false, "");
      h.sup.on_heartbeat(i, "/vehicle/fusion", true, "camera lost");
    }
    h.sup.evaluate(7.0, 7.0);
    CHECK(h.has(Rule::Component));
    CHECK(h.sup.status().active_level == Level::Informative);
    CHECK(h.sup.status().level == Level::Ok);
  }
  SECTION("a watched component never heard of is missing after the startup grace") {
    Healthy h;
    h.sup.on_heartbeat(10, "/vehicle/fusion", false, "");
    CHECK(h.sup.evaluate(10, 59).level == Level::Ok);
    CHECK(h.sup.evaluate(10, 61).level == Level::AbortAndSurface);
    CHECK(h.sup.status().reason.find("/vehicle/guidance never heard of") != std::string::npos);
  }
}

TEST_CASE("levels have the names the parameters use") {
  CHECK(parse_level("abort_and_surface") == Level::AbortAndSurface);
  CHECK(parse_level("stop_thrusters") == Level::StopThrusters);
  CHECK_FALSE(parse_level("panic").has_value());
  CHECK(std::string(level_name(Level::EmergencySurface)) == "emergency_surface");
  CHECK(std::string(rule_name(Rule::WaterLeak)) == "water_leak");
}
