#pragma once
// Liquid film flow between the menisci of a granular network: the paper's explicit relaxation
// "point" scheme (docs/theory/water_laws.md §4, eq 13 and the boundary films; Gili & Alonso 2002,
// section "computation of flows": "exponential flow formulation and immediate water mass
// updating").
//
// State: the water volume V_m of each meniscus. Its suction s_m and filling angles psi follow
// from the toroidal bridge (toroidal_from_volume). Two menisci on the same grain exchange water
// through that grain's adsorbed film, eq 13: water_flow_into_i = K (s_i - s_j) (film.hpp's sign
// convention: water flows toward the HIGHER suction).
//
// One step of length dt visits every exchange pair once, in a deterministic order (grains in
// index order; on each grain, first every pair (i, j) of its menisci with i < j in meniscus index
// order, then each of its menisci with the grain's boundary film if the grain is on the
// boundary). For each pair the two suctions are linearised about the current state,
// c = -ds/dV > 0, and the exact solution of the two-reservoir linear ODE
//   dV_i/dt = K (s_i - s_j),  dV_j/dt = -dV_i/dt
// over dt is transferred:
//   Delta V_i = (s_i - s_j) / (c_i + c_j) * (1 - exp(-K (c_i + c_j) dt))
// (the boundary side has c = 0: an infinite reservoir at the imposed suction). Both volumes are
// then updated at once and their bridges re-solved, so the next pair sees exact suctions.
// Limits on the transfer (see film_network.cpp): no donor goes below a small positive volume
// floor, and the transfer never carries the pair past equal suction (the exact two-reservoir
// solution approaches equality monotonically; with the nonlinear s(V) the linearised full
// transfer could cross it slightly, in which case the equalising transfer is found by a
// bracketed root search). Hence the step is stable for any dt.
//
// Water is conserved exactly per exchange: the same double is added to one meniscus and
// subtracted from the other; boundary exchanges are added to FilmStepResult::boundary_inflow.
#include <vector>

#include "wetgrain/capillary/bridge.hpp"
#include "wetgrain/capillary/film.hpp"
#include "wetgrain/capillary/water_parameters.hpp"
#include "wetgrain/geometry/vec2.hpp"

namespace wetgrain::water {

struct FilmMeniscus {
  int grain_a = -1;  // index into the grain list
  int grain_b = -1;
  // r1 = radius of grain_a, r2 = radius of grain_b; gap, contact angle, surface tension.
  capillary::PairGeometry geometry;
  double volume = 0.0;    // V [m^3], the state
  double psi_hint = 0.0;  // last filling angle on grain_a (updated by the step), speeds solves
};

struct FilmGrain {
  Vec2 centre;
  double radius = 0.0;  // [m]
  // A boundary grain's exposed surface is a film at the imposed boundary suction
  // (docs/theory/water_laws.md §4, "The boundary condition").
  bool on_boundary = false;
  Vec2 outward;  // outward unit direction of the exposed surface (normalised internally)
};

struct FilmStepResult {
  double boundary_inflow = 0.0;  // [m^3] into the menisci from the boundary films this step
  int exchanges = 0;             // pair exchanges performed (including boundary ones)
  int skipped_menisci = 0;       // menisci whose bridge had no solution (NoBridge): not exchanged
  int floor_limited = 0;         // exchanges cut by the donor's volume floor
  int crossing_limited = 0;      // exchanges cut back to the equal-suction transfer
};

// One exchange of a step, as performed: `volume` [m^3] went into meniscus i from meniscus j
// (j = -1: from the boundary film); negative when water left i.
struct FilmTransfer {
  int i = 0;
  int j = -1;
  double volume = 0.0;
};

struct FilmStepOptions {
  // Floor on a donor's volume: volume_floor_fraction x min(r1, r2)^3 [-].
  double volume_floor_fraction = 1e-9;
  // DECISION: where two contact lines meet or cross on a grain (l_C <= 0), l_C is floored at
  // minimum_free_length_fraction x R rather than the exchange being refused (film.hpp's
  // minimum_free_length). The exponential update keeps the step stable however large K gets.
  double minimum_free_length_fraction = 0.01;
  // When set, every transfer is appended here in the order performed (the dissolved air of the
  // full water mode is carried with it: pore_gas.hpp, carry_dissolved_air).
  std::vector<FilmTransfer>* record = nullptr;
};

// One explicit relaxation step of length dt [s] >= 0. boundary_suction [Pa] is imposed on the
// boundary grains' films. Updates menisci[*].volume and psi_hint. Throws std::invalid_argument
// on a grain index out of range, a meniscus whose radii disagree with its grains', a
// non-positive radius, a non-finite or negative dt, or a zero outward direction on a boundary
// grain.
FilmStepResult film_relaxation_step(const std::vector<FilmGrain>& grains,
                                    std::vector<FilmMeniscus>& menisci, double boundary_suction,
                                    double dt,
                                    const capillary::WaterTransferParameters& parameters = {},
                                    const FilmStepOptions& options = {});

// Suction of each meniscus (toroidal_from_volume); NaN where there is no bridge.
std::vector<double> meniscus_suctions(const std::vector<FilmMeniscus>& menisci);

// Eq 13 conductance K [m^3/(Pa s)] between menisci i and j on grain g at their current state
// (the one film_relaxation_step uses), and the boundary-film conductance of meniscus i on
// boundary grain g (j = -1). For tests and diagnostics.
double film_pair_conductance(const std::vector<FilmGrain>& grains,
                             const std::vector<FilmMeniscus>& menisci, int grain, int i, int j,
                             double boundary_suction,
                             const capillary::WaterTransferParameters& parameters = {},
                             const FilmStepOptions& options = {});

// The eq 13 exchange on one grain of radius R [m] between meniscus i and meniscus j, seen from
// the grain: `angle` [rad] between their directions at the grain's centre, their filling angles on
// this grain and their suctions [Pa]. With boundary_film, j is the grain's exposed film at the
// imposed suction suction_j, at the outward direction, with zero filling angle and the band width
// of meniscus i's own contact circle (DECISION, film_network.cpp). The flow into i, its
// conductance and every partial derivative (film.hpp); both integrators use this one law.
capillary::FilmWaterFlow film_exchange_flow(double radius, double angle, double psi_i, double psi_j,
                                            double suction_i, double suction_j, bool boundary_film,
                                            const capillary::WaterTransferParameters& parameters = {},
                                            const FilmStepOptions& options = {});

// Sum of the menisci's volumes [m^3], summed in index order.
double total_water(const std::vector<FilmMeniscus>& menisci);

}  // namespace wetgrain::water
