#include <catch2/catch.hpp>

#include "dockline/core/names.hpp"
#include "dockline/core/security.hpp"
#include "dockline/core/qos.hpp"

using namespace dockline;

TEST_CASE("relative names resolve in the node's namespace", "[names]") {
  CHECK(resolve_name("vehicle", "sonar_driver", "sonar/image") == "/vehicle/sonar/image");
  CHECK(resolve_name("/vehicle/", "n", "x") == "/vehicle/x");
  CHECK(resolve_name("", "n", "sonar/image") == "/sonar/image");
  CHECK(resolve_name("vehicle", "n", "/clock") == "/clock");
  CHECK(resolve_name("vehicle", "cam", "~/stats") == "/vehicle/cam/stats");
}

TEST_CASE("remaps apply to the relative or the resolved name", "[names]") {
  std::map<std::string, std::string> r{{"chatter", "talk"}, {"/vehicle/x", "/y"}};
  CHECK(apply_remaps(r, "vehicle", "n", "chatter", "/vehicle/chatter") == "/vehicle/talk");
  CHECK(apply_remaps(r, "vehicle", "n", "x", "/vehicle/x") == "/y");
  CHECK(apply_remaps(r, "vehicle", "n", "z", "/vehicle/z") == "/vehicle/z");
}

TEST_CASE("topic names mangle like rmw_cyclonedds", "[names]") {
  CHECK(to_dds_topic("/vehicle/sonar/image") == "rt/vehicle/sonar/image");
  CHECK(from_dds_topic("rt/vehicle/sonar/image") == "/vehicle/sonar/image");
  CHECK(from_dds_topic("DCPSParticipant") == "DCPSParticipant");
}

TEST_CASE("a topic typed in DDS or ROS style gives its ROS name", "[names]") {
  CHECK(ros_topic_name("rt/vehicle/sonar/image") == "/vehicle/sonar/image");
  CHECK(ros_topic_name("/vehicle/sonar/image") == "/vehicle/sonar/image");
  CHECK(ros_topic_name("vehicle/sonar/image") == "/vehicle/sonar/image");
  CHECK(ros_topic_name("/clock") == "/clock");
  CHECK(to_dds_topic(ros_topic_name("rt/clock")) == "rt/clock");
}

TEST_CASE("type names mangle like rmw_cyclonedds", "[names]") {
  CHECK(to_dds_type("dockline_msgs/msg/SonarImage") == "dockline_msgs::msg::dds_::SonarImage_");
  CHECK(to_dds_type("std_msgs/String") == "std_msgs::msg::dds_::String_");  // ROS 1 spelling
  CHECK(to_dds_type("Header") == "Header");
  CHECK(from_dds_type("dockline_msgs::msg::dds_::SonarImage_") == "dockline_msgs/msg/SonarImage");
  CHECK(from_dds_type("std_msgs::msg::dds_::String_") == "std_msgs/msg/String");
  CHECK(from_dds_type("Plain") == "Plain");
}

TEST_CASE("bad names are refused with the reason", "[names]") {
  CHECK(check_name("sonar/image").empty());
  CHECK(check_name("/a/b_c1").empty());
  CHECK_FALSE(check_name("").empty());
  CHECK(check_name("a//b").find("'//'") != std::string::npos);
  CHECK(check_name("a b").find("invalid character") != std::string::npos);
  CHECK(check_name("a/").find("trailing") != std::string::npos);
  CHECK(check_name("9lives").find("digit") != std::string::npos);
}

TEST_CASE("QoS profiles map to the DDS policies they promise", "[qos]") {
  auto check = [](QosProfile p, dds_reliability_kind_t rel, dds_durability_kind_t dur, dds_history_kind_t hist,
                  int32_t depth) {
    auto q = make_qos({p, 0});
    dds_reliability_kind_t rk;
    dds_duration_t blk;
    REQUIRE(dds_qget_reliability(q.get(), &rk, &blk));
    CHECK(rk == rel);
    dds_durability_kind_t dk;
    REQUIRE(dds_qget_durability(q.get(), &dk));
    CHECK(dk == dur);
    dds_history_kind_t hk;
    int32_t d;
    REQUIRE(dds_qget_history(q.get(), &hk, &d));
    CHECK(hk == hist);
    if (hist == DDS_HISTORY_KEEP_LAST) CHECK(d == depth);
    dds_ignorelocal_kind_t il;
    REQUIRE(dds_qget_ignorelocal(q.get(), &il));
    CHECK(il == DDS_IGNORELOCAL_PARTICIPANT);
  };
  check(QosProfile::SensorData, DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_LAST, 5);
  check(QosProfile::ReliableState, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_LAST, 10);
  check(QosProfile::Latched, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL, DDS_HISTORY_KEEP_LAST, 1);
  check(QosProfile::Command, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_ALL, 0);
  check(QosProfile::Bulk, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_LAST, 2);
}

TEST_CASE("QoS depth and deadline overrides are applied", "[qos]") {
  auto q = make_qos({QosProfile::SensorData, 42, 0.5});
  dds_history_kind_t hk;
  int32_t d;
  REQUIRE(dds_qget_history(q.get(), &hk, &d));
  CHECK(d == 42);
  dds_duration_t dl;
  REQUIRE(dds_qget_deadline(q.get(), &dl));
  CHECK(dl == DDS_MSECS(500));
  CHECK(describe_qos(q.get()) == "best_effort volatile keep_last(42) deadline=0.5s");
}

TEST_CASE("profile names parse back", "[qos]") {
  for (auto p : {QosProfile::SensorData, QosProfile::ReliableState, QosProfile::Latched, QosProfile::Command,
                 QosProfile::Bulk}) {
    QosProfile out;
    REQUIRE(parse_profile(profile_name(p), &out));
    CHECK(out == p);
  }
  QosProfile out;
  CHECK_FALSE(parse_profile("fast", &out));
}

TEST_CASE("enclave names are absolute ROS names, the root included", "[names][security]") {
  using dockline::security::enclave_error;
  CHECK(enclave_error("/dock").empty());
  CHECK(enclave_error("/vehicle/camera").empty());
  CHECK(enclave_error("/").empty());
  CHECK(enclave_error("dock").find("absolute") != std::string::npos);
  CHECK(enclave_error("").find("absolute") != std::string::npos);
  CHECK(enclave_error("/dock/").find("'/'") != std::string::npos);
  CHECK(enclave_error("/a/../b").find("..") != std::string::npos);
  CHECK_FALSE(enclave_error("/a b").empty());
}
