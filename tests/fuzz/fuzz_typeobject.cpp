// libFuzzer target: hostile XTypes type objects, as a foreign writer's type discovery may
// deliver them, turned into a run-time type description by build_type, and a sample
// decoded by it (XCDR1 or XCDR2, either byte order) and printed as YAML and JSON: the
// path of `dockline topic echo` on a foreign topic.
//
// The type objects start from a real dockline type's (its descriptor's TypeInformation
// and TypeMapping, which Cyclone deserialises) and are then mutated as structures, so that
// every input is a well-formed TypeObject that says something unexpected: members whose
// type is another type of the map (the type itself among them: recursion), a primitive
// kind (valid or not), a bounded string, a sequence of another type, fewer members,
// flipped extensibility and member flags. (Byte-level mutation of the serialised objects
// tests Cyclone's deserialiser instead, and Cyclone 0.10.2's ddsi_typemap_deser aborts on
// some inputs that its own normaliser accepts: not dockline's code.)
//
// Input: u8 type index (modulo the number of dockline types), u8 number of mutations
// (at most 16), 4 bytes per mutation, then the sample with its encapsulation header.
// Errors are TypeError or DecodeError; nothing else may escape, and nothing may crash.
//
// DOCKLINE_FUZZ_SEEDS=DIR fuzz_typeobject writes one seed per dockline type (no mutation,
// a default sample) into DIR and exits: tests/fuzz/corpus/typeobject came from that.
// DOCKLINE_FUZZ_TRACE=1: how far each input got, on stderr.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_xqos.h>  // ddsi_typelib.h needs its QoS types first
#include <dds/ddsi/ddsi_typelib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/dynamic_type.hpp"
#include "dockline/introspection/type_object.hpp"
#include "dockline/reflect.hpp"
#include "fuzz_type_seeds.hpp"

namespace di = dockline::introspection;
using dockline::reflect::TypeInfo;

namespace {

// A dockline type's own type objects, deserialised once (trusted: idlc wrote them).
struct Idlc {
  ddsi_typeinfo_t* info = nullptr;
  ddsi_typemap_t* map = nullptr;
  const DDS_XTypes_TypeIdentifier* root = nullptr;
  const DDS_XTypes_TypeMapping* mapping() const { return reinterpret_cast<const DDS_XTypes_TypeMapping*>(map); }
};

const Idlc& idlc(std::size_t i) {
  // Never destroyed: kept (and reachable) for the process's life.
  static const std::vector<Idlc>* all = [] {
    auto* v = new std::vector<Idlc>;
    for (const TypeInfo* t : dockline::reflect::all_types()) {
      Idlc x;
      ddsi_sertype_cdr_data_t ti{t->desc->type_information.sz, t->desc->type_information.data};
      ddsi_sertype_cdr_data_t tm{t->desc->type_mapping.sz, t->desc->type_mapping.data};
      x.info = ddsi_typeinfo_deser(&ti);
      x.map = ddsi_typemap_deser(&tm);
      if (x.info) x.root = reinterpret_cast<const DDS_XTypes_TypeIdentifier*>(ddsi_typeinfo_complete_typeid(x.info));
      v->push_back(x);
    }
    return v;
  }();
  return (*all)[i];
}

bool same_hash(const DDS_XTypes_TypeIdentifier& a, const DDS_XTypes_TypeIdentifier& b) {
  return a._d == b._d && std::memcmp(a._u.equivalence_hash, b._u.equivalence_hash, 14) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // No mutation: the type's own type objects and its default sample.
  write_type_seeds_if_asked([](std::size_t i) { return std::string{static_cast<char>(i), '\0'}; });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto types = dockline::reflect::all_types();
  if (size < 2 || types.empty()) return 0;
  const Idlc& base = idlc(data[0] % types.size());
  if (!base.map || !base.root) return 0;
  const std::size_t n_ops = std::min<std::size_t>(data[1], 16);
  if (size < 2 + 4 * n_ops) return 0;
  const uint8_t* ops = data + 2;
  const std::span<const uint8_t> sample(data + 2 + 4 * n_ops, size - 2 - 4 * n_ops);
  static const bool trace = std::getenv("DOCKLINE_FUZZ_TRACE") != nullptr;

  // Shallow copies of the map's pairs; a struct's member list copied too, so mutations
  // never touch (or free) what Cyclone owns.
  const auto& pairs = base.mapping()->identifier_object_pair_complete;
  std::vector<DDS_XTypes_TypeIdentifierTypeObjectPair> objs(pairs._buffer, pairs._buffer + pairs._length);
  std::vector<std::unique_ptr<DDS_XTypes_CompleteStructMember[]>> members;
  std::vector<std::unique_ptr<DDS_XTypes_TypeIdentifier>> elements;
  for (auto& p : objs) {
    auto& c = p.type_object._u.complete;
    if (p.type_object._d != DDS_XTypes_EK_COMPLETE || c._d != DDS_XTypes_TK_STRUCTURE) continue;
    auto& seq = c._u.struct_type.member_seq;
    auto copy = std::make_unique<DDS_XTypes_CompleteStructMember[]>(seq._length ? seq._length : 1);
    std::copy(seq._buffer, seq._buffer + seq._length, copy.get());
    seq._buffer = copy.get();
    members.push_back(std::move(copy));
  }
  std::vector<DDS_XTypes_CompleteStructType*> structs;
  for (auto& p : objs)
    if (p.type_object._d == DDS_XTypes_EK_COMPLETE && p.type_object._u.complete._d == DDS_XTypes_TK_STRUCTURE)
      structs.push_back(&p.type_object._u.complete._u.struct_type);
  for (std::size_t k = 0; k < n_ops && !structs.empty() && !objs.empty(); ++k) {
    const uint8_t op = ops[4 * k], a = ops[4 * k + 1], b = ops[4 * k + 2], c = ops[4 * k + 3];
    DDS_XTypes_CompleteStructType& st = *structs[a % structs.size()];
    auto& seq = st.member_seq;
    DDS_XTypes_CompleteStructMember* m = seq._length ? &seq._buffer[b % seq._length] : nullptr;
    DDS_XTypes_TypeIdentifier id{};
    switch (op % 7) {
      case 0:  // another type of the map, the struct itself among them
        if (m) m->common.member_type_id = objs[c % objs.size()].type_identifier;
        break;
      case 1:  // a primitive kind, valid or not
        if (m) id._d = static_cast<uint8_t>(c % 0x20), m->common.member_type_id = id;
        break;
      case 2:  // a bounded string
        if (m) id._d = DDS_XTypes_TI_STRING8_SMALL, id._u.string_sdefn.bound = c, m->common.member_type_id = id;
        break;
      case 3: {  // a sequence of another type of the map
        if (!m) break;
        elements.push_back(std::make_unique<DDS_XTypes_TypeIdentifier>(objs[c % objs.size()].type_identifier));
        id._d = DDS_XTypes_TI_PLAIN_SEQUENCE_SMALL;
        id._u.seq_sdefn.header.equiv_kind = DDS_XTypes_EK_COMPLETE;
        id._u.seq_sdefn.bound = b;
        id._u.seq_sdefn.element_identifier = elements.back().get();
        m->common.member_type_id = id;
        break;
      }
      case 4:  // fewer members
        seq._length = std::min<uint32_t>(seq._length, c % 8);
        break;
      case 5:  // final / appendable / mutable / nested / autoid flags
        st.struct_flags ^= static_cast<uint16_t>(1u << (c % 8));
        break;
      case 6:  // optional / key / must-understand / external flags of a member
        if (m) m->common.member_flags ^= static_cast<uint16_t>(1u << (c % 8));
        break;
    }
  }
  auto lookup = [&](const DDS_XTypes_TypeIdentifier& id) -> const DDS_XTypes_TypeObject* {
    for (auto& p : objs)
      if (same_hash(p.type_identifier, id)) return &p.type_object;
    return nullptr;
  };
  try {
    auto built = di::build_type(*base.root, lookup);
    if (built && built->root && !di::unsupported_part(*built->root)) {
      const di::Value v = di::decode(*built->root, sample);
      const std::string y = di::to_yaml(v);
      (void)di::to_json(v);
      if (trace) std::fprintf(stderr, "decoded %s: %zu bytes of YAML\n", built->root->name.c_str(), y.size());
    } else if (trace) {
      std::fprintf(stderr, "built, not decodable: %s\n", built && built->root ? di::unsupported_part(*built->root)->c_str() : "?");
    }
  } catch (const di::TypeError& e) {
    if (trace) std::fprintf(stderr, "type error: %s\n", e.what());
  } catch (const di::DecodeError& e) {
    if (trace) std::fprintf(stderr, "decode error: %s\n", e.what());
  }
  return 0;
}
