#include "dockline/introspection/dynamic_type.hpp"

#include <set>

namespace dockline::introspection {

const char* kind_name(TypeKind k) {
  switch (k) {
    case TypeKind::Boolean: return "boolean";
    case TypeKind::Byte: return "octet";
    case TypeKind::Int8: return "int8";
    case TypeKind::UInt8: return "uint8";
    case TypeKind::Int16: return "short";
    case TypeKind::UInt16: return "unsigned short";
    case TypeKind::Int32: return "long";
    case TypeKind::UInt32: return "unsigned long";
    case TypeKind::Int64: return "long long";
    case TypeKind::UInt64: return "unsigned long long";
    case TypeKind::Float32: return "float";
    case TypeKind::Float64: return "double";
    case TypeKind::Float128: return "long double";
    case TypeKind::Char8: return "char";
    case TypeKind::Char16: return "wchar";
    case TypeKind::String8: return "string";
    case TypeKind::String16: return "wstring";
    case TypeKind::Enum: return "enum";
    case TypeKind::Bitmask: return "bitmask";
    case TypeKind::Struct: return "struct";
    case TypeKind::Union: return "union";
    case TypeKind::Sequence: return "sequence";
    case TypeKind::Array: return "array";
    case TypeKind::Map: return "map";
    case TypeKind::Bitset: return "bitset";
  }
  return "?";
}

bool is_primitive(TypeKind k) {
  switch (k) {
    case TypeKind::Boolean: case TypeKind::Byte: case TypeKind::Int8: case TypeKind::UInt8:
    case TypeKind::Int16: case TypeKind::UInt16: case TypeKind::Int32: case TypeKind::UInt32:
    case TypeKind::Int64: case TypeKind::UInt64: case TypeKind::Float32: case TypeKind::Float64:
    case TypeKind::Float128: case TypeKind::Char8: case TypeKind::Char16:
      return true;
    default:
      return false;
  }
}

DynType* TypeSet::add(TypeKind kind, std::string name) {
  DynType& t = types_.emplace_back();
  t.kind = kind;
  t.name = std::move(name);
  return &t;
}

const DynType* TypeSet::primitive(TypeKind kind) {
  for (const DynType& t : types_)
    if (t.kind == kind && t.name.empty() && is_primitive(kind)) return &t;
  return add(kind);
}

const DynType* TypeSet::string(std::uint32_t bound) {
  DynType* t = add(TypeKind::String8);
  t->bound = bound;
  return t;
}

const DynType* TypeSet::sequence(const DynType* element, std::uint32_t bound) {
  DynType* t = add(TypeKind::Sequence);
  t->element = element;
  t->bound = bound;
  return t;
}

const DynType* TypeSet::array(const DynType* element, std::vector<std::uint32_t> dims) {
  DynType* t = add(TypeKind::Array);
  t->element = element;
  t->dims = std::move(dims);
  return t;
}

namespace {

std::optional<std::string> check(const DynType& t, const std::string& path, std::set<const DynType*>& seen) {
  auto fail = [&](const std::string& what) -> std::optional<std::string> { return path + ": " + what; };
  switch (t.kind) {
    case TypeKind::Float128: return fail("long double (float128) is not supported");
    case TypeKind::Char16: return fail("wchar is not supported");
    case TypeKind::String16: return fail("wstring is not supported");
    case TypeKind::Map: return fail("map types are not supported");
    case TypeKind::Bitset: return fail("bitset types are not supported");
    case TypeKind::Sequence:
    case TypeKind::Array:
      if (!t.element) return fail("collection without an element type");
      return check(*t.element, path + "[]", seen);
    case TypeKind::Union:
      if (t.extensibility == Extensibility::Mutable)
        return fail("mutable union " + t.name + " is not supported");
      if (!t.discriminator) return fail("union without a discriminator");
      [[fallthrough]];
    case TypeKind::Struct: {
      if (!seen.insert(&t).second) return std::nullopt;  // recursive types: checked once
      if (t.base)
        if (auto e = check(*t.base, path, seen)) return e;
      for (const DynMember& m : t.members) {
        if (!m.type) return fail("member " + m.name + " has no type");
        if (auto e = check(*m.type, path + "." + m.name, seen)) return e;
      }
      return std::nullopt;
    }
    default:
      return std::nullopt;
  }
}

}  // namespace

std::optional<std::string> unsupported_part(const DynType& t) {
  std::set<const DynType*> seen;
  return check(t, t.name.empty() ? kind_name(t.kind) : t.name, seen);
}

}  // namespace dockline::introspection
