// Lookup, JSON and YAML printing over the generated field tables (see reflect.hpp).
#include "dockline/reflect.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsrt/endian.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dockline::reflect {

namespace {

std::string_view short_name(const TypeInfo& t) {
  std::string_view n = t.dds_name;
  auto pos = n.rfind("::");
  return pos == std::string_view::npos ? n : n.substr(pos + 2);
}

template <typename T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

const dds_sequence_t& as_sequence(const unsigned char* p) {
  return *reinterpret_cast<const dds_sequence_t*>(p);
}

std::size_t sequence_length(const dds_sequence_t& s) {
  return s._buffer == nullptr ? 0 : s._length;
}

// Stride between the elements of a fixed array member.
std::size_t array_stride(const Field& f) {
  return f.is_sequence ? sizeof(dds_sequence_t) : element_size(f);
}

std::string_view string_at(const Field& f, const unsigned char* p) {
  if (f.kind == Kind::BoundedString) {
    const char* s = reinterpret_cast<const char*>(p);
    return {s, strnlen(s, f.bound + 1)};
  }
  const char* s = load<const char*>(p);
  return s == nullptr ? std::string_view{} : std::string_view{s};
}

// Length of the valid UTF-8 sequence at s[i], or 0 when the byte there does not start one;
// its code point goes to cp.
std::size_t utf8_decode(std::string_view s, std::size_t i, std::uint32_t& cp) {
  auto c = static_cast<unsigned char>(s[i]);
  std::size_t n;
  cp = c;
  if (c < 0x80) return 1;
  if ((c & 0xE0) == 0xC0) { n = 2; cp = c & 0x1F; }
  else if ((c & 0xF0) == 0xE0) { n = 3; cp = c & 0x0F; }
  else if ((c & 0xF8) == 0xF0) { n = 4; cp = c & 0x07; }
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    auto cc = static_cast<unsigned char>(s[i + k]);
    if ((cc & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (cc & 0x3F);
  }
  static constexpr std::uint32_t min_cp[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

// Code points that YAML does not allow raw or reads as line breaks (C1 controls with NEL,
// LINE/PARAGRAPH SEPARATOR, BOM, non-characters); JSON gets them escaped too, for JavaScript.
bool is_special_code_point(std::uint32_t cp) {
  return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 || cp == 0xFEFF ||
         cp == 0xFFFE || cp == 0xFFFF;
}

void append_hex_escape(std::string& out, const char* prefix, unsigned v, int digits) {
  static constexpr char hex[] = "0123456789abcdef";
  out += prefix;
  for (int d = digits - 1; d >= 0; --d) out += hex[(v >> (4 * d)) & 0xF];
}

// Escapes shared by JSON strings and YAML double-quoted scalars; bytes that are not valid
// UTF-8 become \u00XX (JSON) or \xXX (YAML).
void append_quoted(std::string& out, std::string_view s, bool yaml) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    auto c = static_cast<unsigned char>(s[i]);
    std::uint32_t cp;
    std::size_t n = utf8_decode(s, i, cp);
    if (n == 0) {
      if (yaml) append_hex_escape(out, "\\x", c, 2);
      else append_hex_escape(out, "\\u", c, 4);
      ++i;
      continue;
    }
    if (n > 1 && is_special_code_point(cp)) {
      append_hex_escape(out, "\\u", cp, 4);
      i += n;
      continue;
    }
    if (n > 1) {
      out.append(s.substr(i, n));
      i += n;
      continue;
    }
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20 || (yaml && c == 0x7F)) append_hex_escape(out, "\\u", c, 4);
        else out += static_cast<char>(c);
    }
    ++i;
  }
  out += '"';
}

bool is_plain_yaml(std::string_view s) {
  if (s.empty() || s.front() == ' ' || s.back() == ' ') return false;
  // Leading characters that YAML reads as indicators, numbers or special values.
  if (std::string_view("-?:,[]{}#&*!|>'\"%@`.+0123456789~").find(s.front()) != std::string_view::npos)
    return false;
  for (char ch : s) {
    auto c = static_cast<unsigned char>(ch);
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              std::string_view("_./-+() ").find(ch) != std::string_view::npos;
    if (!ok) return false;
  }
  std::string lower;
  for (char ch : s) lower += static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
  for (std::string_view w : {"true", "false", "yes", "no", "on", "off", "null", "y", "n"})
    if (lower == w) return false;
  return true;
}

bool needs_double_quotes(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp;
    std::size_t n = utf8_decode(s, i, cp);
    if (n == 0 || is_special_code_point(cp)) return true;
    i += n;
  }
  return false;
}

void append_yaml_string(std::string& out, std::string_view s) {
  if (is_plain_yaml(s)) {
    out.append(s);
  } else if (needs_double_quotes(s)) {
    append_quoted(out, s, true);
  } else {
    out += '\'';
    for (char ch : s) {
      if (ch == '\'') out += '\'';
      out += ch;
    }
    out += '\'';
  }
}

template <typename F>
void append_float(std::string& out, F v, bool yaml) {
  if (std::isnan(v)) {
    out += yaml ? ".nan" : "null";
    return;
  }
  if (std::isinf(v)) {
    out += yaml ? (v > 0 ? ".inf" : "-.inf") : "null";
    return;
  }
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  std::string_view text(buf, static_cast<std::size_t>(res.ptr - buf));
  out.append(text);
  if (text.find_first_of(".e") == std::string_view::npos) out += ".0";
}

template <typename I>
void append_int(std::string& out, I v) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

// A scalar element (not a struct) at p.
void append_scalar(std::string& out, const Field& f, const unsigned char* p, bool yaml) {
  switch (f.kind) {
    case Kind::Bool: out += load<bool>(p) ? "true" : "false"; break;
    case Kind::Char: {
      char c = load<char>(p);
      std::string_view s(&c, 1);
      if (yaml) append_yaml_string(out, s);
      else append_quoted(out, s, false);
      break;
    }
    case Kind::Octet:
    case Kind::UInt8: append_int(out, load<std::uint8_t>(p)); break;
    case Kind::Int8: append_int(out, load<std::int8_t>(p)); break;
    case Kind::Int16: append_int(out, load<std::int16_t>(p)); break;
    case Kind::UInt16: append_int(out, load<std::uint16_t>(p)); break;
    case Kind::Int32: append_int(out, load<std::int32_t>(p)); break;
    case Kind::UInt32: append_int(out, load<std::uint32_t>(p)); break;
    case Kind::Int64: append_int(out, load<std::int64_t>(p)); break;
    case Kind::UInt64: append_int(out, load<std::uint64_t>(p)); break;
    case Kind::Float: append_float(out, load<float>(p), yaml); break;
    case Kind::Double: append_float(out, load<double>(p), yaml); break;
    case Kind::String:
    case Kind::BoundedString:
      if (yaml) append_yaml_string(out, string_at(f, p));
      else append_quoted(out, string_at(f, p), false);
      break;
    case Kind::Struct: break;  // handled by the callers
  }
}

// ---------------------------------------------------------------- JSON

void json_struct(std::string& out, const TypeInfo& t, const unsigned char* base);

void json_element(std::string& out, const Field& f, const unsigned char* p) {
  if (f.kind == Kind::Struct) json_struct(out, *f.struct_type, p);
  else append_scalar(out, f, p, false);
}

// One element of the member: a sequence or a single element.
void json_item(std::string& out, const Field& f, const unsigned char* p) {
  if (!f.is_sequence) {
    json_element(out, f, p);
    return;
  }
  const auto& seq = as_sequence(p);
  const auto* buf = static_cast<const unsigned char*>(static_cast<const void*>(seq._buffer));
  const std::size_t n = sequence_length(seq), size = element_size(f);
  out += '[';
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out += ',';
    json_element(out, f, buf + i * size);
  }
  out += ']';
}

void json_struct(std::string& out, const TypeInfo& t, const unsigned char* base) {
  out += '{';
  bool first = true;
  for (const Field& f : t.fields) {
    if (!first) out += ',';
    first = false;
    append_quoted(out, f.name, false);
    out += ':';
    const unsigned char* p = base + f.offset;
    if (f.array_len == 0) {
      json_item(out, f, p);
      continue;
    }
    const std::size_t stride = array_stride(f);
    out += '[';
    for (std::size_t i = 0; i < f.array_len; ++i) {
      if (i) out += ',';
      json_item(out, f, p + i * stride);
    }
    out += ']';
  }
  out += '}';
}

// ---------------------------------------------------------------- YAML

void yaml_struct(std::string& out, const TypeInfo& t, const unsigned char* base, const std::string& first_prefix,
                 const std::string& indent, std::size_t max_seq);

// A sequence inside a list: flow style on one line.
void yaml_flow_sequence(std::string& out, const Field& f, const unsigned char* p, std::size_t max_seq) {
  const auto& seq = as_sequence(p);
  const auto* buf = static_cast<const unsigned char*>(static_cast<const void*>(seq._buffer));
  const std::size_t n = sequence_length(seq), size = element_size(f);
  if (max_seq != 0 && n > max_seq) {
    out += "'[" + std::to_string(n) + " elements]'";
    return;
  }
  if (f.kind == Kind::Struct) {  // rare: an array of sequences of structs; JSON is valid YAML flow
    std::string json;
    json += '[';
    for (std::size_t i = 0; i < n; ++i) {
      if (i) json += ',';
      json_struct(json, *f.struct_type, buf + i * size);
    }
    json += ']';
    out += json;
    return;
  }
  out += '[';
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out += ", ";
    append_scalar(out, f, buf + i * size, true);
  }
  out += ']';
}

// Writes the value of a list of n elements after "key:" (block style, `- item` lines at
// `indent`, as ros2 topic echo does).
template <typename ElementAt>
void yaml_list(std::string& out, const Field& f, std::size_t n, ElementAt element_at, bool items_are_sequences,
               const std::string& indent, std::size_t max_seq) {
  if (n == 0) {
    out += " []\n";
    return;
  }
  out += '\n';
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* p = element_at(i);
    if (items_are_sequences) {
      out += indent + "- ";
      yaml_flow_sequence(out, f, p, max_seq);
      out += '\n';
    } else if (f.kind == Kind::Struct) {
      yaml_struct(out, *f.struct_type, p, indent + "- ", indent + "  ", max_seq);
    } else {
      out += indent + "- ";
      append_scalar(out, f, p, true);
      out += '\n';
    }
  }
}

void yaml_struct(std::string& out, const TypeInfo& t, const unsigned char* base, const std::string& first_prefix,
                 const std::string& indent, std::size_t max_seq) {
  bool first = true;
  for (const Field& f : t.fields) {
    out += first ? first_prefix : indent;
    first = false;
    out += f.name;
    out += ':';
    const unsigned char* p = base + f.offset;
    if (f.array_len != 0) {
      const std::size_t stride = array_stride(f);
      yaml_list(out, f, f.array_len, [&](std::size_t i) { return p + i * stride; }, f.is_sequence, indent, max_seq);
    } else if (f.is_sequence) {
      const auto& seq = as_sequence(p);
      const auto* buf = static_cast<const unsigned char*>(static_cast<const void*>(seq._buffer));
      const std::size_t n = sequence_length(seq), size = element_size(f);
      if (max_seq != 0 && n > max_seq) {
        out += " '[" + std::to_string(n) + " elements]'\n";
      } else {
        yaml_list(out, f, n, [&](std::size_t i) { return buf + i * size; }, false, indent, max_seq);
      }
    } else if (f.kind == Kind::Struct) {
      out += '\n';
      yaml_struct(out, *f.struct_type, p, indent + "  ", indent + "  ", max_seq);
    } else {
      out += ' ';
      append_scalar(out, f, p, true);
      out += '\n';
    }
  }
}

}  // namespace

void write_yaml_string(std::string& out, std::string_view s) { append_yaml_string(out, s); }
void write_json_string(std::string& out, std::string_view s) { append_quoted(out, s, false); }
void write_float(std::string& out, double v, bool yaml) { append_float(out, v, yaml); }
void write_float(std::string& out, float v, bool yaml) { append_float(out, v, yaml); }

std::size_t element_size(const Field& f) {
  switch (f.kind) {
    case Kind::Bool: return sizeof(bool);
    case Kind::Char: return sizeof(char);
    case Kind::Octet:
    case Kind::Int8:
    case Kind::UInt8: return 1;
    case Kind::Int16:
    case Kind::UInt16: return 2;
    case Kind::Int32:
    case Kind::UInt32:
    case Kind::Float: return 4;
    case Kind::Int64:
    case Kind::UInt64:
    case Kind::Double: return 8;
    case Kind::String: return sizeof(char*);
    case Kind::BoundedString: return f.bound + 1;
    case Kind::Struct: return f.struct_type->size;
  }
  return 0;
}

const TypeInfo* find_type(std::string_view name) {
  if (name.starts_with("::")) name.remove_prefix(2);
  if (name.empty()) return nullptr;
  for (const TypeInfo* t : all_types())
    if (name == t->dds_name || name == t->ros_name || name == t->c_name) return t;
  for (const TypeInfo* t : all_types()) {
    std::string_view s = short_name(*t);  // "Header_"
    if (name == s || (s.ends_with('_') && name == s.substr(0, s.size() - 1))) return t;
  }
  return nullptr;
}

std::string to_json(const TypeInfo& t, const void* sample) {
  std::string out;
  json_struct(out, t, static_cast<const unsigned char*>(sample));
  return out;
}

std::string to_yaml(const TypeInfo& t, const void* sample, std::size_t max_seq) {
  std::string out;
  yaml_struct(out, t, static_cast<const unsigned char*>(sample), "", "", max_seq);
  return out;
}

bool normalize_cdr(const dds_topic_descriptor_t& desc, std::vector<char>& bytes, bool bswap, uint32_t xcdr_version) {
  if (bytes.size() > UINT32_MAX / 2 - 16) return false;
  const auto size = static_cast<uint32_t>(bytes.size());
  bytes.resize(2 * static_cast<std::size_t>(size) + 8, 0);  // room for Cyclone 0.10.2's overrun (see reflect.hpp)
  uint32_t off = 0;
  const bool ok = dds_stream_normalize_data(bytes.data(), &off, size, bswap, xcdr_version, desc.m_ops) != nullptr;
  bytes.resize(size);
  return ok && off <= size;
}

std::shared_ptr<void> make_sample(const TypeInfo& t) {
  void* raw = std::calloc(1, t.size);
  if (!raw) throw std::bad_alloc();
  const dds_topic_descriptor_t* desc = t.desc;
  return std::shared_ptr<void>(raw, [desc](void* p) {
    dds_stream_free_sample(p, desc->m_ops);
    std::free(p);
  });
}

std::shared_ptr<void> deserialize(const TypeInfo& t, std::span<const uint8_t> data) {
  if (data.size() < 4) throw std::runtime_error("shorter than its 4-byte encapsulation header");
  // Encapsulation: 00 00 / 00 01 plain CDR (XCDR1) big / little endian, 00 06 / 00 07 CDR2.
  if (data[0] != 0 || (data[1] != 0 && data[1] != 1 && data[1] != 6 && data[1] != 7))
    throw std::runtime_error("encapsulation " + std::to_string(data[0]) + " " + std::to_string(data[1]) +
                             " is not plain CDR or CDR2 (a final type)");
  const bool little = (data[1] & 1) != 0;
  const uint32_t xcdr = data[1] >= 6 ? 2 : 1;
  const std::size_t pad = data[3] & 3u;  // the options' padding count: bytes at the end that are not data
  if (data.size() < 4 + pad) throw std::runtime_error("padding longer than the payload");
  std::vector<char> bytes(data.begin() + 4, data.end() - static_cast<std::ptrdiff_t>(pad));
  const bool swap = little != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  if (!normalize_cdr(*t.desc, bytes, swap, xcdr))
    throw std::runtime_error(std::string("malformed ") + (xcdr == 2 ? "CDR2" : "CDR") + " for " + t.dds_name);
  auto sample = make_sample(t);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(bytes.size()), bytes.data(), xcdr);
  dds_stream_read(&is, static_cast<char*>(sample.get()), t.desc->m_ops);
  dds_istream_fini(&is);
  return sample;
}

}  // namespace dockline::reflect
