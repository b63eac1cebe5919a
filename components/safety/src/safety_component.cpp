// safety::Supervisor: the vehicle's safety supervisor (supervisor.hpp) on DDS. It watches
// navigation, the depth sensor, the leak sensors, the mission and every watched
// component's heartbeat; publishes its level on safety/status; tells guidance to abort;
// and for the surface and stop levels steers the vehicle's controller itself, at a
// priority above guidance's, so that a dead or wrong guidance cannot hold the vehicle down.
#include <cmath>
#include <mutex>

#include "dockline/base/finite.hpp"
#include "dockline/core/component.hpp"
#include "dockline/safety/supervisor.hpp"
#include "dockline/topics.hpp"

namespace dockline::safety {

namespace m = topics::m;

static_assert(dockline_msgs_msg_dds__NavState__STATUS_NAV_VALID == 1 && dockline_msgs_msg_dds__NavState__STATUS_DVL_VALID == 2 &&
              dockline_msgs_msg_dds__NavState__STATUS_DEPTH_VALID == 4 &&
              dockline_msgs_msg_dds__NavState__STATUS_ALTITUDE_VALID == 16);
static_assert(dockline_msgs_msg_dds__SafetyStatus__LEVEL_STOP_THRUSTERS == static_cast<int>(Level::StopThrusters) &&
              dockline_msgs_msg_dds__SafetyStatus__LEVEL_ABORT_MISSION == static_cast<int>(Level::AbortMission));

namespace {
std::vector<std::string> level_choices() {
  std::vector<std::string> c;
  for (int i = 1; i < kLevelCount; ++i) c.push_back(level_name(static_cast<Level>(i)));
  return c;
}
double wall_s() { return static_cast<double>(Clock::steady_ns()) * 1e-9; }
}  // namespace

class SupervisorComponent : public Component {
 public:
  static ParamSchema schema() {
    const Config d;
    ParamSchema s;
    s.add_double("nav_timeout", d.nav_timeout, "s", "rule navigation: nav/state older than this (or not valid)").range(0.1, 60)
        .add_double("depth_timeout", d.depth_timeout, "s", "rule depth_sensor: nav/pressure older than this (or DEPTH_VALID clear)").range(0.1, 60)
        .add_double("dvl_timeout", d.dvl_timeout, "s", "rule dvl: no DVL bottom lock this long").range(0.1, 600)
        .add_double("altitude_timeout", d.altitude_timeout, "s", "rule altitude_sensor: no altitude this long").range(0.1, 600)
        .add_double("max_depth", d.max_depth, "m", "rule max_depth: deeper than this (beyond guidance's own abort depth)").range(0.5, 1000)
        .add_double("min_altitude", d.min_altitude, "m", "rule min_altitude: closer to the seabed than this").range(0, 100)
        .add_double("mission_timeout", d.mission_timeout, "s", "rule mission_timeout: a mission running longer than this").range(1, 1e6)
        .add_double("leak_timeout", d.leak_timeout, "s", "rule leak_sensor: hull/leaks silent this long").range(0.5, 600)
        .add_double("heartbeat_timeout", d.heartbeat_timeout, "s", "rule component: a watched component's heartbeat silent this long (wall clock)").range(1.5, 600)
        .add_double("error_timeout", d.error_timeout, "s", "rule component: a watched component in ERROR this long (wall clock)").range(0, 600)
        .add_double("busy_timeout", d.busy_timeout, "s", "rule component: a watched component stuck this long in one callback (its heartbeat's busy_s; wall clock)").range(0.5, 600)
        .add_double("startup_grace", d.startup_grace, "s", "rule component: a watched component never heard of after this long (wall clock)").range(1, 3600)
        .add_double("surface_depth", d.surface_depth, "m", "shallower than this: surfaced").range(0, 5)
        .add_double("surface_speed", 0.3, "m/s", "ascent speed of abort_and_surface and emergency_surface").range(0.05, 1.5)
        .add_double("clear_distance", 5.0, "m", "surfacing closer to the dock than this (guidance's distance_to_dock) first backs away from it").range(0, 100)
        .add_double("clear_speed", 0.1, "m/s", "astern speed when backing away from the dock before the ascent (a touch at it stays gentle)").range(0.02, 0.5)
        .add_double("clear_time", 20.0, "s", "how long the vehicle backs away before the ascent").range(0, 300)
        .add_strings("watch_abort_surface", std::vector<std::string>{"guidance"}, "components whose silence or error is abort_and_surface (guidance steers the vehicle)")
        .add_strings("watch_abort_mission", std::vector<std::string>{}, "components whose silence or error is abort_mission")
        .add_strings("watch_informative", std::vector<std::string>{"fusion", "em_locator", "sonar_driver", "sonar_detector", "camera_driver", "camera_detector"},
                     "components whose silence or error is informative (guidance's own sensor timeouts and retries act on lost perception)")
        .add_double("rate", 10.0, "Hz", "evaluation and request rate (safety/status at 2 Hz and on every change)").range(2, 100).read_only();
    for (int r = 0; r < kRuleCount - 1; ++r) {
      const auto rule = static_cast<Rule>(r);
      s.add_string(std::string("level.") + rule_name(rule), std::string(level_name(d.level[r])),
                   std::string("recovery level of rule ") + rule_name(rule))
          .choices(level_choices());
    }
    return s;
  }

  explicit SupervisorComponent(Context& ctx)
      : ctx_(ctx),
        status_pub_(ctx.publisher(topics::kSafetyStatus)),
        wp_pub_(ctx.publisher(topics::kWorldWaypointReq)),
        vel_pub_(ctx.publisher(topics::kBodyVelocityReq)),
        cmd_pub_(ctx.publisher(topics::kMissionCommand)),
        sup_(config(), wall_s()) {
    ctx.on_param_changed([this](const std::string&) {
      std::lock_guard lk(m_);
      // New limits apply at once; the level in force stays (only RESET lowers it).
      sup_.configure(config());
    });
    ctx.subscribe(topics::kNavState, [this](const MsgPtr<m::NavState>& n) {
      if (!all_finite({n->north, n->east, n->depth, n->yaw})) return ctx_.reject_input("nav/state", "a non-finite position or heading");
      std::lock_guard lk(m_);
      // A solution re-sent bit for bit is a frozen navigation, not a fresh one.
      if (n->north == north_ && n->east == east_ && n->depth == nav_depth_ && n->yaw == yaw_) return;
      north_ = n->north, east_ = n->east, yaw_ = n->yaw, nav_depth_ = n->depth;
      sup_.on_nav(now(), n->depth, n->altitude, n->status);
    });
    ctx.subscribe(topics::kPressure, [this](const MsgPtr<m::Pressure>& p) {
      if (!std::isfinite(p->depth)) return ctx_.reject_input("nav/pressure", "a non-finite depth");
      std::lock_guard lk(m_);
      sup_.on_pressure(now(), p->depth);
    });
    ctx.subscribe(topics::kLeakSensors, [this](const MsgPtr<m::LeakSensors>& l) {
      if (l->wet._length != l->names._length) return ctx_.reject_input("hull/leaks", "wet and names differ in length");
      std::vector<std::pair<std::string, bool>> v;
      for (uint32_t i = 0; i < l->wet._length; ++i) v.emplace_back(std::string(get_string(l->names._buffer[i])), l->wet._buffer[i]);
      std::lock_guard lk(m_);
      sup_.on_leaks(now(), v);
    });
    ctx.subscribe(topics::kMissionStatus, [this](const MsgPtr<m::MissionStatus>& s) {
      std::lock_guard lk(m_);
      mission_running_ = s->result == dockline_msgs_msg_dds__MissionStatus__RESULT_RUNNING;
      sup_.on_mission(now(), mission_running_, s->elapsed);
    });
    ctx.subscribe(topics::kGuidanceState, [this](const MsgPtr<m::GuidanceState>& g) {
      std::lock_guard lk(m_);
      dock_distance_ = g->distance_to_dock;  // NaN: no estimate
    });
    ctx.subscribe(topics::kMissionCommand, [this](const MsgPtr<m::MissionCommand>& c) {
      if (c->command != dockline_msgs_msg_dds__MissionCommand__COMMAND_RESET) return;
      std::lock_guard lk(m_);
      const auto before = sup_.status().level;
      sup_.reset(now(), wall_s());
      ctx_.log().warn("RESET from '{}': level {} -> {}", get_string(c->client), level_name(before), level_name(sup_.status().level));
      changed_ = true;
    });
    ctx.subscribe(
        topics::kHeartbeat,
        [this](const MsgPtr<m::Heartbeat>& h) {
          std::lock_guard lk(m_);
          sup_.on_heartbeat(wall_s(), std::string(get_string(h->node)), h->state == dockline_msgs_msg_dds__Heartbeat__STATE_ERROR,
                            std::string(get_string(h->reason)), h->busy_s);
        },
        topics::kHeartbeatReaderQos);
    timer_ = ctx.timer(1.0 / ctx.params().get<double>("rate"), [this] { tick(); });
  }

 private:
  double now() { return ctx_.clock().now_s(); }

  Config config() {
    auto& p = ctx_.params();
    auto d = [&](const char* k) { return p.get<double>(k); };
    Config c;
    c.nav_timeout = d("nav_timeout"), c.depth_timeout = d("depth_timeout"), c.dvl_timeout = d("dvl_timeout");
    c.altitude_timeout = d("altitude_timeout"), c.max_depth = d("max_depth"), c.min_altitude = d("min_altitude");
    c.mission_timeout = d("mission_timeout"), c.leak_timeout = d("leak_timeout");
    c.heartbeat_timeout = d("heartbeat_timeout"), c.error_timeout = d("error_timeout"), c.startup_grace = d("startup_grace");
    c.busy_timeout = d("busy_timeout");
    c.surface_depth = d("surface_depth");
    for (int r = 0; r < kRuleCount - 1; ++r)
      c.level[r] = *parse_level(p.get<std::string>(std::string("level.") + rule_name(static_cast<Rule>(r))));
    auto watch = [&](const char* k, Level l) {
      for (auto& n : p.get<std::vector<std::string>>(k)) c.components[n.starts_with('/') ? n : node_fqn(ctx_.ns(), n)] = l;
    };
    watch("watch_informative", Level::Informative);
    watch("watch_abort_mission", Level::AbortMission);
    watch("watch_abort_surface", Level::AbortAndSurface);
    if (wall_start_ == 0) wall_start_ = wall_s();
    return c;
  }

  void tick() {
    std::lock_guard lk(m_);
    const double t = now();
    const Level before = sup_.status().level;
    const auto active_before = signature();
    const Status& st = sup_.evaluate(t, wall_s());
    if (st.level != before) {
      ctx_.log().error("safety level {} -> {}: {}", level_name(before), level_name(st.level), st.reason);
      surface_at_ = {north_, east_};
      // Straight up from beneath the docking component is into it: near the dock the
      // vehicle first backs away (astern, at its depth), then ascends.
      const bool near = std::isfinite(dock_distance_) && dock_distance_ < ctx_.params().get<double>("clear_distance");
      clear_until_ = near && st.level >= Level::AbortAndSurface && st.level < Level::StopThrusters
                         ? t + ctx_.params().get<double>("clear_time")
                         : t;
      cleared_ = false;
      if (clear_until_ > t)
        ctx_.log().warn("the dock is {:.1f} m away: backing away for {:.0f} s before the ascent", dock_distance_, clear_until_ - t);
      changed_ = true;
    }
    if (signature() != active_before) {
      for (auto& f : st.active) ctx_.log().warn("active: {} ({}): {}", rule_name(f.rule), level_name(f.level), f.detail);
      changed_ = true;
    }
    act(t, st);
    if (changed_ || t - last_pub_ >= 0.5) publish(t, st);
  }

  std::string signature() const {
    std::string s;
    for (auto& f : sup_.status().active) s += std::string(rule_name(f.rule)) + f.detail.substr(0, f.detail.find(' ')) + ";";
    return s;
  }

  // What the level in force asks for, re-sent at the rate so that the controller's
  // arbitration (newest at the highest priority; stale after 1 s) keeps it.
  void act(double t, const Status& st) {
    if (st.level >= Level::AbortMission && mission_running_ && t - last_abort_ >= 2.0) {
      last_abort_ = t;
      auto c = make_msg<m::MissionCommand>();
      c->header.stamp_ns = ctx_.clock().now_ns();
      c->request_id = ++request_id_;
      c->command = dockline_msgs_msg_dds__MissionCommand__COMMAND_ABORT;
      set_string(c->client, ctx_.fqn());
      set_string(c->argument, st.reason);
      cmd_pub_->publish(std::move(c));
    }
    const double up = ctx_.params().get<double>("surface_speed");
    auto goal = [&](auto& r) {
      r.header.stamp_ns = ctx_.clock().now_ns();
      set_string(r.goal.requester, ctx_.fqn());
      r.goal.priority = dockline_msgs_msg_dds__GoalDescriptor__PRIORITY_SAFETY_HIGH;
    };
    if (st.level >= Level::AbortAndSurface && st.level < Level::StopThrusters && t < clear_until_) {
      auto v = make_msg<m::BodyVelocityReq>();
      goal(*v);
      set_string(v->header.frame_id, "body");
      v->u = -ctx_.params().get<double>("clear_speed");
      vel_pub_->publish(std::move(v));
      return;
    }
    if (clear_until_ > 0 && !cleared_ && t >= clear_until_) {
      cleared_ = true;
      surface_at_ = {north_, east_};  // ascend from where the backing away ended
    }
    const bool located = std::isfinite(surface_at_[0]) && std::isfinite(surface_at_[1]);
    if (st.level == Level::AbortAndSurface && located) {
      auto w = make_msg<m::WorldWaypointReq>();
      goal(*w);
      set_string(w->header.frame_id, "ned");
      w->position[0] = surface_at_[0], w->position[1] = surface_at_[1], w->position[2] = 0.0;
      w->yaw = yaw_;
      w->position_tolerance = ctx_.params().get<double>("surface_depth");
      w->yaw_tolerance = 0.2;
      w->max_speed = up;
      wp_pub_->publish(std::move(w));
    } else if (st.level >= Level::AbortAndSurface) {  // (abort_and_surface without a position: straight up)
      auto v = make_msg<m::BodyVelocityReq>();
      goal(*v);
      set_string(v->header.frame_id, "body");
      const bool stop = st.level == Level::StopThrusters;
      v->w = stop ? 0.0 : -up;
      v->disable_u = v->disable_v = v->disable_w = v->disable_yaw_rate = stop;
      vel_pub_->publish(std::move(v));
    }
  }

  void publish(double t, const Status& st) {
    changed_ = false;
    last_pub_ = t;
    auto s = make_msg<m::SafetyStatus>();
    s->header.stamp_ns = ctx_.clock().now_ns();
    set_string(s->header.frame_id, "vehicle");
    s->level = static_cast<uint8_t>(st.level);
    set_string(s->level_name, level_name(st.level));
    s->active_level = static_cast<uint8_t>(st.active_level);
    set_string(s->reason, st.reason);
    auto* a = seq_resize(s->active, static_cast<uint32_t>(st.active.size()));
    for (size_t i = 0; i < st.active.size(); ++i) {
      set_string(a[i].rule, rule_name(st.active[i].rule));
      a[i].level = static_cast<uint8_t>(st.active[i].level);
      set_string(a[i].detail, st.active[i].detail);
    }
    s->surfaced = st.surfaced;
    s->depth = st.depth;
    s->seq = ++seq_;
    status_pub_->publish(std::move(s));
  }

  Context& ctx_;
  std::shared_ptr<Publisher<m::SafetyStatus>> status_pub_;
  std::shared_ptr<Publisher<m::WorldWaypointReq>> wp_pub_;
  std::shared_ptr<Publisher<m::BodyVelocityReq>> vel_pub_;
  std::shared_ptr<Publisher<m::MissionCommand>> cmd_pub_;
  double wall_start_ = 0;
  std::mutex m_;
  Supervisor sup_;
  double north_ = NAN, east_ = NAN, yaw_ = 0, nav_depth_ = NAN;
  std::array<double, 2> surface_at_{0, 0};
  double dock_distance_ = NAN, clear_until_ = 0;
  bool cleared_ = false;
  bool mission_running_ = false, changed_ = true;
  double last_pub_ = -1e9, last_abort_ = -1e9;
  uint64_t seq_ = 0, request_id_ = 0;
  std::shared_ptr<Timer> timer_;
};

}  // namespace dockline::safety

DOCKLINE_REGISTER_COMPONENT(dockline::safety::SupervisorComponent, "safety::Supervisor",
                            "the vehicle's safety supervisor: recovery levels from rules on navigation, depth, altitude, leaks, "
                            "mission time and component heartbeats; steers the controller itself to surface or stop")
