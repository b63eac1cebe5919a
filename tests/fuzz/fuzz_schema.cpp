// libFuzzer target: a recording's schema and one of its messages, as `bag echo` meets
// them in a file from anywhere: the schema text through the ROS 2 .msg parser
// (parse_ros2msg) or the OMG IDL parser (parse_omgidl), then, when it describes a type
// the decoder supports, the message bytes through the dynamic CDR decoder and both
// printers. Input: byte 0 picks the parser (even: ros2msg, odd: omgidl); bytes 1-2 (little
// endian) are the length of what follows up to the message: the schema's name (the
// channel's schema name: "pkg/msg/T" or "a::b::T"), a newline, the schema text; then the
// message, with its 4-byte encapsulation header. A TypeError or DecodeError is the clear
// refusal; anything else escaping, a crash or a sanitizer report is a finding. Seeds: the
// schemas and messages of tests/npm's ros2msg and omgidl files.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "dockline/introspection/dynamic_cdr.hpp"
#include "dockline/introspection/omgidl.hpp"
#include "dockline/introspection/ros2msg.hpp"

namespace di = dockline::introspection;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  const bool idl = (data[0] & 1) != 0;
  const std::size_t n = std::min<std::size_t>(data[1] | (static_cast<std::size_t>(data[2]) << 8), size - 3);
  const std::string head(reinterpret_cast<const char*>(data + 3), n);
  const std::span<const std::uint8_t> msg(data + 3 + n, size - 3 - n);
  const auto nl = head.find('\n');
  const std::string name = head.substr(0, nl);
  const std::string text = nl == std::string::npos ? std::string() : head.substr(nl + 1);
  di::TypeSet ts;
  const di::DynType* root = nullptr;
  try {
    root = idl ? di::parse_omgidl(ts, name, text) : di::parse_ros2msg(ts, name, text).root;
  } catch (const di::TypeError&) {
    return 0;
  }
  if (!root || di::unsupported_part(*root)) return 0;
  try {
    const di::Value v = di::decode(*root, msg);
    (void)di::to_json(v);
    (void)di::to_yaml(v);
  } catch (const di::DecodeError&) {
  } catch (const di::TypeError&) {
  }
  return 0;
}
