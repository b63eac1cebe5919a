#pragma once
// A type description built at run time (from XTypes TypeObjects or by hand in tests):
// enough to walk CDR data of a type this program was not compiled with.
// No DDS headers: the decoder and its tests need none.
#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dockline::introspection {

// A type description that cannot be built or used; the message names the type and member.
class TypeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TypeKind : std::uint8_t {
  Boolean, Byte, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64,
  Float32, Float64, Float128, Char8, Char16,
  String8, String16,
  Enum, Bitmask,
  Struct, Union,
  Sequence, Array, Map, Bitset,
};

enum class Extensibility : std::uint8_t { Final, Appendable, Mutable };

const char* kind_name(TypeKind k);
// Booleans, bytes, integers, floats and characters: the element types whose collections
// XCDR2 writes without a DHEADER.
bool is_primitive(TypeKind k);

struct DynType;

struct DynMember {
  std::string name;
  std::uint32_t id = 0;               // member id (mutable types put it on the wire)
  const DynType* type = nullptr;
  bool optional = false;
  bool key = false;
  bool must_understand = false;
  // Unions only: the case labels, and whether this is the default case.
  std::vector<std::int64_t> labels;
  bool is_default = false;
};

struct EnumLiteral {
  std::string name;
  std::int64_t value = 0;             // enum: the value; bitmask: the bit position
};

struct DynType {
  TypeKind kind = TypeKind::Int32;
  std::string name;                   // fully qualified for named types ("a::b::C"); empty otherwise
  Extensibility extensibility = Extensibility::Final;
  // Struct: its members (after those of `base`); union: its cases.
  const DynType* base = nullptr;
  std::vector<DynMember> members;
  const DynType* discriminator = nullptr;
  // Sequence, array, map: element (and map key) type; sequence/string/map bound (0 = none);
  // array dimensions, outermost first.
  const DynType* element = nullptr;
  const DynType* key_type = nullptr;
  std::uint32_t bound = 0;
  std::vector<std::uint32_t> dims;
  // Enum and bitmask.
  std::vector<EnumLiteral> literals;
  std::uint16_t bit_bound = 32;
};

// Owns a family of types that refer to each other (possibly recursively) by pointer.
class TypeSet {
 public:
  TypeSet() = default;
  TypeSet(const TypeSet&) = delete;
  TypeSet& operator=(const TypeSet&) = delete;

  DynType* add(TypeKind kind, std::string name = {});
  // One shared description per primitive kind.
  const DynType* primitive(TypeKind kind);
  const DynType* string(std::uint32_t bound = 0);
  const DynType* sequence(const DynType* element, std::uint32_t bound = 0);
  const DynType* array(const DynType* element, std::vector<std::uint32_t> dims);

  const DynType* root = nullptr;

 private:
  std::deque<DynType> types_;  // deque: pointers stay valid as it grows
};

// Why `t` cannot be decoded, naming the type and the member path ("foreign::A.b.c: map
// types are not supported"), or nullopt when every part of it is supported.
std::optional<std::string> unsupported_part(const DynType& t);

}  // namespace dockline::introspection
