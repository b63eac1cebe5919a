#pragma once
// Reading one YAML file the way every loader must: a mistake is a dockline::Error naming
// the file (and the line, for syntax), never yaml-cpp's or the stream's own exception.
// Launch files, parameter files and scenarios all read through it.
#include <string>

#include <yaml-cpp/yaml.h>

namespace dockline {

// `what` names the kind of file in messages ("parameter file", "scenario file", ...):
//   PATH: cannot read WHAT                      (missing or unreadable)
//   PATH: cannot read WHAT: it is a directory   (or another file that is not a regular one)
//   PATH:LINE: YAML syntax error: ...
YAML::Node load_yaml_file(const std::string& path, const std::string& what);

}  // namespace dockline
