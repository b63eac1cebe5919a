// YAML and JSON text of decoded values, following the rules of dockline's compiled
// reflection printers (idl/reflect_print.cpp) so that both echo paths print alike:
// shortest round-trip floats with ".0", ros2-style block lists, long sequences elided.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/reflect.hpp"

namespace dockline::introspection {

namespace {

// Strings and floats print by the rules of the compiled reflection (dockline/reflect.hpp),
// so a type prints the same whichever path decoded it.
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
    case Value::Kind::Float32: reflect::write_float(out, static_cast<float>(v.f), yaml); break;
    case Value::Kind::Float64: reflect::write_float(out, v.f, yaml); break;
    case Value::Kind::String:
    case Value::Kind::Enum:
      if (yaml) reflect::write_yaml_string(out, v.s);
      else reflect::write_json_string(out, v.s);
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
      reflect::write_json_string(out, v.fields[i].first);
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
