#pragma once
// Argument checks shared by the water-transfer laws (psychrometry.cpp, film.cpp,
// gas_transfer.cpp); private to src/. Each throws std::invalid_argument whose message names the
// law, the argument and its value, so that a bad state in a large model can be traced.
// NaN fails every check (all comparisons with NaN are false).
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace wetgrain::capillary::water_law_checks {

[[noreturn]] inline void reject_argument(const char* law, const char* argument, double value,
                                         const char* expected) {
  std::ostringstream message;
  message << law << ": " << argument << " = " << value << " is not admissible (expected "
          << expected << ")";
  throw std::invalid_argument(message.str());
}

inline void require_finite(const char* law, const char* argument, double value) {
  if (!std::isfinite(value)) reject_argument(law, argument, value, "a finite value");
}

inline void require_positive(const char* law, const char* argument, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    reject_argument(law, argument, value, "a positive finite value");
  }
}

inline void require_non_negative(const char* law, const char* argument, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    reject_argument(law, argument, value, "a non-negative finite value");
  }
}

}  // namespace wetgrain::capillary::water_law_checks
