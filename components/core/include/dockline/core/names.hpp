#pragma once
// Topic and type name rules, ROS 2 compatible (ARCHITECTURE §3):
// ROS topic "/a/b" is DDS topic "rt/a/b"; type "pkg/msg/T" is "pkg::msg::dds_::T_".
#include <map>
#include <string>
#include <string_view>

namespace dockline {

// Joins a namespace and a node-relative name into an absolute ROS-style name.
// "sonar/image" in namespace "vehicle" -> "/vehicle/sonar/image"; an absolute
// name ("/clock") is kept; "~/x" expands to "/<ns>/<node>/x".
std::string resolve_name(std::string_view ns, std::string_view node, std::string_view name);

// Applies remaps (keys: relative or absolute names) to a resolved name.
std::string apply_remaps(const std::map<std::string, std::string>& remaps, std::string_view ns,
                         std::string_view node, std::string_view relative, const std::string& resolved);

// "/vehicle/sonar/image" -> "rt/vehicle/sonar/image"
std::string to_dds_topic(std::string_view ros_name);
// "rt/vehicle/sonar/image" -> "/vehicle/sonar/image"; other names are returned as they are.
std::string from_dds_topic(std::string_view dds_name);
// A topic as a user may name it, DDS or ROS style: "rt/a/b", "/a/b" or "a/b" -> "/a/b".
std::string ros_topic_name(std::string_view user_input);
// "dockline_msgs/msg/Header" <-> "dockline_msgs::msg::dds_::Header_" ("pkg/T" is read as
// "pkg/msg/T"; a name without '/' is returned as it is)
std::string to_dds_type(std::string_view ros_type);
std::string from_dds_type(std::string_view dds_type);

// Checks a ROS name (letters, digits, '_' and '/', no '//' and no trailing '/').
// Returns an empty string when valid, else what is wrong.
std::string check_name(std::string_view name);

}  // namespace dockline
