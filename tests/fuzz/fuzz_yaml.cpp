// libFuzzer target: scenario and parameter files as a user might mistype them. Loading
// either works or throws dockline::Error naming the file and line; yaml-cpp's own
// exceptions must not escape (a complex key once did: unit_fuzz keeps that case).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "dockline/base/error.hpp"
#include "dockline/base/params.hpp"
#include "dockline/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/dockline-fuzz-yaml-" + std::to_string(getpid()) + ".yaml";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    (void)dockline::sim::load_scenario(path);
  } catch (const dockline::Error&) {
  }
  try {
    (void)dockline::load_param_file(path, "/vehicle/camera_driver");
  } catch (const dockline::Error&) {
  }
  return 0;
}
