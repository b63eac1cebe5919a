// libFuzzer target: an MCAP file from anywhere (another writer, a cut recording, a hostile
// one). Opening it and reading every message, attachment and metadata record either works
// or throws dockline's FormatError; any other exception (bad_alloc, out_of_range) escapes
// and is a finding. The corpus holds @mcap/core variants (tests/npm/write_variants.mjs).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input_file.hpp"

#include "dockline/recorder/mcap.hpp"

namespace mc = dockline::recorder::mcap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz_input_file(".mcap", data, size);
  if (path.empty()) return 0;
  try {
    mc::Reader r(path);
    uint64_t bytes = 0;
    r.for_each([&](const mc::MessageView& v) {
      bytes += v.data.size();
      return true;
    });
    for (const auto& [id, c] : r.channels()) (void)r.schema_of(c);
    for (const auto& a : r.attachments()) {
      try {
        bytes += r.attachment_data(a).size();
      } catch (const dockline::Error&) {  // a bad attachment spoils only itself
      }
    }
    for (const auto& m : r.metadata()) bytes += m.metadata.size();
  } catch (const dockline::Error&) {
  }
  return 0;
}
