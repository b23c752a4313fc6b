#pragma once
// Common vocabulary of the capillary-bridge models (toroidal and exact Young-Laplace).
//
// Geometry (docs/theory/capillary_bridge.md, "Geometry"): sphere 1 (radius r1) centred at the origin, sphere 2 (radius r2)
// at x = r1 + r2 + gap on the x axis. gap > 0 is a quasi-contact, gap = 0 a strict contact and
// gap < 0 an over-contact (the solids overlap). Filling angles psi1, psi2 are measured at each
// sphere's centre from the line of centres to the contact line. All quantities SI.
#include <stdexcept>
#include <string>

#include "wetgrain/physics/constants.hpp"

namespace wetgrain::capillary {

struct PairGeometry {
  double r1 = 0.0;            // radius of sphere 1 [m]
  double r2 = 0.0;            // radius of sphere 2 [m]
  double gap = 0.0;           // surface separation D [m]; negative = overlap
  double contact_angle = 0.0; // theta_c [rad]
  double surface_tension = constants::surface_tension;  // sigma [N/m]

  double centre_distance() const { return r1 + r2 + gap; }
  // Throws std::invalid_argument naming the offending field when the geometry is not admissible
  // (non-positive radius, overlap deeper than the smaller sphere, angle outside [0, pi/2)).
  void validate() const;
};

// One equilibrium meniscus. `force` is the attraction along the line of centres [N] (eq 18 with
// gauge air pressure, gorge method at the neck).
struct BridgeState {
  double volume = 0.0;          // liquid volume V [m^3]
  double suction = 0.0;         // s = p_a - p_w [Pa]
  double force = 0.0;           // F [N], positive = attractive
  double psi1 = 0.0;            // filling angle at sphere 1 [rad]
  double psi2 = 0.0;            // filling angle at sphere 2 [rad]
  double meridian_radius = 0.0; // rho, radius of the meridian arc [m] (toroidal); at the neck (YL)
  double neck_radius = 0.0;     // r_n [m]
  double neck_position = 0.0;   // x of the neck, measured from sphere 1's centre [m]
  double interface_area = 0.0;  // A_LAT, air-water interface area [m^2]
  double overlap_radius = 0.0;  // r_c, radius of the solids' overlap disc (gap < 0) [m]
};

// Sensitivities of one toroidal meniscus, exact to rounding.
// "at_volume" partials hold the liquid volume fixed (a meniscus whose water is a state);
// "at_suction" partials hold the suction fixed (a meniscus at prescribed suction).
struct BridgeDerivatives {
  double dforce_dgap_at_volume = 0.0;    // [N/m]
  double dforce_dvolume = 0.0;           // [N/m^3]
  double dsuction_dgap_at_volume = 0.0;  // [Pa/m]
  double dsuction_dvolume = 0.0;         // [Pa/m^3]
  double dforce_dgap_at_suction = 0.0;   // [N/m]
  double dforce_dsuction = 0.0;          // [N/Pa]
  double dvolume_dgap_at_suction = 0.0;  // [m^3/m]
  double dvolume_dsuction = 0.0;         // [m^3/Pa]
  double darea_dgap_at_volume = 0.0;     // [m^2/m]
  double darea_dvolume = 0.0;            // [m^2/m^3]
  double dpsi1_dgap_at_volume = 0.0;     // filling angle on sphere 1 [rad/m]
  double dpsi1_dvolume = 0.0;            // [rad/m^3]
  double dpsi2_dgap_at_volume = 0.0;     // filling angle on sphere 2 [rad/m]
  double dpsi2_dvolume = 0.0;            // [rad/m^3]
};

// Thrown where no bridge exists (gap beyond the rupture distance, suction above the largest a
// quasi-contact can hold, volume outside what the geometry admits). Never a NaN.
class NoBridge : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wetgrain::capillary
