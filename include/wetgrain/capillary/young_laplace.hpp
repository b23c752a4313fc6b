#pragma once
// Exact axisymmetric Young-Laplace liquid bridge between two spheres: the accuracy reference for
// the toroidal model (docs/theory/young_laplace.md, introduction and "How far the toroidal model is off"; paper eqs 1 and 18). Theory, numerical
// method, tolerances and verification: docs/theory/young_laplace.md.
//
// The air-water interface is a surface of revolution of constant mean curvature,
//   s = p_a - p_w = sigma (k_meridian - k_azimuthal)            (eq 1, exact form),
// with the meridian in arc-length form from the neck (x0, r_n, phi = 0):
//   x' = cos phi,  y' = sin phi,  phi' = s/sigma + cos(phi)/y,
// so that at the neck phi' = 1/rho and s = sigma (1/rho - 1/r_n), as in the toroidal model.
// The profile is symmetric about its neck, so one half-profile integrated from the neck meets
// both spheres; the contact-angle conditions then fix where each sphere's centre must be, and
// the single equation "those centres are r1 + r2 + gap apart" determines the bridge.
//
// Geometry, sign conventions and the meaning of every BridgeState field are those of bridge.hpp.
// `meridian_radius` is rho at the neck; `force` is the gorge force at the neck,
// F = 2 pi sigma r_n + pi (r_n^2 - r_c^2) s, which for the exact profile equals the force
// evaluated at either contact line (2 pi sigma y cos phi + pi y^2 s is a first integral).
//
// Range: bridges with a neck between the contact lines at which the profile is symmetric, i.e.
// psi_i + theta_c < pi/2 on both spheres, the meridian rising monotonically from the neck to
// each contact line (small and moderate bridges at any suction, negative included). Outside it
// (a contact line past pi/2 - theta_c, a meridian with a central bulge) or where no bridge
// exists, the functions throw NoBridge with the reason; they never return NaN. A non-admissible
// geometry throws std::invalid_argument (PairGeometry::validate).
#include <cstddef>
#include <vector>

#include "wetgrain/capillary/bridge.hpp"

namespace wetgrain::capillary {

struct YoungLaplaceOptions {
  // Fixed-step RK4 step, as a fraction of the local length scale min(y, 1/|phi'|); the
  // integration error scales as step_fraction^4. The default gives volume, force, neck radius
  // and filling angles to 1.5e-11 relative up to 1e7 Pa and 1.2e-10 at 1e8 Pa (equal 20 um
  // spheres in contact, measured against step_fraction/6; docs/theory/young_laplace.md).
  double step_fraction = 0.003;
};

// The physical meniscus at `suction` [Pa]. On a quasi-contact (gap > 0) two menisci share each
// suction below the largest one the gap can hold; the one with the larger volume (larger neck)
// is returned, as in toroidal_from_suction. Throws NoBridge above that largest suction, and
// where the bridge would leave the supported range.
BridgeState young_laplace_from_suction(const PairGeometry& geometry, double suction,
                                       const YoungLaplaceOptions& options = YoungLaplaceOptions{});

// The meniscus holding `volume` [m^3] of water (unique along the family of bridges, which is
// parameterised by the neck radius). Throws NoBridge when the volume is not positive, below the
// smallest bridge a quasi-contact can hold (the neck pinches off) or above the largest the
// supported range allows.
BridgeState young_laplace_from_volume(const PairGeometry& geometry, double volume,
                                      const YoungLaplaceOptions& options = YoungLaplaceOptions{});

// One sample of a meridian, ordered from the contact line on sphere 1 to that on sphere 2.
struct MeridianPoint {
  double arc_length = 0.0;  // from the contact line on sphere 1 [m]
  double x = 0.0;           // along the line of centres, from sphere 1's centre [m]
  double y = 0.0;           // distance from the line of centres [m]
  double angle = 0.0;       // phi, slope angle of the meridian (dx/ds = cos phi) [rad]
};

// The meridian of a bridge returned by young_laplace_from_suction/_from_volume for the same
// geometry and options, re-integrated and sampled at `points` (>= 3) equally spaced arc lengths,
// both contact lines included. For charts and for checking the profile (tests).
std::vector<MeridianPoint> young_laplace_meridian(
    const PairGeometry& geometry, const BridgeState& state, std::size_t points,
    const YoungLaplaceOptions& options = YoungLaplaceOptions{});

}  // namespace wetgrain::capillary
