// libFuzzer target: launch files as a user might mistype them. Loading one either works or
// throws LaunchError (every mistake with its file:line) or dockline::Error; nothing else may
// escape, and nothing may crash. Component types and their parameters are not looked up
// (that needs the component plugins, which `dockline launch` loads): the file's own
// structure, substitutions, includes, names, dependencies and parameter files are.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input_file.hpp"

#include "dockline/base/error.hpp"
#include "dockline/bringup/launch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz_input_file(".launch.yaml", data, size);
  if (path.empty()) return 0;
  dockline::bringup::LoadOptions o;
  o.check_components = false;
  // No arguments: one given but not declared is an error, and the parser goes on after an
  // error (it reports them all), so a file that needs one is still read to its end.
  try {
    (void)dockline::bringup::load_launch(path, o);
  } catch (const dockline::bringup::LaunchError&) {
  } catch (const dockline::Error&) {
  }
  return 0;
}
