// YAML and JSON text of decoded values, following the rules of dockline's compiled
// reflection printers (idl/reflect_print.cpp) so that both echo paths print alike:
// shortest round-trip floats with ".0", ros2-style block lists, long sequences elided.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "dockline/introspection/dynamic_cdr.hpp"

namespace dockline::introspection {

namespace {

// Length of the valid UTF-8 sequence at s[i] (0 if none starts there); its code point to cp.
std::size_t utf8_at(std::string_view s, std::size_t i, std::uint32_t& cp) {
  auto c = static_cast<unsigned char>(s[i]);
  cp = c;
  if (c < 0x80) return 1;
  std::size_t n;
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
  static constexpr std::uint32_t lowest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < lowest[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;  // overlong or invalid
  return n;
}

// Control characters, line separators, BOM and non-characters: escaped in both formats.
bool must_escape(std::uint32_t cp) {
  return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 || cp == 0xFEFF ||
         cp == 0xFFFE || cp == 0xFFFF;
}

void hex(std::string& out, const char* prefix, unsigned v, int digits) {
  static constexpr char d[] = "0123456789abcdef";
  out += prefix;
  for (int k = digits - 1; k >= 0; --k) out += d[(v >> (4 * k)) & 0xF];
}

void quoted(std::string& out, std::string_view s, bool yaml) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp;
    std::size_t n = utf8_at(s, i, cp);
    if (n == 0) {  // not UTF-8: keep the byte visible
      hex(out, yaml ? "\\x" : "\\u", static_cast<unsigned char>(s[i]), yaml ? 2 : 4);
      ++i;
      continue;
    }
    if (n > 1) {
      if (must_escape(cp)) hex(out, "\\u", cp, 4);
      else out.append(s.substr(i, n));
      i += n;
      continue;
    }
    char c = s[i++];
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || (yaml && c == 0x7F)) hex(out, "\\u", static_cast<unsigned char>(c), 4);
        else out += c;
    }
  }
  out += '"';
}

// A string YAML reads back as the same string without quotes.
bool plain_yaml(std::string_view s) {
  if (s.empty() || s.front() == ' ' || s.back() == ' ') return false;
  if (std::string_view("-?:,[]{}#&*!|>'\"%@`.+0123456789~").find(s.front()) != std::string_view::npos) return false;
  std::string lower;
  for (char c : s) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              std::string_view("_./-+() ").find(c) != std::string_view::npos;
    if (!ok) return false;
    lower += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  for (std::string_view w : {"true", "false", "yes", "no", "on", "off", "null", "y", "n"})
    if (lower == w) return false;
  return true;
}

void yaml_string(std::string& out, std::string_view s) {
  if (plain_yaml(s)) {
    out.append(s);
    return;
  }
  bool dq = false;
  for (std::size_t i = 0; i < s.size() && !dq;) {
    std::uint32_t cp;
    std::size_t n = utf8_at(s, i, cp);
    dq = n == 0 || must_escape(cp);
    i += n ? n : 1;
  }
  if (dq) {
    quoted(out, s, true);
    return;
  }
  out += '\'';
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c;
  }
  out += '\'';
}

template <typename F>
void floating(std::string& out, F v, bool yaml) {
  if (std::isnan(v)) {
    out += yaml ? ".nan" : "null";
    return;
  }
  if (std::isinf(v)) {
    out += yaml ? (v > 0 ? ".inf" : "-.inf") : "null";
    return;
  }
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  std::string_view t(buf, static_cast<std::size_t>(r.ptr - buf));
  out.append(t);
  if (t.find_first_of(".e") == std::string_view::npos) out += ".0";
}

template <typename I>
void integer(std::string& out, I v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void scalar(std::string& out, const Value& v, bool yaml) {
  switch (v.kind) {
    case Value::Kind::Null: out += "null"; break;
    case Value::Kind::Bool: out += v.b ? "true" : "false"; break;
    case Value::Kind::Int: integer(out, v.i); break;
    case Value::Kind::UInt: integer(out, v.u); break;
    case Value::Kind::Float32: floating(out, static_cast<float>(v.f), yaml); break;
    case Value::Kind::Float64: floating(out, v.f, yaml); break;
    case Value::Kind::String:
    case Value::Kind::Enum:
      if (yaml) yaml_string(out, v.s);
      else quoted(out, v.s, false);
      break;
    case Value::Kind::List:
    case Value::Kind::Struct: break;  // the callers handle these
  }
}

void json(std::string& out, const Value& v) {
  if (v.kind == Value::Kind::List) {
    out += '[';
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      if (i) out += ',';
      json(out, v.items[i]);
    }
    out += ']';
  } else if (v.kind == Value::Kind::Struct) {
    out += '{';
    for (std::size_t i = 0; i < v.fields.size(); ++i) {
      if (i) out += ',';
      quoted(out, v.fields[i].first, false);
      out += ':';
      json(out, v.fields[i].second);
    }
    out += '}';
  } else {
    scalar(out, v, false);
  }
}

bool elided(const Value& v, std::size_t max_seq) { return v.is_sequence && max_seq != 0 && v.items.size() > max_seq; }

void yaml_struct(std::string& out, const Value& v, const std::string& first_prefix, const std::string& indent,
                 std::size_t max_seq);

// A list inside a list: flow style on one line (structs inside it as JSON, which YAML reads).
void yaml_flow(std::string& out, const Value& v, std::size_t max_seq) {
  if (elided(v, max_seq)) {
    out += "'[" + std::to_string(v.items.size()) + " elements]'";
    return;
  }
  out += '[';
  for (std::size_t i = 0; i < v.items.size(); ++i) {
    if (i) out += ", ";
    const Value& e = v.items[i];
    if (e.kind == Value::Kind::List) yaml_flow(out, e, max_seq);
    else if (e.kind == Value::Kind::Struct) json(out, e);
    else scalar(out, e, true);
  }
  out += ']';
}

// The value of a list after "key:": `- item` lines at `indent`, as ros2 topic echo does.
void yaml_list(std::string& out, const Value& v, const std::string& indent, std::size_t max_seq) {
  if (elided(v, max_seq)) {
    out += " '[" + std::to_string(v.items.size()) + " elements]'\n";
    return;
  }
  if (v.items.empty()) {
    out += " []\n";
    return;
  }
  out += '\n';
  for (const Value& e : v.items) {
    if (e.kind == Value::Kind::List) {
      out += indent + "- ";
      yaml_flow(out, e, max_seq);
      out += '\n';
    } else if (e.kind == Value::Kind::Struct) {
      yaml_struct(out, e, indent + "- ", indent + "  ", max_seq);
    } else {
      out += indent + "- ";
      scalar(out, e, true);
      out += '\n';
    }
  }
}

void yaml_struct(std::string& out, const Value& v, const std::string& first_prefix, const std::string& indent,
                 std::size_t max_seq) {
  bool first = true;
  for (const auto& [name, f] : v.fields) {
    out += first ? first_prefix : indent;
    first = false;
    out += name;
    out += ':';
    if (f.kind == Value::Kind::List) {
      yaml_list(out, f, indent, max_seq);
    } else if (f.kind == Value::Kind::Struct) {
      out += '\n';
      yaml_struct(out, f, indent + "  ", indent + "  ", max_seq);
    } else {
      out += ' ';
      scalar(out, f, true);
      out += '\n';
    }
  }
}

}  // namespace

std::string to_json(const Value& v) {
  std::string out;
  json(out, v);
  return out;
}

std::string to_yaml(const Value& v, std::size_t max_seq) {
  std::string out;
  if (v.kind == Value::Kind::Struct) {
    yaml_struct(out, v, "", "", max_seq);
  } else if (v.kind == Value::Kind::List) {
    yaml_flow(out, v, max_seq);
    out += '\n';
  } else {
    scalar(out, v, true);
    out += '\n';
  }
  return out;
}

}  // namespace dockline::introspection
