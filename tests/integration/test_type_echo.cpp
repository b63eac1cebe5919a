// `dockline topic echo` on types dockline is not compiled with: a plain Cyclone C program
// (tests/foreign/foreign_talker) publishes them, echo decodes them from the type
// information discovery delivers.
#include <catch2/catch.hpp>

#include <sstream>

#include "dockline/core/pubsub.hpp"
#include "dockline/core/runtime.hpp"
#include "dockline/topics.hpp"
#include "test_support.hpp"

using namespace dockline;
using namespace dockline::testing;

namespace {

// Starts foreign_talker publishing `kind` on a fresh topic; returns the ROS topic name.
std::string start_talker(std::optional<Child>& talker, const std::string& kind) {
  std::string name = unique("foreign_" + kind);
  talker.emplace(std::vector<std::string>{FOREIGN_TALKER, kind, "rt/" + name});
  REQUIRE(talker->wait_for("waiting for a reader", 15));
  return "/" + name;
}

std::vector<std::string> lines_starting(const std::string& out, char c) {
  std::vector<std::string> v;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] == c) v.push_back(l);
  return v;
}

}  // namespace

TEST_CASE("echo prints a foreign XCDR1 type as YAML from its discovered type", "[type_echo]") {
  std::optional<Child> talker;
  std::string topic = start_talker(talker, "reading");
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "3"});
  REQUIRE(echo.wait_exit(30) == 0);
  std::string out = echo.output();
  INFO(out);
  // Sample 0 whole: nested struct, empty sequence, array, enum, octet after an enum,
  // double after an octet (XCDR1 pads it to 8), a typedef'd sequence, a sequence of structs.
  CHECK(out.find("id: 100\n"
                 "label: first\n"
                 "where:\n"
                 "  x: 1.5\n"
                 "  y: -2.25\n"
                 "counts: []\n"
                 "grid:\n"
                 "- -1\n"
                 "- -2\n"
                 "- -3\n"
                 "color: RED\n"
                 "flag: 240\n"
                 "value: 0.5\n"
                 "aliased:\n"
                 "- -7\n"
                 "- 7\n"
                 "path:\n"
                 "- x: 0.0\n"
                 "  y: 0.0\n"
                 "---\n") != std::string::npos);
  CHECK(out.find("id: 101\nlabel: second one\n") != std::string::npos);
  CHECK(out.find("counts:\n- 10\n") != std::string::npos);
  CHECK(out.find("color: GREEN\nflag: 241\nvalue: 3.25\n") != std::string::npos);
  CHECK(out.find("id: 102\nlabel: 'it''s: third'\n") != std::string::npos);
  CHECK(out.find("counts:\n- 20\n- 21\n") != std::string::npos);
  CHECK(out.find("color: BLUE\nflag: 242\nvalue: 0.001\n") != std::string::npos);
  CHECK(out.find("- x: 2.0\n  y: -2.0\n---\n") != std::string::npos);
}

TEST_CASE("echo --json prints a foreign XCDR1 type one line per sample", "[type_echo]") {
  std::optional<Child> talker;
  std::string topic = start_talker(talker, "reading");
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "3", "--json"});
  REQUIRE(echo.wait_exit(30) == 0);
  auto lines = lines_starting(echo.output(), '{');
  INFO(echo.output());
  REQUIRE(lines.size() == 3);
  CHECK(lines[1] ==
        R"({"id":101,"label":"second one","where":{"x":2.5,"y":-2.25},"counts":[10],"grid":[-11,-12,-13],)"
        R"("color":"GREEN","flag":241,"value":3.25,"aliased":[-7,7],"path":[{"x":0.0,"y":0.0},{"x":1.0,"y":-1.0}]})");
}

TEST_CASE("echo decodes an appendable XCDR2 type with an optional member, a union and a bounded string",
          "[type_echo]") {
  std::optional<Child> talker;
  std::string topic = start_talker(talker, "status");
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "3", "--json"});
  REQUIRE(echo.wait_exit(30) == 0);
  auto lines = lines_starting(echo.output(), '{');
  INFO(echo.output());
  REQUIRE(lines.size() == 3);
  CHECK(lines[0] == R"({"stamp":1700000000000000000,"name":"status-0","mode":"BLUE","tags":[],"level":0.75,)"
                    R"("extra":null,"choice":{"_d":1,"number":5}})");
  CHECK(lines[1] == R"({"stamp":1700000000000000001,"name":"status-1","mode":"BLUE","tags":["alpha"],"level":1.5,)"
                    R"("extra":42,"choice":{"_d":2,"text":"hello"}})");
  CHECK(lines[2] == R"({"stamp":1700000000000000002,"name":"status-2","mode":"BLUE","tags":["alpha","beta"],)"
                    R"("level":2.25,"extra":null,"choice":{"_d":9,"other":2.5}})");
}

TEST_CASE("echo decodes a mutable XCDR2 type by member id, with a bitmask and a uint8", "[type_echo]") {
  std::optional<Child> talker;
  std::string topic = start_talker(talker, "config");
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "3", "--json"});
  REQUIRE(echo.wait_exit(30) == 0);
  auto lines = lines_starting(echo.output(), '{');
  INFO(echo.output());
  REQUIRE(lines.size() == 3);
  CHECK(lines[0] == R"({"gain":3,"mode":"auto","limits":[-1.0,1.0],"origin":{"x":0.0,"y":1.0},"flags":"READ|EXEC",)"
                    R"("small":250})");
  CHECK(lines[1].find(R"("flags":"WRITE","small":251})") != std::string::npos);
  CHECK(lines[2] == R"({"gain":5,"mode":"auto","limits":[-1.0,1.0],"origin":{"x":0.5,"y":1.0},"flags":"0",)"
                    R"("small":252})");
}

TEST_CASE("a writer without type information gets a clear error and a non-zero exit", "[type_echo]") {
  std::optional<Child> talker;
  std::string topic = start_talker(talker, "opaque");
  Child echo({dockline_bin(), "topic", "echo", topic, "-n", "1", "--wait", "3"});
  auto rc = echo.wait_exit(30);
  REQUIRE(rc.has_value());
  CHECK(*rc == 2);  // dockline's exit code for errors (a crash would be 128 + signal)
  std::string out = echo.output();
  INFO(out);
  CHECK(out.find("topic " + topic + ", type foreign::Opaque: ") != std::string::npos);
  CHECK(out.find("announces no type information") != std::string::npos);
}

TEST_CASE("a topic nobody publishes gets a clear error and a non-zero exit", "[type_echo]") {
  std::string topic = "/" + unique("nobody");
  Child echo({dockline_bin(), "topic", "echo", topic, "--wait", "1"});
  auto rc = echo.wait_exit(30);
  REQUIRE(rc.has_value());
  CHECK(*rc == 2);
  CHECK(echo.output().find("no writer of " + topic) != std::string::npos);
}

TEST_CASE("the discovered path (--discovered) prints dockline's own types exactly as the compiled reflection does", "[type_echo]") {
  using Blob = topics::m::Blob;
  std::string topic = "/" + unique("blob");
  Publisher<Blob> pub(topic, {QosProfile::ReliableState, 10});
  std::vector<std::string> yaml = {dockline_bin(), "topic", "echo", topic, "-n", "3"};
  std::vector<std::string> json = yaml;
  json.push_back("--json");
  auto with_discovered = [](std::vector<std::string> v) {
    v.push_back("--discovered");
    return v;
  };
  Child y1(yaml), y2(with_discovered(yaml)), j1(json), j2(with_discovered(json));
  REQUIRE(pub.wait_for_readers(4, 20));
  for (std::uint64_t i = 0; i < 3; ++i) {
    auto m = make_msg<Blob>();
    set_string(m->header.frame_id, i == 1 ? "with \"quotes\"" : "cam");
    m->header.stamp_ns = 1'000'000'000 * static_cast<std::int64_t>(i) - 5;
    m->seq = 40 + i;
    auto* d = seq_resize(m->data, i == 2 ? 20 : 3);  // 20 > 16: YAML elides it
    for (std::size_t k = 0; k < (i == 2 ? 20u : 3u); ++k) d[k] = static_cast<std::uint8_t>(250 + k);
    REQUIRE(pub.publish(m));
  }
  for (Child* c : {&y1, &y2, &j1, &j2}) REQUIRE(c->wait_exit(30) == 0);
  INFO(y1.output() + "\n====\n" + y2.output());
  CHECK(y1.output().find("seq: 41") != std::string::npos);
  CHECK(y1.output() == y2.output());
  CHECK(lines_starting(j1.output(), '{').size() == 3);
  CHECK(lines_starting(j1.output(), '{') == lines_starting(j2.output(), '{'));
}
