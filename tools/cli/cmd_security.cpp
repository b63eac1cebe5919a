// `dockline security create_keystore DIR [--policy F]` and `create_enclave DIR NAME`: a
// DDS Security keystore laid out as `ros2 security` (SROS2) makes it, signed with openssl:
//   DIR/public/identity_ca.cert.pem, permissions_ca.cert.pem (ca.cert.pem -> identity_ca.cert.pem)
//   DIR/private/identity_ca.key.pem, permissions_ca.key.pem (ca.key.pem -> identity_ca.key.pem)
//   DIR/enclaves/governance.xml, governance.p7s
//   DIR/enclaves/<enclave>/{key.pem, cert.pem, permissions.xml, permissions.p7s,
//                           identity_ca.cert.pem, permissions_ca.cert.pem, governance.p7s (links)}
// Two CAs (EC prime256v1), not SROS2's one: the identity CA signs the enclaves'
// certificates, the permissions CA only the governance and permissions documents. With one
// CA, Cyclone 0.10.2 (Debian's, CVE-2023-24011) accepts a permissions document signed by
// any enclave's own certificate, since it chains to that CA: a vehicle could grant itself
// the winch. ca.cert.pem and ca.key.pem are the identity CA's (SROS2's names). The
// governance requires authentication and encrypts discovery, liveliness and data; each
// enclave's permissions are its policy entry plus the policy's `common` grants.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>

#include <yaml-cpp/yaml.h>

#include "cli.hpp"
#include "dockline/base/error.hpp"
#include "dockline/base/yaml_file.hpp"
#include "dockline/bringup/spawn.hpp"
#include "dockline/core/security.hpp"

namespace dockline::cli {

namespace fs = std::filesystem;

namespace {

// Runs openssl; its own words on failure.
void openssl(std::vector<std::string> args, const std::string& what) {
  args.insert(args.begin(), "openssl");
  bringup::SpawnOptions so;
  so.argv = args;
  so.out = bringup::Stream::Null;
  so.err = bringup::Stream::Pipe;
  auto c = bringup::spawn(so);
  std::string err;
  char buf[512];
  ssize_t n;
  while ((n = read(c.err_fd, buf, sizeof buf)) > 0) err.append(buf, static_cast<std::size_t>(n));
  close(c.err_fd);
  int rc = bringup::wait_child(c.pid);
  if (rc == 127) throw Error("security: openssl not found (apt-get install openssl)");
  if (rc != 0) throw Error("security: openssl failed to " + what + " (exit " + std::to_string(rc) + "): " + err);
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw Error("security: cannot write " + p.string());
}

// A relative symbolic link `link` -> `target` (replaced if present).
void link_to(const fs::path& target, const fs::path& link) {
  std::error_code ec;
  fs::remove(link, ec);
  fs::create_symlink(fs::relative(target, link.parent_path()), link);
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else o += c;
  }
  return o;
}

std::string utc(std::time_t t) {
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", std::gmtime(&t));
  return b;
}

// Domain ids 0..230: Cyclone 0.10.2 refuses a range beyond 230 in governance and permissions.
constexpr const char* kDomains = "<domains><id_range><min>0</min><max>230</max></id_range></domains>";

std::string governance_xml() {
  return std::string(R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- dockline's governance (dockline security create_keystore): only authenticated participants
     join; discovery, liveliness and data are encrypted and authenticated on every topic. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      )") + kDomains + R"(
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

struct Grants {
  std::vector<std::string> publish, subscribe;  // DDS topic expressions (rt/...)
};

std::vector<std::string> topic_list(const YAML::Node& n, const std::string& where) {
  std::vector<std::string> out;
  if (!n || n.IsNull()) return out;
  if (!n.IsSequence()) throw Error(where + ": a list of topic names");
  for (const auto& t : n) {
    if (!t.IsScalar()) throw Error(where + ": a list of topic names");
    std::string s = t.Scalar();
    if (s == "*") out.push_back("*");
    else if (s.starts_with("/")) out.push_back("rt" + s);
    else throw Error(where + ": '" + s + "' is not an absolute ROS topic name (or '*')");
  }
  return out;
}

// A policy file, read once; throws naming the file when it has no `enclaves:` map.
YAML::Node load_policy(const std::string& policy) {
  YAML::Node root = load_yaml_file(policy, "security policy");
  if (!root.IsMap() || !root["enclaves"] || !root["enclaves"].IsMap())
    throw Error(policy + ": a security policy needs an `enclaves:` map");
  return root;
}

// The policy's grants for `enclave` (common included); throws naming the file and what.
Grants grants_for(const YAML::Node& root, const std::string& policy, const std::string& enclave) {
  Grants g;
  for (const char* k : {"publish", "subscribe"})
    for (auto& t : topic_list(root["common"] ? root["common"][k] : YAML::Node(), policy + ": common." + k))
      (std::string(k) == "publish" ? g.publish : g.subscribe).push_back(t);
  const YAML::Node e = root["enclaves"][enclave];
  if (!e) {
    std::string names;
    for (const auto& kv : root["enclaves"]) names += (names.empty() ? "" : ", ") + kv.first.Scalar();
    throw Error(policy + ": no enclave " + enclave + " (it has " + names + ")");
  }
  for (const char* k : {"publish", "subscribe"})
    for (auto& t : topic_list(e[k], policy + ": enclaves." + enclave + "." + k))
      (std::string(k) == "publish" ? g.publish : g.subscribe).push_back(t);
  return g;
}

std::string permissions_xml(const std::string& enclave, const Grants& g) {
  const std::time_t now = std::time(nullptr);
  auto topics = [](const std::vector<std::string>& ts) {
    std::string s = "<topics>";
    for (auto& t : ts) s += "<topic>" + xml_escape(t) + "</topic>";
    return s + "</topics>";
  };
  std::string x = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- dockline security create_enclave: the grants of enclave )" + xml_escape(enclave) + R"( -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")" + xml_escape(enclave) + R"(">
      <subject_name>CN=)" + xml_escape(enclave) + R"(</subject_name>
      <validity><not_before>)" + utc(now - 3600) + "</not_before><not_after>" + utc(now + 10 * 365 * 86400) +
                  R"(</not_after></validity>
      <allow_rule>
        )" + kDomains + "\n";
  if (!g.publish.empty()) x += "        <publish>" + topics(g.publish) + "</publish>\n";
  if (!g.subscribe.empty()) x += "        <subscribe>" + topics(g.subscribe) + "</subscribe>\n";
  x += R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return x;
}

void sign(const fs::path& ks, const fs::path& in, const fs::path& out) {
  openssl({"smime", "-sign", "-text", "-in", in.string(), "-out", out.string(), "-signer",
           (ks / "public/permissions_ca.cert.pem").string(), "-inkey", (ks / "private/permissions_ca.key.pem").string()},
          "sign " + in.string());
}

std::string check_enclave(const std::string& name) {
  // The root enclave "/" is the keystore's enclaves/ folder itself: not one to create.
  if (name == "/" || !security::enclave_error(name).empty())
    throw Error("security: '" + name + "' is not an enclave name like /dock or /vehicle/camera");
  return name;
}

void require_keystore(const fs::path& ks) {
  for (const char* f : {"public/identity_ca.cert.pem", "private/identity_ca.key.pem", "public/permissions_ca.cert.pem",
                        "private/permissions_ca.key.pem"})
    if (!fs::exists(ks / f))
      throw Error("security: " + ks.string() + " is not a keystore (no " + f + "): create_keystore first");
}

// An enclave of the keystore `ks` (require_keystore), with `g`, its grants (grants_for),
// both checked before anything is written.
void create_enclave(const fs::path& ks, const std::string& name, const Grants& g) {
  const fs::path d = ks / "enclaves" / name.substr(1);
  fs::create_directories(d);
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", (d / "key.pem").string()}, "make the key of " + name);
  fs::permissions(d / "key.pem", fs::perms::owner_read | fs::perms::owner_write);
  std::string cn;  // openssl's -subj takes '/' between attributes: the enclave's own are escaped
  for (char c : name) cn += c == '/' ? std::string("\\/") : std::string(1, c);
  openssl({"req", "-new", "-key", (d / "key.pem").string(), "-subj", "/CN=" + cn, "-out", (d / "req.pem").string()},
          "make the certificate request of " + name);
  std::random_device rd;
  openssl({"x509", "-req", "-sha256", "-days", "3650", "-in", (d / "req.pem").string(), "-CA",
           (ks / "public/identity_ca.cert.pem").string(), "-CAkey", (ks / "private/identity_ca.key.pem").string(),
           "-set_serial", std::to_string(rd() % 2000000000u + 1), "-out", (d / "cert.pem").string()},
          "sign the certificate of " + name);
  fs::remove(d / "req.pem");
  write_text(d / "permissions.xml", permissions_xml(name, g));
  sign(ks, d / "permissions.xml", d / "permissions.p7s");
  link_to(ks / "public/identity_ca.cert.pem", d / "identity_ca.cert.pem");
  link_to(ks / "public/permissions_ca.cert.pem", d / "permissions_ca.cert.pem");
  link_to(ks / "enclaves/governance.p7s", d / "governance.p7s");
  std::printf("enclave %s: %s (publish %zu, subscribe %zu topic expressions)\n", name.c_str(), d.c_str(), g.publish.size(),
              g.subscribe.size());
}

}  // namespace

int cmd_security(Args a) {
  auto usage = [] {
    return Error("usage: dockline security create_keystore DIR [--policy F] | create_enclave DIR NAME [--policy F]");
  };
  if (a.rest().empty()) throw usage();
  std::string sub = a.rest()[0];
  a.rest().erase(a.rest().begin());
  std::string policy = a.option("--policy").value_or(std::string(DOCKLINE_SOURCE_DIR) + "/config/security/policy.yaml");
  a.no_more_options();
  if (sub == "create_keystore") {
    if (a.rest().size() != 1) throw usage();
    const fs::path ks = fs::absolute(a.rest()[0]);
    if (fs::exists(ks / "private/identity_ca.key.pem") || fs::exists(ks / "private/ca.key.pem"))
      throw Error("security: " + ks.string() + " already has a CA; add enclaves with create_enclave");
    const YAML::Node root = load_policy(policy);
    std::vector<std::pair<std::string, Grants>> enclaves;  // every entry checked before the CA is made
    for (const auto& kv : root["enclaves"]) {
      const std::string n = check_enclave(kv.first.Scalar());
      enclaves.emplace_back(n, grants_for(root, policy, n));
    }
    fs::create_directories(ks / "public");
    fs::create_directories(ks / "private");
    fs::create_directories(ks / "enclaves");
    for (const char* ca : {"identity_ca", "permissions_ca"}) {
      const fs::path key = ks / "private" / (std::string(ca) + ".key.pem");
      openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key.string()}, std::string("make the ") + ca + " key");
      fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write);
      openssl({"req", "-new", "-x509", "-sha256", "-days", "3650", "-key", key.string(), "-subj",
               std::string("/CN=dockline ") + (std::string(ca) == "identity_ca" ? "identity" : "permissions") + " CA", "-out",
               (ks / "public" / (std::string(ca) + ".cert.pem")).string()},
              std::string("make the ") + ca + " certificate");
    }
    link_to(ks / "public/identity_ca.cert.pem", ks / "public/ca.cert.pem");
    link_to(ks / "private/identity_ca.key.pem", ks / "private/ca.key.pem");
    write_text(ks / "enclaves/governance.xml", governance_xml());
    sign(ks, ks / "enclaves/governance.xml", ks / "enclaves/governance.p7s");
    std::printf("keystore %s: identity CA, permissions CA, governance (authenticated, encrypted)\n", ks.c_str());
    for (auto& [n, g] : enclaves) create_enclave(ks, n, g);
    std::printf("security keystore=%s enclaves=%zu policy=%s\n", ks.c_str(), enclaves.size(), policy.c_str());
    return 0;
  }
  if (sub == "create_enclave") {
    if (a.rest().size() != 2) throw usage();
    const fs::path ks = fs::absolute(a.rest()[0]);
    const std::string name = check_enclave(a.rest()[1]);
    require_keystore(ks);
    create_enclave(ks, name, grants_for(load_policy(policy), policy, name));
    return 0;
  }
  throw usage();
}

}  // namespace dockline::cli
