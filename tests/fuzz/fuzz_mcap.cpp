// libFuzzer target: an MCAP file from anywhere (another writer, a cut recording, a hostile
// one). Opening and reading every message either works or throws dockline's FormatError;
// any other exception (bad_alloc, out_of_range) escapes and is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "dockline/recorder/mcap.hpp"

namespace mc = dockline::recorder::mcap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/dockline-fuzz-mcap-" + std::to_string(getpid()) + ".mcap";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    mc::Reader r(path);
    uint64_t bytes = 0;
    r.for_each([&](const mc::MessageView& v) {
      bytes += v.data.size();
      return true;
    });
    for (const auto& [id, c] : r.channels()) (void)r.schema_of(c);
  } catch (const dockline::Error&) {
  }
  return 0;
}
