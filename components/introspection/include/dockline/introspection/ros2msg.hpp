#pragma once
// ROS 2 message definitions (`.msg` text) as run-time types, so that the CDR of a rosbag2
// recording decodes without the ROS 2 packages: the schema text of an MCAP channel with
// schema encoding `ros2msg`, as rosbag2 writes it (the root type's definition, then each
// type it uses after a line of `=` and a `MSG: pkg/Type` line).
//
// Understood: the primitive types (bool, byte, char, float32, float64, int8 ... uint64),
// string and wstring with or without a bound (`string<=N`), arrays (`T[N]`), unbounded and
// bounded sequences (`T[]`, `T[<=N]`), other messages by `pkg/Type` or `pkg/msg/Type` or,
// within a package, by `Type`; constants (`int32 X=5`, `string S="a"`: not on the wire,
// kept in `Ros2Msg::constants`) and default values (ignored); comments. builtin_interfaces
// Time and Duration are known without a definition. A message without fields is sent as
// one uint8, `structure_needs_at_least_one_member`, as ROS 2 does. No DDS headers.
#include <map>
#include <string>
#include <vector>

#include "dockline/introspection/dynamic_type.hpp"

namespace dockline::introspection {

struct Ros2Constant {
  std::string type_name;  // "pkg/Type" that declares it
  std::string type;       // "int32", "string", ...
  std::string name;
  std::string value;      // as written (strings without their quotes)
};

struct Ros2Msg {
  const DynType* root = nullptr;       // a Struct named "pkg::msg::Type"
  std::vector<Ros2Constant> constants;  // of every type in the schema, in order
};

// Builds the types of `schema_name` ("pkg/msg/Type" or "pkg/Type") from `text` into `ts`
// (its root is set too). Throws TypeError naming the schema, the line and what is wrong.
Ros2Msg parse_ros2msg(TypeSet& ts, const std::string& schema_name, const std::string& text);

}  // namespace dockline::introspection
