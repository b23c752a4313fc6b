#include "wetgrain/capillary/bridge.hpp"

#include <cmath>
#include <sstream>

namespace wetgrain::capillary {

namespace {
[[noreturn]] void reject(const char* field, double value, const char* expected) {
  std::ostringstream msg;
  msg << "bridge geometry: " << field << " = " << value << " is not admissible (expected "
      << expected << ")";
  throw std::invalid_argument(msg.str());
}
}  // namespace

void PairGeometry::validate() const {
  if (!(std::isfinite(r1) && r1 > 0.0)) reject("r1", r1, "a positive radius");
  if (!(std::isfinite(r2) && r2 > 0.0)) reject("r2", r2, "a positive radius");
  // An overlap deeper than the smaller sphere's radius is no longer a two-sphere contact.
  if (!(std::isfinite(gap) && gap > -std::fmin(r1, r2))) {
    reject("gap", gap, "a finite gap above minus the smaller radius");
  }
  if (!(std::isfinite(contact_angle) && contact_angle >= 0.0 &&
        contact_angle < 0.5 * constants::pi)) {
    reject("contact_angle", contact_angle, "an angle in [0, pi/2) rad");
  }
  if (!(std::isfinite(surface_tension) && surface_tension > 0.0)) {
    reject("surface_tension", surface_tension, "a positive surface tension");
  }
}

}  // namespace wetgrain::capillary
