// Exceptions from component code never end the process: a callback, timer, parameter
// hook or constructor that throws is caught, reported on the health topic, and the other
// components of the process go on. Real processes, real DDS on loopback.
#include <catch2/catch.hpp>

#include <signal.h>

#include <cmath>
#include <map>
#include <atomic>
#include <thread>
#include <mutex>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;
using Blob = topics::m::Blob;
using Heartbeat = topics::m::Heartbeat;

namespace {

constexpr uint8_t kActive = dockline_msgs_msg_dds__Heartbeat__STATE_ACTIVE;
constexpr uint8_t kError = dockline_msgs_msg_dds__Heartbeat__STATE_ERROR;

// The latest heartbeat of every component, and how many samples arrived on one topic.
class Watch {
 public:
  explicit Watch(const std::string& heard_topic = "")
      : exec_("watch", Runtime::get().clock()),
        hb_(topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec_, [this](const MsgPtr<Heartbeat>& h) {
          std::lock_guard lk(m_);
          last_[std::string(get_string(h->node))] = h;
        }) {
    if (!heard_topic.empty())
      heard_ = std::make_unique<Subscription<Blob>>(heard_topic, QosSpec{QosProfile::ReliableState, 10}, exec_,
                                                    [this](const MsgPtr<Blob>&) { ++heard_count_; });
    exec_.start_thread();
  }
  ~Watch() { exec_.stop(); }
  std::shared_ptr<const Heartbeat> get(const std::string& node) {
    std::lock_guard lk(m_);
    auto it = last_.find(node);
    return it == last_.end() ? nullptr : it->second;
  }
  bool in(const std::string& node, uint8_t state) {
    auto h = get(node);
    return h && h->state == state;
  }
  // The sibling keeps working: `n` more samples arrive from now on.
  bool hears_more(int n, double timeout_s) {
    const int from = heard_count_;
    return wait_until([&] { return heard_count_ >= from + n; }, timeout_s);
  }

 private:
  Executor exec_;
  std::mutex m_;
  std::map<std::string, std::shared_ptr<const Heartbeat>> last_;
  Subscription<Heartbeat> hb_;
  std::unique_ptr<Subscription<Blob>> heard_;
  std::atomic<int> heard_count_{0};
};

// A container with a talker, a listener forwarding chatter to heard, and `third`.
std::string container_launch(const std::string& ns, const std::string& third) {
  return R"Y(launch:
  - container:
      name: box
      namespace: )Y" + ns + R"Y(
      shutdown_timeout: 5
      components:
        - {type: test::Talker, name: talker, params: {rate: 20.0}}
        - {type: test::Listener, name: listener}
        - )Y" + third + "\n";
}

Child launch(const TempDir& d, const std::string& text) {
  return Child({dockline_bin(), "launch", d.write("x.launch.yaml", text)});
}

std::string reason(const std::shared_ptr<const Heartbeat>& h) { return h ? get_string(h->reason).data() : ""; }

}  // namespace

TEST_CASE("a subscription callback that throws puts its component in ERROR while its siblings go on",
          "[exceptions][callback]") {
  TempDir d;
  std::string ns = unique("cb");
  std::string thrower = "/" + ns + "/thrower", listener = "/" + ns + "/listener";
  Watch w("/" + ns + "/heard");
  auto l = launch(d, container_launch(ns, "{type: test::Thrower, name: thrower, params: {throw_in: callback}}"));
  REQUIRE(wait_until([&] { return w.in(thrower, kError); }, 30));
  auto h = w.get(thrower);
  CHECK(reason(h) == "callback on /" + ns + "/chatter threw: sample rejected on purpose");
  // Same process, still dispatching: its sibling keeps receiving, the thrower keeps throwing.
  REQUIRE(w.hears_more(10, 20));
  REQUIRE(wait_until([&] { auto x = w.get(thrower); return x && x->exceptions >= 5; }, 20));
  auto lh = w.get(listener);
  REQUIRE(lh);
  CHECK(lh->state == kActive);
  CHECK(lh->pid == w.get(thrower)->pid);
  CHECK(lh->exceptions == 0);
  {
    Child nl({dockline_bin(), "node", "list", "-v"});
    REQUIRE(nl.wait_exit(20) == 0);
    CHECK(nl.output().find(thrower + "  error  test::Thrower  (callback on /" + ns + "/chatter threw") !=
          std::string::npos);
    CHECK(nl.output().find("exceptions=") != std::string::npos);
  }
  CHECK(l.running());
  l.signal(SIGINT);
  CHECK(l.wait_exit(20) == 0);
}

TEST_CASE("a timer that throws puts its component in ERROR until an accepted parameter change",
          "[exceptions][timer]") {
  TempDir d;
  std::string ns = unique("tm");
  std::string thrower = "/" + ns + "/thrower";
  Watch w("/" + ns + "/heard");
  auto l = launch(d, container_launch(ns, "{type: test::Thrower, name: thrower, params: {throw_in: timer}}"));
  REQUIRE(wait_until([&] { return w.in(thrower, kError); }, 30));
  CHECK(reason(w.get(thrower)) == "timer threw: tick failed on purpose");
  REQUIRE(w.hears_more(10, 20));
  CHECK(w.in("/" + ns + "/listener", kActive));
  // Stays in ERROR by itself; a later accepted change is the way out.
  {
    Child set({dockline_bin(), "param", "set", thrower, "throw_in", "none"});
    REQUIRE(set.wait_exit(20) == 0);
  }
  REQUIRE(wait_until([&] { return w.in(thrower, kActive); }, 20));
  CHECK(reason(w.get(thrower)).empty());
  CHECK(w.get(thrower)->exceptions >= 1);  // the count stays: it says what happened
  l.signal(SIGINT);
  CHECK(l.wait_exit(20) == 0);
}

TEST_CASE("a parameter hook or validator that throws refuses the change and keeps the old value",
          "[exceptions][param]") {
  TempDir d;
  std::string ns = unique("par");
  std::string thrower = "/" + ns + "/thrower";
  Watch w;
  Executor e("events", Runtime::get().clock());
  std::mutex m;
  std::vector<std::string> events;
  Subscription<topics::m::ParameterEvent> ev(topics::kParameterEvents.name, topics::kParameterEvents.qos, e,
                                             [&](const MsgPtr<topics::m::ParameterEvent>& x) {
                                               if (get_string(x->node) != thrower) return;
                                               std::lock_guard lk(m);
                                               events.push_back(std::string(get_string(x->name)) + " " +
                                                                get_string(x->old_value).data() + "->" +
                                                                get_string(x->new_value).data());
                                             });
  e.start_thread();
  auto l = launch(d, container_launch(ns, "{type: test::Thrower, name: thrower}"));
  REQUIRE(wait_until([&] { return w.in(thrower, kActive); }, 30));
  {
    Child bad({dockline_bin(), "param", "set", thrower, "kernel", "4"});
    REQUIRE(bad.wait_exit(20) == 1);
    CHECK(bad.output().find("kernel: refused by " + thrower + ": kernel must be odd (got 4)") != std::string::npos);
  }
  {
    Child bad({dockline_bin(), "param", "set", thrower, "kernel", "15"});
    REQUIRE(bad.wait_exit(20) == 1);
    CHECK(bad.output().find("kernel: refused by " + thrower + ": validator exploded on 15") != std::string::npos);
  }
  {
    Child get({dockline_bin(), "param", "get", thrower, "kernel"});
    REQUIRE(get.wait_exit(20) == 0);
    CHECK(get.output() == "3\n");
  }
  {
    Child ok({dockline_bin(), "param", "set", thrower, "kernel", "5"});
    REQUIRE(ok.wait_exit(20) == 0);
  }
  // Events of one writer arrive in order: had a refused change been published, it came first.
  REQUIRE(wait_until([&] { std::lock_guard lk(m); return !events.empty(); }, 20));
  e.stop();
  {
    std::lock_guard lk(m);
    CHECK(events == std::vector<std::string>{"kernel 3->5"});
  }
  // Nothing broke: no ERROR, no exception counted, the process is the same.
  auto h = w.get(thrower);
  REQUIRE(h);
  CHECK(h->state == kActive);
  CHECK(h->exceptions == 0);
  CHECK(l.running());
  l.signal(SIGINT);
  CHECK(l.wait_exit(20) == 0);
}

TEST_CASE("a constructor that throws in a container leaves that component in ERROR and the others running",
          "[exceptions][constructor]") {
  TempDir d;
  std::string ns = unique("ctor");
  std::string broken = "/" + ns + "/b";
  Watch w("/" + ns + "/heard");
  auto l = launch(d, container_launch(ns, "{type: test::Broken, name: b, params: {gain: 1.0}}"));
  REQUIRE(wait_until([&] { return w.in(broken, kError); }, 30));
  CHECK(reason(w.get(broken)) == "configuration failed: hardware not found");
  REQUIRE(wait_until([&] { return w.in("/" + ns + "/talker", kActive) && w.in("/" + ns + "/listener", kActive); }, 20));
  REQUIRE(w.hears_more(10, 20));
  CHECK(w.get("/" + ns + "/listener")->pid == w.get(broken)->pid);
  REQUIRE(l.wait_for("failed to configure (ERROR): " + broken, 20));
  {
    Child set({dockline_bin(), "param", "set", broken, "gain", "2.0"});
    REQUIRE(set.wait_exit(20) == 1);
    CHECK(set.output().find("not running (configuration failed: hardware not found)") != std::string::npos);
  }
  // The failure is the launch's result: the container ends with code 3 when stopped.
  l.signal(SIGINT);
  CHECK(l.wait_exit(20) == 1);
  CHECK(l.output().find("box exited with code 3") != std::string::npos);
}

TEST_CASE("dockline param set of a value the sonar detector cannot use fails and the detector lives on",
          "[exceptions][cli]") {
  // The issue's reproduction: median_kernel 4 passes the schema's range, the detector's
  // rebuild throws (the kernel must be odd). The detector needs the vehicle's mounts
  // (required parameters, config/vehicle.yaml).
  std::string ns = unique("sdns");
  std::string sd = "/" + ns + "/sd";
  Watch w;
  Child run({dockline_bin(), "run", "sonar_detector::SonarDetector", "--name", "sd", "--ns", ns, "--params-file",
             source_dir() + "/config/vehicle.yaml"},
            product_plugin_env());
  REQUIRE(wait_until([&] { return w.in(sd, kActive); }, 30));
  {
    Child set({dockline_bin(), "param", "set", sd, "median_kernel", "4"});
    REQUIRE(set.wait_exit(20) == 1);
    INFO(set.output());
    CHECK(set.output().find("median_kernel: refused by " + sd + ": ") != std::string::npos);
    CHECK(set.output().find("median_kernel must be odd") != std::string::npos);
  }
  {
    Child get({dockline_bin(), "param", "get", sd, "median_kernel"});
    REQUIRE(get.wait_exit(20) == 0);
    CHECK(get.output() == "5\n");
  }
  REQUIRE(run.running());
  {
    Child nl({dockline_bin(), "node", "list"});
    REQUIRE(nl.wait_exit(20) == 0);
    CHECK(nl.output().find(sd + "  active  sonar_detector::SonarDetector") != std::string::npos);
  }
  run.signal(SIGINT);
  CHECK(run.wait_exit(20) == 0);
}

TEST_CASE("a foreign writer's non-finite navigation, estimate and detections are rejected and counted, never acted on",
          "[exceptions][malformed]") {
  // Issue 16: a writer from outside dockline publishes under our topic and type names.
  // Guidance and fusion drop what they must not act on and count it as dropped.
  namespace m = topics::m;
  // Each in its own namespace: fusion's own (invalid) estimates must not reach guidance.
  std::string ns = unique("bad"), fns = unique("badf");
  Watch w;
  Child g({dockline_bin(), "run", "guidance::Guidance", "--name", "guidance", "--ns", ns}, product_plugin_env());
  Child f({dockline_bin(), "run", "fusion::Fusion", "--name", "fusion", "--ns", fns, "--params-file",
           source_dir() + "/config/vehicle.yaml"},
          product_plugin_env());
  REQUIRE(wait_until([&] { return w.in("/" + ns + "/guidance", kActive) && w.in("/" + fns + "/fusion", kActive); }, 30));
  Executor e("obs", Runtime::get().clock());
  std::mutex mx;
  std::vector<double> distances;
  int fixes = 0;
  Subscription<m::GuidanceState> gs("/" + ns + "/guidance/state", topics::kGuidanceState.qos, e,
                                    [&](const MsgPtr<m::GuidanceState>& s) {
                                      std::lock_guard lk(mx);
                                      distances.push_back(s->distance_to_dock);
                                    });
  Subscription<m::DockFix> fx("/" + fns + "/dock/fix", topics::kDockFix.qos, e, [&](const MsgPtr<m::DockFix>&) {
    std::lock_guard lk(mx);
    ++fixes;
  });
  e.start_thread();
  Publisher<m::NavState> nav("/" + ns + "/nav/state", topics::kNavState.qos);
  Publisher<m::NavState> fnav("/" + fns + "/nav/state", topics::kNavState.qos);
  Publisher<m::DockEstimate> est("/" + ns + "/dock/estimate", topics::kDockEstimate.qos);
  Publisher<m::SonarDetections> det("/" + fns + "/sonar/detections", topics::kSonarDetections.qos);
  REQUIRE(nav.wait_for_readers(1, 20));
  REQUIRE(fnav.wait_for_readers(1, 20));
  REQUIRE(est.wait_for_readers(1, 20));
  REQUIRE(det.wait_for_readers(1, 20));
  auto send_nav = [&](double north, Publisher<m::NavState>* to = nullptr) {
    auto n = make_msg<m::NavState>();
    set_string(n->header.frame_id, "ned");
    n->north = north, n->east = 0, n->depth = 3, n->altitude = NAN;  // altitude NaN is allowed (no DVL lock)
    n->status = dockline_msgs_msg_dds__NavState__STATUS_NAV_VALID;
    (to ? *to : nav).publish(std::move(n));
  };
  auto send_est = [&](double north) {
    auto x = make_msg<m::DockEstimate>();
    set_string(x->header.frame_id, "ned");
    x->valid = true;
    x->position[0] = north, x->position[1] = 0, x->position[2] = 2.5;
    est.publish(std::move(x));
  };
  // A good pair: guidance reports ~10 m (the estimate re-sent until it follows the
  // navigation: two writers' samples are not ordered).
  send_nav(-10);
  send_nav(-10, &fnav);
  REQUIRE(wait_until([&] {
    send_est(0);
    std::lock_guard lk(mx);
    return !distances.empty() && std::abs(distances.back() - 10.0) < 0.2;
  }, 20, 0.3));
  const uint64_t g0 = w.get("/" + ns + "/guidance")->dropped, f0 = w.get("/" + fns + "/fusion")->dropped;
  // The foreign writer: a NaN position, a valid estimate nowhere, a tracked detection at NaN.
  send_nav(NAN);
  send_nav(NAN, &fnav);
  send_est(INFINITY);
  auto d = make_msg<m::SonarDetections>();
  set_string(d->header.frame_id, "sonar");
  auto* dd = seq_resize(d->detections, 1);
  dd[0].range = NAN, dd[0].azimuth = 0.1, dd[0].range_extent = 1, dd[0].is_tracked = true;
  det.publish(std::move(d));
  // Counted: guidance two (nav, estimate), fusion two (nav, the detection).
  CHECK(wait_until([&] {
    auto hg = w.get("/" + ns + "/guidance");
    auto hf = w.get("/" + fns + "/fusion");
    return hg && hf && hg->dropped >= g0 + 2 && hf->dropped >= f0 + 2;
  }, 20));
  // Not acted on: guidance still believes the good pair, fusion made no fix of the NaN
  // detection (nor of any other: it had no good navigation before the bad one either way).
  // A good estimate again: the distance uses the last *good* position.
  std::size_t seen = 0;
  {
    std::lock_guard lk(mx);
    seen = distances.size();
  }
  REQUIRE(wait_until([&] {
    send_est(0);
    std::lock_guard lk(mx);
    return distances.size() >= seen + 2;
  }, 20, 0.3));
  {
    std::lock_guard lk(mx);
    INFO(g.output());
    std::string all;
    for (double x : distances) all += std::to_string(x) + " ";
    INFO("distances: " << all << " (from " << seen << ")");
    for (std::size_t i = seen; i < distances.size(); ++i) CHECK(std::abs(distances[i] - 10.0) < 0.2);
    CHECK(std::abs(distances.back() - 10.0) < 0.2);
    CHECK(fixes == 0);
  }
  CHECK(w.get("/" + ns + "/guidance")->state == kActive);
  CHECK(w.get("/" + fns + "/fusion")->state == kActive);
  e.stop();
  g.signal(SIGINT);
  f.signal(SIGINT);
  CHECK(g.wait_exit(20) == 0);
  CHECK(f.wait_exit(20) == 0);
}

TEST_CASE("the winch controller drops and counts a foreign writer's non-finite depth and drum feedback",
          "[exceptions][malformed][winch]") {
  // The dock's winch controller (bringup/dock.launch.yaml in its own namespace): it must
  // never hold a NaN depth or move the drum on a NaN payout.
  namespace m = topics::m;
  const std::string ns = unique("badw"), node = "/" + ns + "/winch_controller";
  Watch w;
  Child dock({dockline_bin(), "launch", source_dir() + "/bringup/dock.launch.yaml", "ns:=" + ns}, product_plugin_env());
  REQUIRE(wait_until([&] { return w.get(node) != nullptr; }, 30));
  Executor e("obs", Runtime::get().clock());
  std::mutex mx;
  std::vector<double> depths;
  Subscription<m::WinchStatus> st("/" + ns + "/winch/status", topics::kWinchStatus.qos, e,
                                  [&](const MsgPtr<m::WinchStatus>& s) {
                                    std::lock_guard lk(mx);
                                    depths.push_back(s->component_depth);
                                  });
  e.start_thread();
  Publisher<m::Pressure> pressure("/" + ns + "/component/pressure", topics::kComponentPressure.qos);
  Publisher<m::WinchFeedback> feedback("/" + ns + "/winch/feedback", topics::kWinchFeedback.qos);
  REQUIRE(pressure.wait_for_readers(1, 20));
  REQUIRE(feedback.wait_for_readers(1, 20));
  auto send_depth = [&](double d) {
    auto p = make_msg<m::Pressure>();
    p->header.stamp_ns = Clock::wall_ns();
    set_string(p->header.frame_id, "bar02");
    p->depth = d;
    pressure.publish(std::move(p));
  };
  // Good depths all along (the Bar02 at 20 Hz): the controller's depth follows them.
  std::atomic<bool> stop{false};
  std::thread bar02([&] {
    while (!stop) {
      send_depth(2.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  REQUIRE(wait_until([&] {
    std::lock_guard lk(mx);
    return !depths.empty() && std::abs(depths.back() - 2.0) < 0.01;
  }, 20, 0.05));
  std::size_t good_from;
  {
    std::lock_guard lk(mx);
    good_from = depths.size() - 1;
  }
  const uint64_t d0 = w.get(node)->dropped;
  send_depth(NAN);
  auto f = make_msg<m::WinchFeedback>();
  f->header.stamp_ns = Clock::wall_ns();
  set_string(f->header.frame_id, "winch");
  f->payout = NAN, f->line_speed = 0, f->line_pull = 60;
  feedback.publish(std::move(f));
  auto g = make_msg<m::WinchFeedback>();  // a leak flag with no compartment name
  g->header.stamp_ns = Clock::wall_ns();
  set_string(g->header.frame_id, "winch");
  g->payout = 2, g->line_speed = 0, g->line_pull = 60;
  seq_resize(g->leaks, 1)[0] = true;
  feedback.publish(std::move(g));
  CHECK(wait_until([&] { return w.get(node)->dropped >= d0 + 3; }, 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  bar02.join();
  // Never held: every status since the good depth arrived shows it, never the NaN.
  {
    std::lock_guard lk(mx);
    REQUIRE(depths.size() > good_from + 2);
    for (std::size_t i = good_from; i < depths.size(); ++i) CHECK(std::abs(depths[i] - 2.0) < 0.01);
  }
  CHECK_THAT(dock.output(), Catch::Contains("component/pressure") && Catch::Contains("non-finite depth"));
  e.stop();
  dock.signal(SIGINT);
  CHECK(dock.wait_exit(30).has_value());
}
