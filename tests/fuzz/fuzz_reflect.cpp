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
#include <dds/ddsrt/endian.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
  // The encapsulation header: CDR_LE / CDR_BE (XCDR1) or CDR2_LE / CDR2_BE, as a reader sees.
  const uint8_t enc = data[2];
  if (data[1] != 0 || (enc != 0 && enc != 1 && enc != 6 && enc != 7)) return 0;
  const bool little = (enc & 1) != 0;
  const uint32_t xcdr = enc >= 6 ? 2 : 1;
  std::vector<char> payload(data + 5, data + size);  // normalised in place
  const bool bswap = little != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  // Through dockline's guard: Cyclone 0.10.2's normaliser alone accepts some truncated
  // XCDR2 samples and swaps bytes past their end (reflect.hpp, normalize_cdr).
  if (!dockline::reflect::normalize_cdr(*t.desc, payload, bswap, xcdr)) return 0;  // refused, as a reader refuses it
  std::vector<unsigned char> sample(t.size, 0);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(payload.size()), payload.data(), xcdr);
  dds_stream_read(&is, reinterpret_cast<char*>(sample.data()), t.desc->m_ops);
  dds_istream_fini(&is);
  const std::string y = dockline::reflect::to_yaml(t, sample.data());
  const std::string j = dockline::reflect::to_json(t, sample.data());
  if (y.empty() || j.empty() || j.front() != '{') std::abort();  // every sample prints as something
  dds_stream_free_sample(sample.data(), t.desc->m_ops);
  return 0;
}
