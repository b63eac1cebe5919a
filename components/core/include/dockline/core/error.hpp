#pragma once
// Cyclone's return codes as dockline::Error (base/error.hpp).
#include <dds/dds.h>

#include <string>

#include "dockline/base/error.hpp"

namespace dockline {

// Checks a Cyclone return code (negative = error) and throws with context.
inline dds_return_t dds_check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw Error(what + ": " + dds_strretcode(rc));
  return rc;
}

}  // namespace dockline
