// Catch2 main for dockline's tests: DDS stays on loopback with the project's
// configuration, and test components are found, whatever the caller's environment.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("CYCLONEDDS_URI", "file://" DOCKLINE_SOURCE_DIR "/config/dds/loopback.xml", 1);
  setenv("DOCKLINE_PLUGIN_PATH", DOCKLINE_TEST_PLUGIN_DIR, 1);
  // ctest gives each test program its own ROS_DOMAIN_ID; run by hand, use 99.
  setenv("ROS_DOMAIN_ID", "99", 0);
  return Catch::Session().run(argc, argv);
}
