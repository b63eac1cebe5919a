#pragma once
#include <dds/dds.h>
#include <stdexcept>
#include <string>

namespace dockline {

// A configuration or setup error: what is wrong and where. Thrown at configure
// time only; running components report trouble on their health topic instead.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Checks a Cyclone return code (negative = error) and throws with context.
inline dds_return_t dds_check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw Error(what + ": " + dds_strretcode(rc));
  return rc;
}

}  // namespace dockline
