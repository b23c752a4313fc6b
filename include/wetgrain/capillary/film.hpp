#pragma once
// The adsorbed water film on a particle, which carries water and dissolved air between the
// menisci of that particle (Table I, case 3): Kovacs' film thickness (paper eq 12), liquid flow
// along the film (eq 13) and diffusion of dissolved air along it (eq 14), with the decisions of docs/theory/water_laws.md §4 on the film geometry. Pure functions, SI in and SI out;
// docs/theory/water_laws.md.
//
// Sign convention (shared with gas_transfer.hpp): every returned flow is eq 3's Delta M_ij/Delta t,
// the rate at which the species ENTERS meniscus i FROM meniscus j. Meniscus j loses exactly what
// meniscus i gains. Conductances are >= 0 and symmetric in (i, j).
//
// Inadmissible arguments throw std::invalid_argument with a message naming the argument and its
// value; MenisciOverlap (a std::invalid_argument) is thrown where the two menisci's contact lines
// meet or cross on the particle and no floor on the film length was asked for.
#include <stdexcept>

#include "wetgrain/capillary/water_parameters.hpp"

namespace wetgrain::capillary {

// Eq 12, Kovacs (uncapped): thickness of the water film adsorbed on a particle at suction s,
//   delta = C_K (D_H / alpha)^(1/3) / s^(1/6)   with delta, D_H and s in cm (s as cm of water
// head, 100 s / (rho_w g)), alpha = 6 for spheres and D_H = 2 R, the particle's diameter.
// Because delta ~ s^(-1/6), d delta/ds = -delta / (6 s) in any units.
// suction [Pa], > 0; particle_radius R [m], > 0 -> delta [m].
// (About 0.70 um at 90 kPa and 1.01 um at 10 kPa for R = 20 um.)
double kovacs_film_thickness(double suction, double particle_radius,
                             const WaterTransferParameters& parameters = {});

// The film thickness the model uses (docs/theory/water_laws.md §4, "Film thickness, eq 12 (Kovacs), with the cap"): eq 12 capped at
// film_cap_fraction x R (0.1 R), which it reaches as s -> 0; any s <= 0 gives the cap.
// suction [Pa], any finite value; particle_radius [m], > 0 -> delta [m], in (0, 0.1 R].
// Callers evaluate it at the mean suction of the two menisci (film_water_flow does).
double film_thickness(double suction, double particle_radius,
                      const WaterTransferParameters& parameters = {});

// d delta / d s of film_thickness: -delta/(6 s) below the cap, 0 on it. At the cap suction the
// law has a kink and the capped (zero) side is returned. [m/Pa].
double film_thickness_derivative(double suction, double particle_radius,
                                 const WaterTransferParameters& parameters = {});

// The suction at which eq 12 reaches the cap: below it, film_thickness is the cap [Pa]
// (about 167 Pa for R = 20 um, below the saturation suction s_sat = 1 kPa, docs/theory/water_laws.md §10).
double film_cap_suction(double particle_radius, const WaterTransferParameters& parameters = {});

// Thrown by film_geometry when the free film between two menisci has no positive length.
class MenisciOverlap : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Geometry of the film band between menisci i and j on one particle (docs/theory/water_laws.md §4, "Film geometry"; paper Figure 7), with its derivatives.
struct FilmGeometry {
  double particle_radius = 0.0;  // R [m]
  // l_C, the free film length along the particle's surface between the two contact lines:
  // R (angle_between_menisci - psi_i - psi_j) [m], or the floor (see film_geometry).
  double free_length = 0.0;
  // l_T, the width of the band: the diameter of the smaller contact circle,
  // 2 R min(sin psi_i, sin psi_j) [m].
  double width = 0.0;
  bool free_length_floored = false;  // true where l_C is the floor, not the geometric length
  double dfree_length_dangle = 0.0;            // [m/rad]: R, or 0 on the floor
  double dfree_length_dfilling_angle_i = 0.0;  // [m/rad]: -R, or 0 on the floor
  double dfree_length_dfilling_angle_j = 0.0;  // [m/rad]
  // [m/rad]: 2 R cos psi on the smaller filling angle, 0 on the other; where psi_i == psi_j
  // (a kink of the min) each gets half, so that the sum is the derivative along psi_i = psi_j.
  double dwidth_dfilling_angle_i = 0.0;
  double dwidth_dfilling_angle_j = 0.0;
};

// particle_radius R [m], > 0; angle_between_menisci [rad] in [0, pi]: the angle at the particle's
// centre between the directions of the two menisci (the lines to the two neighbours);
// filling_angle_i, filling_angle_j: the two menisci's filling angles psi on THIS particle [rad],
// in [0, pi/2]; minimum_free_length [m], >= 0.
// When R (angle - psi_i - psi_j) <= minimum_free_length the contact lines meet (or nearly):
// with minimum_free_length > 0, l_C is floored at it (free_length_floored, zero l_C
// derivatives); with the default 0, MenisciOverlap is thrown, naming the angles.
FilmGeometry film_geometry(double particle_radius, double angle_between_menisci,
                           double filling_angle_i, double filling_angle_j,
                           double minimum_free_length = 0.0);

// Eq 13, liquid flow along the film, as a conductance:
//   dV_w/dt = (gamma_w / (3 eta_w)) I l_T delta^3,  I = (s_i - s_j) / (gamma_w l_C)  (head gradient)
//   => water_flow_into_i = K (s_i - s_j),  K = l_T delta^3 / (3 eta_w l_C)  [m^3/(Pa s)],
// delta = film_thickness((s_i + s_j)/2, R). Water flows toward the HIGHER suction (the lower
// water pressure), i.e. from the low-suction meniscus to the high-suction one: the paper's
// Q_(i->j) = K (s_j - s_i) is -water_flow_into_i. The water mass flow is rho_w times it.
// delta^3/(3 eta_w) per unit width is Poiseuille flow in a film with a no-slip wall and a free
// surface. All derivatives are exact (the one-sided conventions of film_thickness_derivative and
// FilmGeometry apply at the kinks).
struct FilmWaterFlow {
  double thickness = 0.0;                    // delta at the mean suction [m]
  double conductance = 0.0;                  // K [m^3/(Pa s)]
  double dconductance_dmean_suction = 0.0;   // dK/ds_mean through delta [m^3/(Pa^2 s)]
  double water_flow_into_i = 0.0;            // [m^3/s]
  double dflow_dsuction_i = 0.0;             // [m^3/(Pa s)]
  double dflow_dsuction_j = 0.0;             // [m^3/(Pa s)]
  double dflow_dfilling_angle_i = 0.0;       // [m^3/(s rad)]
  double dflow_dfilling_angle_j = 0.0;       // [m^3/(s rad)]
  double dflow_dangle = 0.0;                 // d/d(angle_between_menisci) [m^3/(s rad)]
};
// suction_i, suction_j [Pa], finite (any sign; s <= 0 gives the capped film).
FilmWaterFlow film_water_flow(const FilmGeometry& geometry, double suction_i, double suction_j,
                              const WaterTransferParameters& parameters = {});

// Eq 14, Fick diffusion of dissolved air along the film:
//   air_flow_into_i = K_ad (C_j - C_i),  K_ad = D_ad l_T delta / l_C  [m^3/s],
// with delta at the mean suction as in eq 13. The paper's -D_ad (Delta C / l_C) l_T delta with
// Delta C = C_i - C_j. concentrations [kg/m^3], >= 0 -> [kg/s].
struct FilmAirDiffusion {
  double thickness = 0.0;                  // delta [m]
  double conductance = 0.0;                // K_ad [m^3/s]
  double air_flow_into_i = 0.0;            // [kg/s]
  double dflow_dconcentration_i = 0.0;     // [m^3/s] = -K_ad
  double dflow_dconcentration_j = 0.0;     // [m^3/s] = +K_ad
  double dflow_dsuction_i = 0.0;           // through delta [kg/(s Pa)]
  double dflow_dsuction_j = 0.0;           // [kg/(s Pa)]
  double dflow_dfilling_angle_i = 0.0;     // [kg/(s rad)]
  double dflow_dfilling_angle_j = 0.0;     // [kg/(s rad)]
  double dflow_dangle = 0.0;               // [kg/(s rad)]
};
FilmAirDiffusion film_dissolved_air_diffusion(const FilmGeometry& geometry, double suction_i,
                                              double suction_j, double concentration_i,
                                              double concentration_j,
                                              const WaterTransferParameters& parameters = {});

// Dissolved air carried by the film water (the paper: "the transfer of fluid water will carry
// dissolved air"), upwind: water entering i brings j's concentration, water leaving i takes i's.
// water_flow_into_i [m^3/s], any sign; concentrations [kg/m^3], >= 0 -> air mass into i [kg/s].
// Continuous in the flow; its derivatives are C_upwind (d/dflow) and the flow on the upwind side.
double advected_dissolved_air_into_i(double water_flow_into_i, double concentration_i,
                                     double concentration_j);

}  // namespace wetgrain::capillary
