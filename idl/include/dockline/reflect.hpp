#pragma once
// Run-time reflection over the idlc-generated C types of dockline_msgs: field tables with
// offsets and units, the IDL schema of each type (for MCAP "omgidl" channels and the
// CLI), and JSON / YAML printers. The tables are generated from the .idl files by
// idl/gen_reflection.py; the printers walk them (reflect_print.cpp).
#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dockline::reflect {

enum class Kind { Bool, Char, Octet, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float, Double, String, BoundedString, Struct };

struct TypeInfo;

// One member of an idlc C struct. A member is a single element, a fixed array of
// array_len elements, a sequence of elements, or a fixed array of sequences.
struct Field {
  const char* name;
  Kind kind;                    // kind of one element
  std::size_t offset;           // offsetof in the idlc C struct
  std::size_t array_len;        // 0: not a fixed array; else element count (multi-dimensional arrays flattened)
  bool is_sequence;             // dds_sequence_* of elements of `kind`
  std::size_t bound;            // string<N>: N, else 0
  const TypeInfo* struct_type;  // for Kind::Struct elements
  const char* unit;             // from the [..] comment, "" if none
  const char* doc;              // rest of the comment
};

// An IDL constant; value is the IDL literal (integers in decimal, strings quoted).
struct Constant { const char* name; const char* type; const char* value; };

struct TypeInfo {
  const char* dds_name;         // "dockline_msgs::msg::dds_::Header_"
  const char* ros_name;         // "dockline_msgs/msg/Header"  (ROS 2 style, trailing '_' dropped)
  const char* c_name;           // "dockline_msgs_msg_dds__Header_"
  std::size_t size;             // sizeof
  const dds_topic_descriptor_t* desc;
  std::span<const Field> fields;
  std::span<const Constant> constants;  // constants whose name starts with "<Struct>_" e.g. Heartbeat__STATE_ACTIVE for Heartbeat_
  const char* idl_schema;       // self-contained IDL text defining this type and everything it depends on (no #include), modules included; usable as an MCAP `omgidl` schema
};

// All types of dockline_msgs, in definition order (a type comes after those it uses).
std::span<const TypeInfo* const> all_types();

// Accepts dds_name, ros_name, c_name or short name ("Header" / "Header_"); nullptr if unknown.
const TypeInfo* find_type(std::string_view name);

// Size of one element of f in memory (a sequence's or array's element; bounded strings N+1).
std::size_t element_size(const Field& f);

// One line of JSON. NaN and infinities print as null, strings are escaped (invalid UTF-8
// bytes as \u00XX), doubles and floats with the shortest text that reads back exactly.
std::string to_json(const TypeInfo& t, const void* sample);

// Multi-line YAML in the style of `ros2 topic echo`; sequences longer than max_seq are
// elided as '[N elements]' (0 = no limit). Each line ends with '\n'.
std::string to_yaml(const TypeInfo& t, const void* sample, std::size_t max_seq = 16);

// Validates one serialized sample (the bytes after its 4-byte encapsulation header, as
// XCDR1 or XCDR2) for the type `desc` and swaps it to native byte order in place, as a
// DDS reader does before it reads a sample: Cyclone's dds_stream_normalize_data, with the
// check that Cyclone 0.10.2 misses. For XCDR2 it checks an 8-byte member (int64, uint64,
// double) against 4 remaining bytes and an array of N of them against 4N, so it accepts
// a sample up to 4N bytes short of its end and reads (and, swapping, writes) past it
// (the `reflect` fuzz target found this, with valgrind). Here the bytes are normalised in
// a buffer grown by size + 8 zero bytes (the overrun is at most 4N <= size), and a sample
// whose normalised end lies past its size is refused. False: malformed, `bytes` unchanged
// in length (its content may be partly swapped).
bool normalize_cdr(const dds_topic_descriptor_t& desc, std::vector<char>& bytes, bool bswap, uint32_t xcdr_version);

// A zeroed sample of `t` (the C struct), freed with its sequences and strings, as Cyclone
// frees a sample it read, when the last pointer goes.
std::shared_ptr<void> make_sample(const TypeInfo& t);

// One serialized sample as recorded or received (its 4-byte encapsulation header first:
// CDR or CDR2, either byte order) turned into the C struct of `t`, validated through
// normalize_cdr. The sample is freed (with its sequences and strings) with the pointer.
// Throws std::runtime_error saying what is wrong with the bytes.
std::shared_ptr<void> deserialize(const TypeInfo& t, std::span<const uint8_t> data);

// The text rules every printer shares (this reflection, and the discovered types of
// components/introspection): a YAML scalar (plain, single- or double-quoted as needed), a
// JSON string, and floats as the shortest text that reads back exactly (.nan/.inf in YAML,
// null in JSON).
void write_yaml_string(std::string& out, std::string_view s);
void write_json_string(std::string& out, std::string_view s);
void write_float(std::string& out, double v, bool yaml);
void write_float(std::string& out, float v, bool yaml);

}  // namespace dockline::reflect
