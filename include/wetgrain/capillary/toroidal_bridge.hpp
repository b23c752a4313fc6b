#pragma once
// Toroidal (circular-meridian) liquid bridge between two spheres: docs/theory/capillary_bridge.md, paper
// eqs 1, 2, 18 and Figures 3-4. A pure function library: geometry in, quantities out.
//
// The meridian is a circular arc of radius rho tangent to both spheres at the contact angle.
// Parameterised by the filling angle psi1 on sphere 1, every quantity is closed form:
//   rho = (r1^2 + d^2 - 2 r1 d cos psi1 - r2^2) / (2 (r2 cos th + d cos(psi1+th) - r1 cos th))
// (from |C - O2|^2 = r2^2 + rho^2 + 2 r2 rho cos th with C the arc centre), then the neck
// r_n = y_C - rho, suction s = sigma (1/rho - 1/r_n) (eq 1), force F = 2 pi sigma r_n
// + pi (r_n^2 - r_c^2) s (eq 18, gauge pressure, gorge method), and the volume and interface area
// of the arc's solid and surface of revolution. Solving for a given volume or suction is a
// bracketed Newton iteration on psi1; derivatives follow from forward-mode automatic
// differentiation of the closed forms and the implicit-function theorem, so they are exact to
// rounding.
#include "wetgrain/capillary/bridge.hpp"

namespace wetgrain::capillary {

// The meniscus with filling angle psi1 on sphere 1. Throws NoBridge where the toroidal geometry
// has no solution at that angle (neck radius <= 0, meridian radius <= 0, contact line inside
// the other sphere, or filling angles past pi/2).
BridgeState toroidal_from_filling_angle(const PairGeometry& geometry, double psi1);

// The meniscus holding `volume` of water: unique where it exists. Throws NoBridge when the volume
// is below the smallest the gap admits (a quasi-contact pinches off) or above the largest.
// `psi_hint` > 0: a starting filling angle (e.g. the same meniscus's at the previous step), which
// cuts the iteration to one or two Newton steps; the result is the same root to ~1e-13.
BridgeState toroidal_from_volume(const PairGeometry& geometry, double volume,
                                 BridgeDerivatives* derivatives = nullptr, double psi_hint = 0.0);

// The meniscus at `suction`. On a quasi-contact two menisci share each suction below the largest
// one the gap can hold; the physical one, with the larger volume, is returned. Throws NoBridge
// above that largest suction (Figure 4: a quasi-contact bridge vanishes at a finite suction).
BridgeState toroidal_from_suction(const PairGeometry& geometry, double suction,
                                  BridgeDerivatives* derivatives = nullptr, double psi_hint = 0.0);

// The largest suction a meniscus can hold at this geometry: infinite (returns +inf) for a strict
// contact or an over-contact, finite for a quasi-contact.
double toroidal_max_suction(const PairGeometry& geometry);

// Lian et al. (1993) rupture distance, (1 + theta_c/2) V^(1/3) (docs/theory/capillary_bridge.md): the
// one formula every integrator's rupture test and rupture_distance below use.
double lian_rupture_distance(double volume, double contact_angle);

// Rupture distance for a meniscus of `volume`: Lian et al. (1993), (1 + theta_c/2) V^(1/3)
// (docs/theory/capillary_bridge.md), and never beyond the largest gap at which the toroidal geometry can hold
// that volume. `governed_by_geometry`, if given, tells which of the two bounds is the smaller.
double rupture_distance(double r1, double r2, double volume, double contact_angle = 0.0,
                        bool* governed_by_geometry = nullptr);

}  // namespace wetgrain::capillary
