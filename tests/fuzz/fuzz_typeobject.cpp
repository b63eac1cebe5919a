// libFuzzer target: a topic's type as discovery delivers it (XTypes TypeInformation and
// TypeMapping, which Cyclone deserialises and validates), turned into a run-time type
// description by build_type, and a sample decoded by it (XCDR1 or XCDR2, either byte
// order) and printed as YAML and JSON: the path of `dockline topic echo` on a foreign
// topic. Input: u16 length, TypeInformation bytes, u16 length, TypeMapping bytes, then
// the sample with its encapsulation header. Errors are TypeError or DecodeError; nothing
// else may escape, and nothing may crash.
//
// DOCKLINE_FUZZ_SEEDS=DIR fuzz_typeobject writes one seed per dockline type (its own
// TypeInformation, TypeMapping and a default sample) into DIR and exits:
// tests/fuzz/corpus/typeobject came from that.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_xqos.h>  // ddsi_typelib.h needs its QoS types first
#include <dds/ddsi/ddsi_typelib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/dynamic_type.hpp"
#include "dockline/introspection/type_object.hpp"
#include "dockline/reflect.hpp"

namespace di = dockline::introspection;

namespace {

void put16(std::string& out, std::size_t n) {
  out += static_cast<char>(n & 0xff);
  out += static_cast<char>((n >> 8) & 0xff);
}

void write_seeds(const char* dir) {
  for (const dockline::reflect::TypeInfo* t : dockline::reflect::all_types()) {
    const dds_topic_descriptor_t* d = t->desc;
    if (d->type_information.sz > 0xffff || d->type_mapping.sz > 0xffff) continue;
    std::string bytes;
    put16(bytes, d->type_information.sz);
    bytes.append(reinterpret_cast<const char*>(d->type_information.data), d->type_information.sz);
    put16(bytes, d->type_mapping.sz);
    bytes.append(reinterpret_cast<const char*>(d->type_mapping.data), d->type_mapping.sz);
    std::vector<unsigned char> sample(t->size, 0);
    dds_ostream_t os;
    dds_ostream_init(&os, 0, 1);
    dds_stream_write(&os, reinterpret_cast<const char*>(sample.data()), d->m_ops);
    bytes += std::string("\x00\x01\x00\x00", 4);
    bytes.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
    dds_ostream_fini(&os);
    const std::string path = std::string(dir) + "/" + t->c_name;
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fwrite(bytes.data(), 1, bytes.size(), f);
      std::fclose(f);
    }
  }
}

// The next length-prefixed part, or false when the input ends first.
bool take(const uint8_t*& p, const uint8_t* end, std::span<const uint8_t>& part) {
  if (end - p < 2) return false;
  const std::size_t n = p[0] | (static_cast<std::size_t>(p[1]) << 8);
  p += 2;
  if (static_cast<std::size_t>(end - p) < n) return false;
  part = {p, n};
  p += n;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("DOCKLINE_FUZZ_SEEDS")) {
    write_seeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const uint8_t *p = data, *end = data + size;
  std::span<const uint8_t> ti_bytes, tm_bytes;
  if (!take(p, end, ti_bytes) || !take(p, end, tm_bytes) || ti_bytes.empty() || tm_bytes.empty()) return 0;
  // Cyclone's own deserialisers (they validate, as discovery does) need writable copies.
  std::vector<unsigned char> ti_copy(ti_bytes.begin(), ti_bytes.end()), tm_copy(tm_bytes.begin(), tm_bytes.end());
  ddsi_sertype_cdr_data_t ti{static_cast<uint32_t>(ti_copy.size()), ti_copy.data()};
  ddsi_sertype_cdr_data_t tm{static_cast<uint32_t>(tm_copy.size()), tm_copy.data()};
  ddsi_typeinfo_t* info = ddsi_typeinfo_deser(&ti);
  ddsi_typemap_t* map = info ? ddsi_typemap_deser(&tm) : nullptr;
  if (info && map) {
    // Both wrappers hold exactly one XTypes struct (ddsi_xt_impl.h), as in unit_dynamic_cdr.
    const auto& pairs = reinterpret_cast<const DDS_XTypes_TypeMapping*>(map)->identifier_object_pair_complete;
    auto lookup = [&](const DDS_XTypes_TypeIdentifier& id) -> const DDS_XTypes_TypeObject* {
      for (uint32_t i = 0; i < pairs._length; ++i) {
        const auto& q = pairs._buffer[i];
        if (q.type_identifier._d == id._d && std::memcmp(q.type_identifier._u.equivalence_hash, id._u.equivalence_hash, 14) == 0)
          return &q.type_object;
      }
      return nullptr;
    };
    const auto* root = reinterpret_cast<const DDS_XTypes_TypeIdentifier*>(ddsi_typeinfo_complete_typeid(info));
    // DOCKLINE_FUZZ_TRACE=1: say how far each input got (to check the seeds).
    static const bool trace = std::getenv("DOCKLINE_FUZZ_TRACE") != nullptr;
    try {
      if (root) {
        auto types = di::build_type(*root, lookup);
        if (types && types->root && !di::unsupported_part(*types->root)) {
          const di::Value v = di::decode(*types->root, std::span<const uint8_t>(p, static_cast<std::size_t>(end - p)));
          const std::string y = di::to_yaml(v);
          (void)di::to_json(v);
          if (trace) std::fprintf(stderr, "decoded %s: %zu bytes of YAML\n", types->root->name.c_str(), y.size());
        }
      }
    } catch (const di::TypeError& e) {
      if (trace) std::fprintf(stderr, "type error: %s\n", e.what());
    } catch (const di::DecodeError& e) {
      if (trace) std::fprintf(stderr, "decode error: %s\n", e.what());
    }
  } else if (std::getenv("DOCKLINE_FUZZ_TRACE")) {
    std::fprintf(stderr, "refused by Cyclone: %s\n", info ? "TypeMapping" : "TypeInformation");
  }
  if (info) dds_free_typeinfo(info);
  if (map) {
    ddsi_typemap_fini(map);
    dds_free(map);
  }
  return 0;
}
