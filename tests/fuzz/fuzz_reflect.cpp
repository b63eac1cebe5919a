// libFuzzer target: samples of dockline's own types as they arrive from the wire or a
// recording, through the path every reader takes: Cyclone's validating normaliser and
// deserialiser for the type's ops, then dockline's reflection printers (YAML and JSON)
// walking whatever came out (any bytes in strings, NaNs, long sequences). The first
// input byte picks the type (modulo their number); the rest is the serialized sample
// with its 4-byte encapsulation header. A sample the normaliser refuses is dropped, as a
// DDS reader drops it; a crash, a leak or a sanitizer report is a finding.
//
// DOCKLINE_FUZZ_SEEDS=DIR fuzz_reflect writes one seed per type (a default sample with
// a few fields set) into DIR and exits: tests/fuzz/corpus/reflect came from that.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "dockline/reflect.hpp"
#include "fuzz_type_seeds.hpp"

using dockline::reflect::TypeInfo;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  write_type_seeds_if_asked([](std::size_t i) { return std::string(1, static_cast<char>(i)); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto types = dockline::reflect::all_types();
  if (size < 5 || types.empty()) return 0;
  const TypeInfo& t = *types[data[0] % types.size()];
  // The rest is what a reader sees: the encapsulation header (CDR or CDR2, either byte
  // order, the padding count), then the sample, decoded as `bag echo` and `plot` decode:
  // reflect::deserialize, Cyclone's normaliser behind dockline's guard (reflect.hpp,
  // normalize_cdr: alone, Cyclone 0.10.2 accepts some truncated XCDR2 samples and swaps
  // bytes past their end).
  std::shared_ptr<void> sample;
  try {
    sample = dockline::reflect::deserialize(t, std::span<const uint8_t>(data + 1, size - 1));
  } catch (const std::runtime_error&) {
    return 0;  // refused, as a reader refuses it
  }
  const std::string y = dockline::reflect::to_yaml(t, sample.get());
  const std::string j = dockline::reflect::to_json(t, sample.get());
  if (y.empty() || j.empty() || j.front() != '{') std::abort();  // every sample prints as something
  return 0;
}
