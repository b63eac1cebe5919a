#pragma once
// The ground floor's error type: a configuration or setup error, saying what is wrong
// and where. Thrown at configure time only; running components report trouble on
// their health topic instead. No DDS here (core/error.hpp adds the Cyclone check).
#include <stdexcept>

namespace dockline {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dockline
