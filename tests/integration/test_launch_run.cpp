// The bringup runner end to end: real processes, real DDS on loopback.
#include <catch2/catch.hpp>

#include <signal.h>

#include <map>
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

// Follows heartbeats: the latest state and pid of every component.
class Nodes {
 public:
  Nodes()
      : exec_("nodes", Runtime::get().clock()),
        sub_(topics::kHeartbeat.name, topics::kHeartbeatReaderQos, exec_, [this](const MsgPtr<Heartbeat>& h) {
          std::lock_guard lk(m_);
          last_[std::string(get_string(h->node))] = h;
        }) {
    exec_.start_thread();
  }
  ~Nodes() { exec_.stop(); }
  std::shared_ptr<const Heartbeat> get(const std::string& node) {
    std::lock_guard lk(m_);
    auto it = last_.find(node);
    return it == last_.end() ? nullptr : it->second;
  }
  bool active(const std::string& node, int not_pid = -1) {
    auto h = get(node);
    return h && h->state == dockline_msgs_msg_dds__Heartbeat__STATE_ACTIVE && h->pid != not_pid;
  }

 private:
  Executor exec_;
  std::mutex m_;
  std::map<std::string, std::shared_ptr<const Heartbeat>> last_;
  Subscription<Heartbeat> sub_;
};

std::string pair_launch(const std::string& ns, const std::string& extra = "") {
  return R"Y(launch:
  - container:
      name: pair
      namespace: )Y" + ns + R"Y(
      respawn: true
      respawn_delay: 0.2
      shutdown_timeout: 5
      components:
        - {type: test::Talker, name: talker, params: {rate: 20.0}}
        - {type: test::Listener, name: listener}
)Y" + extra;
}

Child launch(const TempDir& d, const std::string& text, const std::string& name = "l.launch.yaml") {
  return Child({dockline_bin(), "launch", d.write(name, text)});
}

}  // namespace

TEST_CASE("a launched container composes two components that talk in-process", "[launch][run]") {
  TempDir d;
  std::string ns = unique("pair");
  Nodes nodes;
  auto l = launch(d, pair_launch(ns));
  REQUIRE(wait_until([&] { return nodes.active("/" + ns + "/talker") && nodes.active("/" + ns + "/listener"); }, 20));
  // The listener forwards what the talker says; we hear it over DDS from another process.
  Executor e("heard", Runtime::get().clock());
  std::atomic<int> heard{0};
  Subscription<Blob> s("/" + ns + "/heard", {QosProfile::ReliableState, 10}, e, [&](const MsgPtr<Blob>&) { ++heard; });
  e.start_thread();
  REQUIRE(wait_until([&] { return heard >= 5; }, 15));
  e.stop();
  CHECK(nodes.get("/" + ns + "/talker")->pid == nodes.get("/" + ns + "/listener")->pid);
  REQUIRE(wait_until([&] { auto h = nodes.get("/" + ns + "/listener"); return h && h->received > 0; }, 5));
  l.signal(SIGINT);
  CHECK(l.wait_exit(15) == 0);
  CHECK(l.output().find("[pair]") != std::string::npos);  // output is prefixed with the process name
}

TEST_CASE("a container killed with SIGKILL is respawned", "[launch][respawn]") {
  TempDir d;
  std::string ns = unique("resp");
  Nodes nodes;
  auto l = launch(d, pair_launch(ns));
  std::string talker = "/" + ns + "/talker";
  REQUIRE(wait_until([&] { return nodes.active(talker); }, 20));
  int pid = nodes.get(talker)->pid;
  REQUIRE(kill(pid, SIGKILL) == 0);
  REQUIRE(wait_until([&] { return nodes.active(talker, pid); }, 20));
  CHECK(nodes.get(talker)->pid != pid);
  CHECK(l.wait_for("respawning pair", 1));
  l.signal(SIGINT);
  CHECK(l.wait_exit(15) == 0);
}

TEST_CASE("SIGINT stops everything cleanly within the timeout", "[launch][shutdown]") {
  TempDir d;
  std::string ns = unique("stop");
  Nodes nodes;
  auto l = launch(d, pair_launch(ns, "  - executable: {name: sleeper, cmd: [sleep, \"60\"]}\n"));
  REQUIRE(wait_until([&] { return nodes.active("/" + ns + "/talker"); }, 20));
  REQUIRE(l.wait_for("started sleeper", 5));
  l.signal(SIGINT);
  REQUIRE(l.wait_exit(10) == 0);
  CHECK(l.output().find("SIGKILL") == std::string::npos);
  CHECK(l.output().find("[launch] done") != std::string::npos);
}

TEST_CASE("a process that ignores SIGINT is killed after its timeout and the launch fails", "[launch][shutdown]") {
  TempDir d;
  auto l = launch(d, R"Y(launch:
  - executable:
      name: stubborn
      cmd: [sh, -c, "trap '' INT; echo trapped; sleep 60"]
      shutdown_timeout: 0.5
)Y");
  REQUIRE(l.wait_for("[stubborn] trapped", 10));
  l.signal(SIGINT);
  REQUIRE(l.wait_exit(10) == 1);
  CHECK(l.output().find("did not stop within") != std::string::npos);
}

TEST_CASE("depends_on starts a process only once its dependency is ready", "[launch][depends]") {
  TempDir d;
  std::string ns = unique("dep");
  auto l = launch(d, pair_launch(ns, R"Y(  - executable:
      name: lister
      cmd: [)Y" + dockline_bin() + R"Y(, node, list]
      depends_on: [{process: pair, ready: active, timeout: 20}]
  - executable:
      name: after_topic
      cmd: [echo, topic-is-live]
      depends_on: [{process: pair, ready: {topic: /)Y" + ns + R"Y(/heard}, timeout: 20}]
)Y"));
  REQUIRE(l.wait_for("[after_topic] topic-is-live", 30));
  REQUIRE(l.wait_for("[lister] /" + ns + "/talker  active", 10));
  auto out = l.output();
  CHECK(out.find("started pair") < out.find("started lister"));
  l.signal(SIGINT);
  CHECK(l.wait_exit(15) == 0);
}

TEST_CASE("a dependency that never becomes ready fails the launch after its timeout", "[launch][depends]") {
  TempDir d;
  auto l = launch(d, R"Y(launch:
  - container:
      name: broken
      components: [{type: test::Broken, name: b, params: {gain: 1.0}}]
  - executable:
      name: waiter
      cmd: [echo, never]
      depends_on: [{process: broken, timeout: 1.5}]
)Y");
  REQUIRE(l.wait_exit(20) == 1);
  auto out = l.output();
  CHECK(out.find("hardware not found") != std::string::npos);
  CHECK(out.find("dependency 'broken' not ready within its timeout") != std::string::npos);
  CHECK(out.find("never") == std::string::npos);
}

TEST_CASE("an invalid launch file starts nothing and says file:line", "[launch][validate]") {
  TempDir d;
  auto l = launch(d, "launch:\n  - container:\n      name: x\n      components: [{type: test::Talker, name: t, params: {rate: -1}}]\n",
                  "bad.launch.yaml");
  REQUIRE(l.wait_exit(10) == 2);
  CHECK(l.output().find("bad.launch.yaml:4: /t: rate: value -1.0 is below the minimum 0.1") != std::string::npos);
  CHECK(l.output().find("nothing was started") != std::string::npos);
}

TEST_CASE("parameters change at run time when valid and are refused otherwise", "[launch][param]") {
  TempDir d;
  std::string ns = unique("par");
  std::string talker = "/" + ns + "/talker";
  Nodes nodes;
  auto l = launch(d, pair_launch(ns));
  REQUIRE(wait_until([&] { return nodes.active(talker); }, 20));
  Executor e("events", Runtime::get().clock());
  std::mutex m;
  std::vector<std::string> events;
  Subscription<topics::m::ParameterEvent> ev(topics::kParameterEvents.name, topics::kParameterEvents.qos, e,
                                             [&](const MsgPtr<topics::m::ParameterEvent>& x) {
                                               std::lock_guard lk(m);
                                               events.push_back(std::string(get_string(x->node)) + " " +
                                                                get_string(x->name).data() + " " +
                                                                get_string(x->old_value).data() + "->" +
                                                                get_string(x->new_value).data());
                                             });
  e.start_thread();
  {
    Child set({dockline_bin(), "param", "set", talker, "rate", "100"});
    REQUIRE(set.wait_exit(20) == 0);
    CHECK(set.output().find("rate: 100.0") != std::string::npos);
  }
  {
    Child get({dockline_bin(), "param", "get", talker, "rate"});
    REQUIRE(get.wait_exit(20) == 0);
    CHECK(get.output().find("100.0") != std::string::npos);
  }
  {
    Child bad({dockline_bin(), "param", "set", talker, "rate", "500"});
    REQUIRE(bad.wait_exit(20) == 1);
    CHECK(bad.output().find("refused by " + talker + ": rate above 200 Hz") != std::string::npos);
  }
  {
    Child ro({dockline_bin(), "param", "set", talker, "payload_size", "8"});
    REQUIRE(ro.wait_exit(20) == 1);
    CHECK(ro.output().find("read-only") != std::string::npos);
  }
  {
    Child list({dockline_bin(), "param", "list", talker});
    REQUIRE(list.wait_exit(20) == 0);
    CHECK(list.output().find("mode: \"count\"") != std::string::npos);
    CHECK(list.output().find("rate: 100.0   # Hz [0.1, 1000.0]") != std::string::npos);
  }
  REQUIRE(wait_until([&] { std::lock_guard lk(m); return !events.empty(); }, 5));
  e.stop();
  {
    std::lock_guard lk(m);
    CHECK(events.size() == 1);
    CHECK(events[0] == talker + " rate 20.0->100.0");
  }
  l.signal(SIGINT);
  CHECK(l.wait_exit(15) == 0);
}
