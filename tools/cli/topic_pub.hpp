#pragma once
// `dockline topic pub`: a sample of any dockline type from YAML, with the field names that
// `topic echo` prints (the compiled reflection's tables).
#include <yaml-cpp/yaml.h>

#include <memory>

#include "dockline/reflect.hpp"

namespace dockline::cli {

// A zeroed sample of `t` with the fields that `yaml` (a map, or null for all defaults)
// sets; unset strings are empty, unset numbers 0. Freed, sequences and strings too, with
// the pointer. Throws Error naming the field path and what is wrong (an unknown field
// lists the type's fields; a value out of its type's range, a string over its bound, an
// array of the wrong length are refused).
std::shared_ptr<void> sample_from_yaml(const reflect::TypeInfo& t, const YAML::Node& yaml);

}  // namespace dockline::cli
