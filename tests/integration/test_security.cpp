// DDS Security across real processes (SROS2's environment and keystore layout): the
// keystore `dockline security` makes, enclaves that talk, an enclave the policy does not
// let command the winch, and a participant without credentials that sees and changes
// nothing. Each process's credentials come only from its environment.
#include <catch2/catch.hpp>

#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <dds/version.h>

#include "test_support.hpp"

using namespace dockline::testing;
namespace fs = std::filesystem;

namespace {
std::vector<std::string> secure(const std::string& ks, const std::string& enclave) {
  return {"ROS_SECURITY_ENABLE=true", "ROS_SECURITY_STRATEGY=Enforce", "ROS_SECURITY_KEYSTORE=" + ks,
          "ROS_SECURITY_ENCLAVE_OVERRIDE=" + enclave};
}
// A process of this test without any security settings, whatever the test's environment.
std::vector<std::string> insecure() { return {"ROS_SECURITY_ENABLE=false"}; }

std::string make_keystore(const TempDir& d) {
  std::string ks = d.path() + "/keystore";
  Child c({dockline_bin(), "security", "create_keystore", ks});
  REQUIRE(c.wait_exit(60) == 0);
  REQUIRE(c.output().find("security keystore=" + ks + " enclaves=4") != std::string::npos);
  return ks;
}
}  // namespace

TEST_CASE("create_keystore lays out a keystore as ros2 security does, create_enclave adds one", "[security]") {
  TempDir d;
  const std::string ks = make_keystore(d);
  for (const char* f : {"public/ca.cert.pem", "public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
                        "private/ca.key.pem", "private/identity_ca.key.pem", "private/permissions_ca.key.pem",
                        "enclaves/governance.xml", "enclaves/governance.p7s"})
    CHECK(fs::exists(fs::path(ks) / f));
  for (const char* e : {"dock", "vehicle", "operator", "world"})
    for (const char* f : {"cert.pem", "key.pem", "permissions.xml", "permissions.p7s", "identity_ca.cert.pem",
                          "permissions_ca.cert.pem", "governance.p7s"})
      CHECK(fs::exists(fs::path(ks) / "enclaves" / e / f));
  CHECK(fs::is_symlink(fs::path(ks) / "enclaves/dock/governance.p7s"));
  CHECK((fs::status(fs::path(ks) / "private/ca.key.pem").permissions() & fs::perms::others_read) == fs::perms::none);
  // The vehicle's grants: its own topics and the dock's latch report, never the winch command.
  std::ifstream pf(fs::path(ks) / "enclaves/vehicle/permissions.xml");
  std::string perms((std::istreambuf_iterator<char>(pf)), std::istreambuf_iterator<char>());
  CHECK(perms.find("<subject_name>CN=/vehicle</subject_name>") != std::string::npos);
  CHECK(perms.find("<topic>rt/vehicle/*</topic>") != std::string::npos);
  CHECK(perms.find("rt/dock/winch/command") == std::string::npos);
  CHECK(perms.find("<default>DENY</default>") != std::string::npos);

  Child again({dockline_bin(), "security", "create_keystore", ks});
  CHECK(again.wait_exit(30) == 2);
  CHECK(again.output().find("already has a CA; add enclaves with create_enclave") != std::string::npos);
  Child unknown({dockline_bin(), "security", "create_enclave", ks, "/camera"});
  CHECK(unknown.wait_exit(30) == 2);
  CHECK(unknown.output().find("no enclave /camera (it has /dock, /vehicle, /operator, /world)") != std::string::npos);
  // A policy of its own: a new enclave with its grants.
  std::string pol = d.path() + "/policy.yaml";
  std::ofstream(pol) << "enclaves:\n  /camera:\n    publish: [/vehicle/camera/*]\n";
  Child add({dockline_bin(), "security", "create_enclave", ks, "/camera", "--policy", pol});
  CHECK(add.wait_exit(30) == 0);
  CHECK(fs::exists(fs::path(ks) / "enclaves/camera/permissions.p7s"));
  std::ofstream(pol) << "enclaves:\n  /camera:\n    publish: [vehicle/camera]\n";
  Child bad({dockline_bin(), "security", "create_enclave", ks, "/camera", "--policy", pol});
  CHECK(bad.wait_exit(30) == 2);
  CHECK(bad.output().find(pol + ": enclaves./camera.publish: 'vehicle/camera' is not an absolute ROS topic name") !=
        std::string::npos);
}

TEST_CASE("secured enclaves talk, the vehicle cannot command the winch and without credentials nothing is seen",
          "[security]") {
  TempDir d;
  const std::string ks = make_keystore(d);
  const std::string topic = "/dock/winch/command";
  // The dock listens for winch commands.
  Child dock({dockline_bin(), "topic", "echo", topic, "-n", "1", "--json"}, secure(ks, "/dock"));
  // The operator's command arrives (its pub waits for the dock's reader, through the
  // authenticated, encrypted discovery).
  Child op({dockline_bin(), "topic", "pub", topic, "{target_depth: 3.25, client: operator}", "--type", "WinchCommand",
            "--once", "--wait", "20"},
           secure(ks, "/operator"));
  REQUIRE(op.wait_exit(40) == 0);
  REQUIRE(dock.wait_for("\"client\":\"operator\"", 20));
  CHECK(dock.wait_exit(20) == 0);

  // The vehicle's enclave may not write the winch command: refused where it is made.
  Child veh({dockline_bin(), "topic", "pub", topic, "{target_depth: 9.0, client: vehicle}", "--type", "WinchCommand",
             "--once", "--wait", "1"},
            secure(ks, "/vehicle"));
  CHECK(veh.wait_exit(30) == 2);
  CHECK(veh.output().find("cannot create DDS topic 'rt/dock/winch/command'") != std::string::npos);
  CHECK(veh.output().find("Not Allowed By Security") != std::string::npos);
  // Nor set anyone's parameters: a parameter request reaches every component.
  Child vparam({dockline_bin(), "param", "set", "/dock/winch_controller", "target_depth", "6.0"}, secure(ks, "/vehicle"));
  CHECK(vparam.wait_exit(30) == 2);
  CHECK(vparam.output().find("Not Allowed By Security") != std::string::npos);

  // Without credentials: no topic of the secured system is seen (the operator sees the
  // dock's status writer; the intruder nothing), no status sample is read, and a command
  // sent anyway never reaches the dock.
  Child dock2({dockline_bin(), "topic", "echo", topic, "--json", "--wait", "300"}, secure(ks, "/dock"));
  Child status({dockline_bin(), "topic", "pub", "/dock/winch/status", "{}", "--type", "WinchStatus", "--rate", "5", "-n", "1000"},
               secure(ks, "/dock"));
  bool seen = false;
  for (int i = 0; i < 10 && !seen; ++i) {
    Child opl({dockline_bin(), "topic", "list"}, secure(ks, "/operator"));
    REQUIRE(opl.wait_exit(30) == 0);
    seen = opl.output().find("/dock/winch/status") != std::string::npos;
  }
  REQUIRE(seen);
  Child intruder_list({dockline_bin(), "topic", "list"}, insecure());
  REQUIRE(intruder_list.wait_exit(30) == 0);
  CHECK(intruder_list.output().find("/dock/") == std::string::npos);
  Child intruder_echo({dockline_bin(), "topic", "echo", "/dock/winch/status", "-n", "1", "--wait", "5"}, insecure());
  CHECK(intruder_echo.wait_exit(30) == 2);
  CHECK(intruder_echo.output().find("no writer of /dock/winch/status seen within 5") != std::string::npos);
  // The dock's reader is there (it prints the operator's samples) while the intruder sends.
  Child op2({dockline_bin(), "topic", "pub", topic, "{target_depth: 2.0, client: operator2}", "--type", "WinchCommand",
             "--rate", "5", "-n", "100000", "--wait", "20"},
            secure(ks, "/operator"));
  REQUIRE(dock2.wait_for("\"client\":\"operator2\"", 60));
  Child intruder({dockline_bin(), "topic", "pub", topic, "{target_depth: 9.0, client: intruder}", "--type", "WinchCommand",
                  "-n", "5", "--rate", "5", "--wait", "2"},
                 insecure());
  CHECK(intruder.wait_exit(30) == 1);
  CHECK(intruder.output().find("no reader matched: the 5 sample(s) reached no one") != std::string::npos);
  const std::size_t before = dock2.output().size();
  REQUIRE(wait_until([&] { return dock2.output().find("operator2", before) != std::string::npos; }, 20));
  op2.signal(SIGINT);
  op2.wait_exit(10);
  dock2.signal(SIGINT);
  dock2.wait_exit(10);
  status.signal(SIGINT);
  status.wait_exit(10);
  CHECK(dock2.output().find("intruder") == std::string::npos);
}

TEST_CASE("Enforce refuses to start without the enclave's credentials and Permissive warns and runs", "[security]") {
  TempDir d;
  const std::string ks = make_keystore(d);
  Child enforce({dockline_bin(), "topic", "list"}, secure(ks, "/nobody"));
  CHECK(enforce.wait_exit(30) == 2);
  CHECK(enforce.output().find("DDS Security (ROS_SECURITY_STRATEGY=Enforce): enclave /nobody: no folder " + ks +
                              "/enclaves/nobody in the keystore") != std::string::npos);
  auto env = secure(ks, "/nobody");
  env[1] = "ROS_SECURITY_STRATEGY=Permissive";
  Child permissive({dockline_bin(), "topic", "list"}, env);
  CHECK(permissive.wait_exit(30) == 0);
  CHECK(permissive.output().find("warning: DDS Security is enabled but not in effect (Permissive)") != std::string::npos);
  env[1] = "ROS_SECURITY_STRATEGY=Strict";
  Child bad({dockline_bin(), "topic", "list"}, env);
  CHECK(bad.wait_exit(30) == 2);
  CHECK(bad.output().find("ROS_SECURITY_STRATEGY='Strict': expected Enforce or Permissive") != std::string::npos);
  // A certificate from another keystore's CA is refused by Cyclone, and said so.
  TempDir other;
  const std::string ks2 = make_keystore(other);
  fs::copy_file(fs::path(ks2) / "enclaves/dock/cert.pem", fs::path(ks) / "enclaves/dock/cert.pem",
                fs::copy_options::overwrite_existing);
  fs::copy_file(fs::path(ks2) / "enclaves/dock/key.pem", fs::path(ks) / "enclaves/dock/key.pem",
                fs::copy_options::overwrite_existing);
  Child forged({dockline_bin(), "topic", "list"}, secure(ks, "/dock"));
  CHECK(forged.wait_exit(30) == 2);
  CHECK(forged.output().find("with the credentials of enclave /dock") != std::string::npos);
}

namespace {
// The vehicle grants itself every topic and signs that with its own certificate.
void forge_vehicle_permissions(const std::string& ks) {
  const fs::path d = fs::path(ks) / "enclaves/vehicle";
  std::ifstream in(d / "permissions.xml");
  std::string x((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto at = x.find("<publish><topics>");
  REQUIRE(at != std::string::npos);
  x.insert(at + 17, "<topic>*</topic>");
  std::ofstream(d / "evil.xml") << x;
  fs::remove(d / "permissions.p7s");
  Child sign({"openssl", "smime", "-sign", "-text", "-in", (d / "evil.xml").string(), "-out", (d / "permissions.p7s").string(),
              "-signer", (d / "cert.pem").string(), "-inkey", (d / "key.pem").string()});
  REQUIRE(sign.wait_exit(30) == 0);
}

// Does a winch command from the vehicle's enclave reach the dock?
bool vehicle_commands_winch(const std::string& ks) {
  const std::string topic = "/dock/winch/command";
  Child dock({dockline_bin(), "topic", "echo", topic, "-n", "1", "--json", "--wait", "60"}, secure(ks, "/dock"));
  Child veh({dockline_bin(), "topic", "pub", topic, "{target_depth: 9.0, client: forged}", "--type", "WinchCommand",
             "--rate", "5", "-n", "50", "--wait", "10"},
            secure(ks, "/vehicle"));
  veh.wait_exit(60);
  bool got = dock.wait_for("\"client\":\"forged\"", 2).has_value();
  dock.signal(SIGINT);
  dock.wait_exit(10);
  return got;
}
}  // namespace

// CVE-2023-24011: Cyclone 0.10.2 (Debian's, unpatched) verifies a permissions document
// against a store that trusts the permissions CA, so with SROS2's one CA for identities and
// permissions any enclave's own certificate signs valid permissions. dockline's keystore has
// two CAs; with them the forged document is refused.
TEST_CASE("an enclave cannot grant itself permissions (CVE-2023-24011): two CAs", "[security]") {
  TempDir d;
  const std::string ks = make_keystore(d);
  forge_vehicle_permissions(ks);
  Child veh({dockline_bin(), "topic", "list"}, secure(ks, "/vehicle"));
  CHECK(veh.wait_exit(30) == 2);
  CHECK(veh.output().find("with the credentials of enclave /vehicle") != std::string::npos);
  CHECK_FALSE(vehicle_commands_winch(ks));
}

TEST_CASE("with one CA for identities and permissions (SROS2's layout) Cyclone 0.10.2 accepts the forgery",
          "[security]") {
  if (std::string(DDS_VERSION) != "0.10.2") return;  // the finding is this version's; a fixed one may refuse it
  TempDir d;
  const std::string ks = make_keystore(d);
  // Make the identity CA the permissions CA too, as `ros2 security create_keystore` does.
  const fs::path k = ks;
  for (const char* kind : {"cert", "key"}) {
    const std::string dir = std::string(kind) == "cert" ? "public/" : "private/";
    fs::copy_file(k / (dir + "identity_ca." + kind + ".pem"), k / (dir + "permissions_ca." + kind + ".pem"),
                  fs::copy_options::overwrite_existing);
  }
  for (const char* e : {"dock", "vehicle"}) {
    Child c({dockline_bin(), "security", "create_enclave", ks, std::string("/") + e});
    REQUIRE(c.wait_exit(30) == 0);
  }
  fs::remove(k / "enclaves/governance.p7s");
  Child g({"openssl", "smime", "-sign", "-text", "-in", (k / "enclaves/governance.xml").string(), "-out",
           (k / "enclaves/governance.p7s").string(), "-signer", (k / "public/permissions_ca.cert.pem").string(), "-inkey",
           (k / "private/permissions_ca.key.pem").string()});
  REQUIRE(g.wait_exit(30) == 0);
  CHECK_FALSE(vehicle_commands_winch(ks));  // honest permissions: refused
  forge_vehicle_permissions(ks);
  CHECK(vehicle_commands_winch(ks));  // the forgery passes: the vulnerability, on this Cyclone
}

// The operator's link loses a fifth of its packets (Cyclone's own loss injection, as the
// kernel here has no netem): its reliable winch commands all reach the secured dock. With
// the link gone altogether the operator is told that nothing arrived.
TEST_CASE("with 20 % packet loss on the operator's link every winch command reaches the dock", "[security][faults]") {
  TempDir d;
  const std::string ks = make_keystore(d);
  const std::string topic = "/dock/winch/command";
  Child dock({dockline_bin(), "topic", "echo", topic, "-n", "40", "--json", "--wait", "60"}, secure(ks, "/dock"));
  auto env = secure(ks, "/operator");
  const char* uri = std::getenv("CYCLONEDDS_URI");
  REQUIRE(uri);
  env.push_back(std::string("CYCLONEDDS_URI=") + uri + ",<Internal><Test><XmitLossiness>200</XmitLossiness></Test></Internal>");
  Child op({dockline_bin(), "topic", "pub", topic, "{target_depth: 3.0, client: lossy}", "--type", "WinchCommand", "--rate",
            "20", "-n", "40", "--wait", "30"},
           env);
  CHECK(op.wait_exit(90) == 0);
  CHECK(op.output().find("published 40") != std::string::npos);
  REQUIRE(dock.wait_exit(60) == 0);
  std::size_t n = 0;
  for (std::size_t at = 0; (at = dock.output().find("\"client\":\"lossy\"", at)) != std::string::npos; ++at) ++n;
  CHECK(n == 40);
  env.back() = std::string("CYCLONEDDS_URI=") + uri + ",<Internal><Test><XmitLossiness>1000</XmitLossiness></Test></Internal>";
  Child cut({dockline_bin(), "topic", "pub", topic, "{target_depth: 3.0, client: cut}", "--type", "WinchCommand", "--once",
             "--wait", "3"},
            env);
  CHECK(cut.wait_exit(60) == 1);
  CHECK(cut.output().find("no reader matched: the 1 sample(s) reached no one") != std::string::npos);
}
