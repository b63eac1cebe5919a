#include "dockline/core/security.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "dockline/base/error.hpp"
#include "dockline/core/names.hpp"

namespace dockline::security {

namespace fs = std::filesystem;

namespace {
std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}
const char* kPlugins[] = {"libdds_security_auth.so", "libdds_security_ac.so", "libdds_security_crypto.so"};
bool has_plugins(const fs::path& d) {
  for (const char* p : kPlugins)
    if (!fs::exists(d / p)) return false;
  return true;
}
}  // namespace

std::string enclave_error(std::string_view name) {
  if (name.empty() || name.front() != '/') return "an enclave is an absolute name like /dock";
  if (name.size() > 1 && name.back() == '/') return "an enclave name does not end in '/'";
  if (name.find("..") != std::string_view::npos) return "an enclave name has no '..'";
  return check_name(name);
}

Settings from_environment() {
  Settings s;
  std::string en = env("ROS_SECURITY_ENABLE");
  s.enabled = en == "true" || en == "1" || en == "True" || en == "TRUE";
  std::string strategy = env("ROS_SECURITY_STRATEGY");
  if (strategy.empty() || strategy == "Permissive") s.enforce = false;
  else if (strategy == "Enforce") s.enforce = true;
  else throw Error("ROS_SECURITY_STRATEGY='" + strategy + "': expected Enforce or Permissive");
  s.keystore = env("ROS_SECURITY_KEYSTORE");
  if (std::string o = env("ROS_SECURITY_ENCLAVE_OVERRIDE"); !o.empty()) s.enclave = o;
  if (auto why = enclave_error(s.enclave); !why.empty())
    throw Error("ROS_SECURITY_ENCLAVE_OVERRIDE='" + s.enclave + "': " + why);
  if (!s.keystore.empty()) {
    fs::path d = fs::path(s.keystore) / "enclaves";
    if (s.enclave != "/") d /= s.enclave.substr(1);
    s.enclave_dir = d.string();
  }
  return s;
}

std::string plugin_dir() {
  std::vector<fs::path> tried;
  if (std::string d = env("DOCKLINE_DDS_SECURITY_DIR"); !d.empty()) {
    if (has_plugins(d)) return d;
    throw Error("DOCKLINE_DDS_SECURITY_DIR=" + d + " does not hold " + kPlugins[0] + ", " + kPlugins[1] + " and " + kPlugins[2]);
  }
  // Beside the libddsc that this process loaded, and in the folders distributions use.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) && info.dli_fname) {
    fs::path lib = fs::weakly_canonical(info.dli_fname).parent_path();
    for (fs::path d : {lib, lib / "libddsc0debian", lib / "cyclonedds", lib.parent_path()}) {
      if (has_plugins(d)) return d.string();
      tried.push_back(d);
    }
  }
  std::string where;
  for (auto& t : tried) where += (where.empty() ? "" : ", ") + t.string();
  throw Error(std::string("Cyclone's DDS Security plugins (") + kPlugins[0] + " ...) not found in " +
              (where.empty() ? "the folder of libddsc" : where) + "; set DOCKLINE_DDS_SECURITY_DIR");
}

std::optional<std::string> apply(const Settings& s, dds_qos_t* q) {
  if (s.keystore.empty()) return "ROS_SECURITY_KEYSTORE is not set";
  const fs::path d = s.enclave_dir;
  if (!fs::is_directory(d)) return "enclave " + s.enclave + ": no folder " + d.string() + " in the keystore";
  struct File { const char* prop; const char* name; };
  const File files[] = {{"dds.sec.auth.identity_ca", "identity_ca.cert.pem"},
                        {"dds.sec.auth.identity_certificate", "cert.pem"},
                        {"dds.sec.auth.private_key", "key.pem"},
                        {"dds.sec.access.permissions_ca", "permissions_ca.cert.pem"},
                        {"dds.sec.access.governance", "governance.p7s"},
                        {"dds.sec.access.permissions", "permissions.p7s"}};
  for (auto& f : files)
    if (!fs::exists(d / f.name)) return "enclave " + s.enclave + ": " + (d / f.name).string() + " is missing";
  std::string dir;
  try {
    dir = plugin_dir();
  } catch (const Error& e) {
    return e.what();
  }
  for (auto& f : files) dds_qset_prop(q, f.prop, ("file:" + fs::canonical(d / f.name).string()).c_str());
  const fs::path p = dir;
  dds_qset_prop(q, "dds.sec.auth.library.path", (p / "libdds_security_auth.so").c_str());
  dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(q, "dds.sec.access.library.path", (p / "libdds_security_ac.so").c_str());
  dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(q, "dds.sec.crypto.library.path", (p / "libdds_security_crypto.so").c_str());
  dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
  return std::nullopt;
}

}  // namespace dockline::security
