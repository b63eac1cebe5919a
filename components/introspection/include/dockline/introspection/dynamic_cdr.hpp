#pragma once
// Decoding serialized DDS samples (XCDR1 and XCDR2, either byte order) by a run-time type
// description, and printing the result as YAML or JSON in the style of dockline's
// compiled reflection (dockline/reflect.hpp).
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dockline/introspection/dynamic_type.hpp"

namespace dockline::introspection {

// Data that does not match its type (truncated, bad lengths, unknown encoding): the
// message names the member path and the byte offset.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A decoded value: a tree of scalars, lists and structures.
struct Value {
  enum class Kind : std::uint8_t { Null, Bool, Int, UInt, Float32, Float64, String, Enum, List, Struct };
  Kind kind = Kind::Null;
  bool b = false;
  std::int64_t i = 0;
  std::uint64_t u = 0;
  double f = 0;                          // Float32 values are stored exactly as doubles
  std::string s;                         // String, Enum (literal name, or the number when unknown)
  bool is_sequence = false;              // List: a sequence (elided when long), else an array
  std::vector<Value> items;              // List
  // Struct (unions too: "_d" and the case): name and value, pair-like. Not a std::pair:
  // std::pair<std::string, Value> needs Value complete where this member is declared
  // (clang with libstdc++ refuses it; gcc instantiates later and accepts it).
  struct Field;
  std::vector<Field> fields;

  const Value* field(const std::string& name) const;  // nullptr if absent
};

struct Value::Field {
  Field(std::string name, Value value) : first(std::move(name)), second(std::move(value)) {}
  std::string first;  // member name
  Value second;
};

// Decodes one sample: `data` starts with the 4-byte encapsulation header (CDR_LE/BE,
// PL_CDR, CDR2, D_CDR2, PL_CDR2). Throws DecodeError or TypeError.
Value decode(const DynType& type, std::span<const std::uint8_t> data);

// One line of JSON (NaN and infinities as null).
std::string to_json(const Value& v);
// Multi-line YAML like `ros2 topic echo`; sequences longer than max_seq (0 = no limit) are
// elided as '[N elements]'. Each line ends with '\n'.
std::string to_yaml(const Value& v, std::size_t max_seq = 16);

}  // namespace dockline::introspection
