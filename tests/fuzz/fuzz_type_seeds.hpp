#pragma once
// The seeds the reflect and typeobject targets write for themselves: with
// DOCKLINE_FUZZ_SEEDS=DIR set, one file per dockline type (named by its C name) holding a
// target-specific prefix and then a default sample of that type, and the target exits.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dockline/reflect.hpp"

// A zero sample of `t`, serialized as a reader receives it: the CDR_LE encapsulation
// header, then XCDR1 (Cyclone writes null strings and empty sequences as empty).
inline std::string default_cdr_sample(const dockline::reflect::TypeInfo& t) {
  std::vector<unsigned char> sample(t.size, 0);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1);
  dds_stream_write(&os, reinterpret_cast<const char*>(sample.data()), t.desc->m_ops);
  std::string bytes("\x00\x01\x00\x00", 4);
  bytes.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  return bytes;
}

// From LLVMFuzzerInitialize: when DOCKLINE_FUZZ_SEEDS is set, writes prefix(i) followed by
// the default sample of type i for every type into that folder and exits.
template <class Prefix>
void write_type_seeds_if_asked(Prefix prefix) {
  const char* dir = std::getenv("DOCKLINE_FUZZ_SEEDS");
  if (!dir) return;
  const auto types = dockline::reflect::all_types();
  for (std::size_t i = 0; i < types.size(); ++i) {
    const std::string bytes = prefix(i) + default_cdr_sample(*types[i]);
    const std::string path = std::string(dir) + "/" + types[i]->c_name;
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fwrite(bytes.data(), 1, bytes.size(), f);
      std::fclose(f);
    }
  }
  std::exit(0);
}
