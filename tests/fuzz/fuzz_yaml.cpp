// libFuzzer target: scenario and parameter files as a user might mistype them. Loading
// either works or throws dockline::Error naming the file and line; yaml-cpp's own
// exceptions must not escape (a complex key once did: unit_fuzz keeps that case).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input_file.hpp"

#include "dockline/base/error.hpp"
#include "dockline/base/params.hpp"
#include "dockline/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz_input_file(".yaml", data, size);
  if (path.empty()) return 0;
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
