// TypeObject → DynType, after OMG XTypes 1.3 §7.3.4 (TypeObject, TypeIdentifier).
#include "dockline/introspection/type_object.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <map>

namespace dockline::introspection {

namespace {

// Integer-like kinds of XTypes 1.3 not (yet) named in Cyclone 0.10's header.
constexpr std::uint8_t kTkInt8 = 0x0C, kTkUInt8 = 0x0D;

using Hash = std::array<std::uint8_t, 15>;  // kind + 14-byte equivalence hash

Hash hash_of(const DDS_XTypes_TypeIdentifier& id) {
  Hash h{};
  h[0] = id._d;
  std::memcpy(h.data() + 1, id._u.equivalence_hash, 14);
  return h;
}

Extensibility extensibility(std::uint16_t flags) {
  if (flags & DDS_XTypes_IS_MUTABLE) return Extensibility::Mutable;
  if (flags & DDS_XTypes_IS_APPENDABLE) return Extensibility::Appendable;
  return Extensibility::Final;
}

class Builder {
 public:
  Builder(TypeSet& ts, const TypeObjectLookup& lookup) : ts_(ts), lookup_(lookup) {}

  const DynType* from_id(const DDS_XTypes_TypeIdentifier& id, const std::string& where) {
    switch (id._d) {
      case DDS_XTypes_TK_BOOLEAN: return ts_.primitive(TypeKind::Boolean);
      case DDS_XTypes_TK_BYTE: return ts_.primitive(TypeKind::Byte);
      case kTkInt8: return ts_.primitive(TypeKind::Int8);
      case kTkUInt8: return ts_.primitive(TypeKind::UInt8);
      case DDS_XTypes_TK_INT16: return ts_.primitive(TypeKind::Int16);
      case DDS_XTypes_TK_UINT16: return ts_.primitive(TypeKind::UInt16);
      case DDS_XTypes_TK_INT32: return ts_.primitive(TypeKind::Int32);
      case DDS_XTypes_TK_UINT32: return ts_.primitive(TypeKind::UInt32);
      case DDS_XTypes_TK_INT64: return ts_.primitive(TypeKind::Int64);
      case DDS_XTypes_TK_UINT64: return ts_.primitive(TypeKind::UInt64);
      case DDS_XTypes_TK_FLOAT32: return ts_.primitive(TypeKind::Float32);
      case DDS_XTypes_TK_FLOAT64: return ts_.primitive(TypeKind::Float64);
      case DDS_XTypes_TK_FLOAT128: return ts_.primitive(TypeKind::Float128);
      case DDS_XTypes_TK_CHAR8: return ts_.primitive(TypeKind::Char8);
      case DDS_XTypes_TK_CHAR16: return ts_.primitive(TypeKind::Char16);
      case DDS_XTypes_TI_STRING8_SMALL: return ts_.string(id._u.string_sdefn.bound);
      case DDS_XTypes_TI_STRING8_LARGE: return ts_.string(id._u.string_ldefn.bound);
      case DDS_XTypes_TI_STRING16_SMALL:
      case DDS_XTypes_TI_STRING16_LARGE: {
        DynType* t = ts_.add(TypeKind::String16);
        t->bound = id._d == DDS_XTypes_TI_STRING16_SMALL ? id._u.string_sdefn.bound : id._u.string_ldefn.bound;
        return t;
      }
      case DDS_XTypes_TI_PLAIN_SEQUENCE_SMALL:
        return ts_.sequence(element(id._u.seq_sdefn.element_identifier, where), id._u.seq_sdefn.bound);
      case DDS_XTypes_TI_PLAIN_SEQUENCE_LARGE:
        return ts_.sequence(element(id._u.seq_ldefn.element_identifier, where), id._u.seq_ldefn.bound);
      case DDS_XTypes_TI_PLAIN_ARRAY_SMALL: {
        std::vector<std::uint32_t> dims;
        const auto& b = id._u.array_sdefn.array_bound_seq;
        for (std::uint32_t i = 0; i < b._length; ++i) dims.push_back(b._buffer[i]);
        return ts_.array(element(id._u.array_sdefn.element_identifier, where), std::move(dims));
      }
      case DDS_XTypes_TI_PLAIN_ARRAY_LARGE: {
        std::vector<std::uint32_t> dims;
        const auto& b = id._u.array_ldefn.array_bound_seq;
        for (std::uint32_t i = 0; i < b._length; ++i) dims.push_back(b._buffer[i]);
        return ts_.array(element(id._u.array_ldefn.element_identifier, where), std::move(dims));
      }
      case DDS_XTypes_TI_PLAIN_MAP_SMALL:
      case DDS_XTypes_TI_PLAIN_MAP_LARGE: return ts_.add(TypeKind::Map);  // reported by unsupported_part
      case DDS_XTypes_EK_COMPLETE: return hashed(id, where);
      case DDS_XTypes_EK_MINIMAL:
        throw TypeError(where + ": only a minimal type identifier is known (no member names); the writer must "
                        "announce complete type information");
      case DDS_XTypes_TI_STRONGLY_CONNECTED_COMPONENT:
        throw TypeError(where + ": strongly connected type components are not supported");
      default: {
        char buf[16];
        std::snprintf(buf, sizeof buf, "0x%02x", id._d);
        throw TypeError(where + ": unknown type identifier kind " + std::string(buf));
      }
    }
  }

 private:
  const DynType* element(const DDS_XTypes_TypeIdentifier* e, const std::string& where) {
    if (!e) throw TypeError(where + ": collection without an element type");
    return from_id(*e, where + "[]");
  }

  const DynType* hashed(const DDS_XTypes_TypeIdentifier& id, const std::string& where) {
    Hash h = hash_of(id);
    if (auto it = done_.find(h); it != done_.end()) return it->second;  // also ends recursion
    const DDS_XTypes_TypeObject* obj = lookup_(id);
    if (!obj) throw TypeError(where + ": the type object of " + describe_type_id(id) + " did not arrive");
    if (obj->_d != DDS_XTypes_EK_COMPLETE)
      throw TypeError(where + ": the type object of " + describe_type_id(id) + " is not a complete one");
    const DDS_XTypes_CompleteTypeObject& c = obj->_u.complete;
    switch (c._d) {
      case DDS_XTypes_TK_ALIAS: {
        // A typedef: the alias stands for its target (recursion through an alias cannot
        // happen without a struct in between, which breaks the cycle).
        const DynType* t = from_id(c._u.alias_type.body.common.related_type, where);
        done_[h] = t;
        return t;
      }
      case DDS_XTypes_TK_STRUCTURE: {
        const auto& s = c._u.struct_type;
        DynType* t = ts_.add(TypeKind::Struct, s.header.detail.type_name);
        done_[h] = t;
        t->extensibility = extensibility(s.struct_flags);
        if (s.header.base_type._d != DDS_XTypes_TK_NONE) t->base = from_id(s.header.base_type, t->name + " (base)");
        for (std::uint32_t i = 0; i < s.member_seq._length; ++i) {
          const auto& m = s.member_seq._buffer[i];
          DynMember dm;
          dm.name = m.detail.name;
          dm.id = m.common.member_id;
          dm.optional = (m.common.member_flags & DDS_XTypes_IS_OPTIONAL) != 0;
          dm.key = (m.common.member_flags & DDS_XTypes_IS_KEY) != 0;
          dm.must_understand = (m.common.member_flags & DDS_XTypes_IS_MUST_UNDERSTAND) != 0;
          dm.type = from_id(m.common.member_type_id, t->name + "." + dm.name);
          t->members.push_back(std::move(dm));
        }
        return t;
      }
      case DDS_XTypes_TK_UNION: {
        const auto& u = c._u.union_type;
        DynType* t = ts_.add(TypeKind::Union, u.header.detail.type_name);
        done_[h] = t;
        t->extensibility = extensibility(u.union_flags);
        t->discriminator = from_id(u.discriminator.common.type_id, t->name + "._d");
        for (std::uint32_t i = 0; i < u.member_seq._length; ++i) {
          const auto& m = u.member_seq._buffer[i];
          DynMember dm;
          dm.name = m.detail.name;
          dm.id = m.common.member_id;
          dm.is_default = (m.common.member_flags & DDS_XTypes_IS_DEFAULT) != 0;
          for (std::uint32_t k = 0; k < m.common.label_seq._length; ++k) dm.labels.push_back(m.common.label_seq._buffer[k]);
          dm.type = from_id(m.common.type_id, t->name + "." + dm.name);
          t->members.push_back(std::move(dm));
        }
        return t;
      }
      case DDS_XTypes_TK_ENUM: {
        const auto& e = c._u.enumerated_type;
        DynType* t = ts_.add(TypeKind::Enum, e.header.detail.type_name);
        done_[h] = t;
        t->bit_bound = e.header.common.bit_bound;
        for (std::uint32_t i = 0; i < e.literal_seq._length; ++i)
          t->literals.push_back({e.literal_seq._buffer[i].detail.name, e.literal_seq._buffer[i].common.value});
        return t;
      }
      case DDS_XTypes_TK_BITMASK: {
        const auto& b = c._u.bitmask_type;
        DynType* t = ts_.add(TypeKind::Bitmask, b.header.detail.type_name);
        done_[h] = t;
        t->bit_bound = b.header.common.bit_bound;
        for (std::uint32_t i = 0; i < b.flag_seq._length; ++i)
          t->literals.push_back({b.flag_seq._buffer[i].detail.name, b.flag_seq._buffer[i].common.position});
        return t;
      }
      case DDS_XTypes_TK_SEQUENCE: {
        const auto& s = c._u.sequence_type;
        const DynType* t = ts_.sequence(from_id(s.element.common.type, where + "[]"), s.header.common.bound);
        done_[h] = t;
        return t;
      }
      case DDS_XTypes_TK_ARRAY: {
        const auto& a = c._u.array_type;
        std::vector<std::uint32_t> dims;
        for (std::uint32_t i = 0; i < a.header.common.bound_seq._length; ++i) dims.push_back(a.header.common.bound_seq._buffer[i]);
        const DynType* t = ts_.array(from_id(a.element.common.type, where + "[]"), std::move(dims));
        done_[h] = t;
        return t;
      }
      case DDS_XTypes_TK_MAP: {
        const DynType* t = ts_.add(TypeKind::Map);
        done_[h] = t;
        return t;
      }
      case DDS_XTypes_TK_BITSET: {
        const DynType* t = ts_.add(TypeKind::Bitset, c._u.bitset_type.header.detail.type_name);
        done_[h] = t;
        return t;
      }
      default: {
        char buf[16];
        std::snprintf(buf, sizeof buf, "0x%02x", c._d);
        throw TypeError(where + ": unsupported type object kind " + std::string(buf));
      }
    }
  }

  TypeSet& ts_;
  const TypeObjectLookup& lookup_;
  std::map<Hash, const DynType*> done_;
};

}  // namespace

std::string describe_type_id(const DDS_XTypes_TypeIdentifier& id) {
  std::string s = id._d == DDS_XTypes_EK_COMPLETE ? "COMPLETE " : id._d == DDS_XTypes_EK_MINIMAL ? "MINIMAL " : "kind ";
  char buf[4];
  if (id._d == DDS_XTypes_EK_COMPLETE || id._d == DDS_XTypes_EK_MINIMAL) {
    for (std::uint8_t b : id._u.equivalence_hash) {
      std::snprintf(buf, sizeof buf, "%02x", b);
      s += buf;
    }
  } else {
    std::snprintf(buf, sizeof buf, "%u", id._d);
    s += buf;
  }
  return s;
}

std::shared_ptr<TypeSet> build_type(const DDS_XTypes_TypeIdentifier& root, const TypeObjectLookup& lookup) {
  auto ts = std::make_shared<TypeSet>();
  Builder b(*ts, lookup);
  ts->root = b.from_id(root, "type " + describe_type_id(root));
  return ts;
}

}  // namespace dockline::introspection
