#pragma once
// DDS Security for every dockline process, with the environment SROS2 users know:
//   ROS_SECURITY_ENABLE=true             turn it on
//   ROS_SECURITY_STRATEGY=Enforce        refuse to start without valid credentials
//                                        (Permissive, the default: warn and run unsecured)
//   ROS_SECURITY_KEYSTORE=DIR            the keystore (`dockline security create_keystore`)
//   ROS_SECURITY_ENCLAVE_OVERRIDE=/dock  the process's enclave (launch files set it per
//                                        process from `enclave:`; default "/")
// The enclave's files are those `ros2 security` lays out: DIR/enclaves/<enclave>/
// {identity_ca.cert.pem, cert.pem, key.pem, permissions_ca.cert.pem, governance.p7s,
// permissions.p7s}. Cyclone's built-in plugins (authentication, access control,
// cryptography) are found beside the libddsc that this process loaded (Debian keeps them
// in its private folder libddsc0debian/), or in $DOCKLINE_DDS_SECURITY_DIR.
#include <dds/dds.h>

#include <optional>
#include <string>
#include <string_view>

namespace dockline::security {

struct Settings {
  bool enabled = false;
  bool enforce = false;
  std::string keystore;     // ROS_SECURITY_KEYSTORE
  std::string enclave = "/";
  std::string enclave_dir;  // keystore/enclaves/<enclave>
};

// What is wrong with an enclave name ("" when it is one: absolute, like /dock or /vehicle/
// camera, or "/" itself, with no trailing '/', no "..", and only the characters of a ROS name).
std::string enclave_error(std::string_view name);

// Reads the environment; throws dockline::Error for a value it cannot use (a strategy that
// is neither Enforce nor Permissive, an enclave that is not an absolute name).
Settings from_environment();

// The folder holding libdds_security_{auth,ac,crypto}.so; throws Error saying where it looked.
std::string plugin_dir();

// Sets the participant QoS properties that enable Cyclone's security plugins with the
// enclave's credentials. Returns nullopt when that was done; otherwise the reason it could
// not be (a missing file, named), which Enforce turns into an error and Permissive into a
// warning (the caller decides).
std::optional<std::string> apply(const Settings& s, dds_qos_t* participant_qos);

}  // namespace dockline::security
