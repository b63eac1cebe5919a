#include "dockline/core/names.hpp"

#include <cctype>

namespace dockline {

namespace {
std::string strip_slashes(std::string_view s) {
  while (!s.empty() && s.front() == '/') s.remove_prefix(1);
  while (!s.empty() && s.back() == '/') s.remove_suffix(1);
  return std::string(s);
}
}  // namespace

std::string resolve_name(std::string_view ns, std::string_view node, std::string_view name) {
  if (!name.empty() && name.front() == '/') return std::string(name);
  std::string base = "/" + strip_slashes(ns);
  if (base.size() > 1) base += "/";
  if (name.starts_with("~/")) {
    return base + std::string(node) + "/" + std::string(name.substr(2));
  }
  return base + std::string(name);
}

std::string apply_remaps(const std::map<std::string, std::string>& remaps, std::string_view ns,
                         std::string_view node, std::string_view relative, const std::string& resolved) {
  auto it = remaps.find(std::string(relative));
  if (it == remaps.end()) it = remaps.find(resolved);
  if (it == remaps.end()) return resolved;
  return resolve_name(ns, node, it->second);
}

std::string to_dds_topic(std::string_view ros_name) {
  if (!ros_name.empty() && ros_name.front() == '/') ros_name.remove_prefix(1);
  return "rt/" + std::string(ros_name);
}

std::string from_dds_topic(std::string_view dds_name) {
  if (dds_name.starts_with("rt/")) return "/" + std::string(dds_name.substr(3));
  return std::string(dds_name);
}

std::string ros_topic_name(std::string_view user_input) {
  if (user_input.starts_with("rt/")) return from_dds_topic(user_input);
  return user_input.starts_with("/") ? std::string(user_input) : "/" + std::string(user_input);
}

std::string to_dds_type(std::string_view ros_type) {
  // pkg/msg/T -> pkg::msg::dds_::T_; pkg/T (ROS 1's spelling) as pkg/msg/T
  auto a = ros_type.find('/');
  auto b = ros_type.rfind('/');
  if (a == std::string_view::npos) return std::string(ros_type);
  if (a == b) return std::string(ros_type.substr(0, a)) + "::msg::dds_::" + std::string(ros_type.substr(a + 1)) + "_";
  return std::string(ros_type.substr(0, a)) + "::" + std::string(ros_type.substr(a + 1, b - a - 1)) +
         "::dds_::" + std::string(ros_type.substr(b + 1)) + "_";
}

std::string from_dds_type(std::string_view dds_type) {
  auto p = dds_type.find("::dds_::");
  if (p == std::string_view::npos || !dds_type.ends_with("_")) return std::string(dds_type);
  std::string head(dds_type.substr(0, p));
  std::string out;
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (head.compare(i, 2, "::") == 0) { out += '/'; ++i; } else out += head[i];
  }
  auto tail = dds_type.substr(p + 8);
  tail.remove_suffix(1);
  return out + "/" + std::string(tail);
}

std::string check_name(std::string_view name) {
  if (name.empty()) return "empty name";
  for (std::size_t i = 0; i < name.size(); ++i) {
    char c = name[i];
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || (c == '~' && i == 0)))
      return std::string("invalid character '") + c + "' in name '" + std::string(name) + "'";
    if (c == '/' && i + 1 < name.size() && name[i + 1] == '/') return "'//' in name '" + std::string(name) + "'";
  }
  if (name.size() > 1 && name.back() == '/') return "trailing '/' in name '" + std::string(name) + "'";
  if (std::isdigit(static_cast<unsigned char>(name[0]))) return "name '" + std::string(name) + "' starts with a digit";
  return "";
}

}  // namespace dockline
