#pragma once
// The mechanical model of a sample: grains, their contacts and menisci, the neighbour list, the
// boundary and the stresses applied on it. Integrators step it; it knows nothing of time stepping.
#include <string>
#include <vector>

#include "wetgrain/geometry/boundary.hpp"
#include "wetgrain/geometry/neighbour_list.hpp"
#include "wetgrain/model/contacts.hpp"
#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/model/measures.hpp"
#include "wetgrain/model/particles.hpp"
#include "wetgrain/water/pore_gas.hpp"

namespace wetgrain {

struct StressControl {
  double p = 0.0;        // net mean stress (sigma1 + sigma2)/2 [Pa]
  double phi_mob = 0.0;  // mobilised friction angle [rad], eq 19
  double sigma_vertical() const { return p * (1.0 + std::sin(phi_mob)); }   // sigma1
  double sigma_horizontal() const { return p * (1.0 - std::sin(phi_mob)); } // sigma2
};

class GranularModel {
 public:
  Particles particles;
  std::vector<Contact> contacts;  // sorted by (i, j): one per neighbour-list pair
  NeighbourList neighbours;
  Boundary boundary;
  ForceSettings settings;
  StressControl stress;
  double thickness = 0.0;   // out-of-plane thickness t of the boundary tractions [m]
  double skin = 0.0;        // neighbour-list skin [m]; default: 5 % of the mean diameter
  bool apply_boundary_stress = true;
  // Optional external force per grain (tests, the sample generator's gathering field) [N].
  std::vector<Vec2> external_force;
  ContactEvents events;

  // Forces and torques of the last evaluation (contact, capillary, damping and boundary).
  std::vector<Vec2> force;
  std::vector<double> torque;

  // The path's controls at one instant into the model: the boundary's stresses, the contacts'
  // friction and (the uniform water mode's) suction. Every stepper sets them through this.
  void apply_controls(const Controls& c);
  // The saturation rule of the uniform water mode (docs/theory/mechanics.md, "Menisci"), for an
  // integrator that applies it over a whole path segment: without capillarity (the segment's
  // suction stays at or below s_sat) every meniscus is submerged (no capillary force); with it,
  // every pair whose solids touch gets one. The boundary is recomputed when a bond changed.
  struct SaturationChanges {
    long submerged = 0, formed = 0;
  };
  SaturationChanges apply_saturation_rule(bool capillarity);
  // Builds the neighbour list (if expired or forced) and merges contact histories.
  void update_neighbours(bool force_rebuild = false);
  // Recomputes the outer-face boundary from the current bonds.
  void update_boundary();
  // One explicit force evaluation (see explicit_contact_forces) plus the boundary tractions.
  void evaluate_explicit_forces(double dt);
  SampleMeasures measure(double drawn_fraction = 0.15) const {
    return measure_sample(particles, contacts, boundary, thickness, drawn_fraction);
  }
  // --- liquid water mode (water as state) ---
  std::vector<double> grain_water;       // film water of each grain, from ruptured menisci [m^3]
  double boundary_inflow = 0.0;          // cumulative water in through the boundary films [m^3]
  double initial_water = 0.0;            // water at the start of the run [m^3]
  // The boundary grains' exposed films exchange water at the imposed suction
  // (docs/theory/water_laws.md, section 4); false:
  // a closed sample whose water stays in it (tests, drained-free studies).
  bool boundary_films = true;
  // Menisci + grain films [m^3].
  double total_water() const;
  // Starts the liquid mode: every meniscus gets the volume of its bridge at `suction`.
  void initialise_liquid(double suction);
  // One step of the paper's explicit flow scheme (docs/theory/water_laws.md, section 4): pending menisci get their
  // first water from their grains' menisci, grain films go to their grains' menisci, then film
  // flow between the menisci of each grain and with the boundary films at `boundary_suction`
  // (water/film_network.hpp). Water is conserved; what crosses the boundary is counted.
  void water_flow_step(double dt, double boundary_suction);
  // One step of the explicit water life cycle (liquid and full modes): the films
  // (water_flow_step), then the pores (pore_water_step: flooding, submerging, draining, gases).
  void explicit_water_step(double dt, double boundary_suction);
  // The life-cycle part of a flow step, also called by the implicit integrator at its events:
  // pending menisci (has_meniscus with no water yet) take their first water from their grains'
  // menisci (in proportion to their water, at most half of it) or, on a boundary grain with no
  // meniscus, from the boundary film at `boundary_suction` (counted as inflow); each grain's film
  // water goes to its menisci in equal shares. Exactly conservative.
  void settle_water(double boundary_suction);
  // (total - initial - inflow) / initial.
  double water_balance_error() const;
  // Mean suction of the menisci (volume-weighted) [Pa].
  double mean_suction() const;
  // How far the menisci's suction is from the boundary's: max |s_meniscus - s_boundary| over the
  // menisci holding water (not submerged), relative to the larger of s_boundary and s_sat; 0
  // without menisci. Physical equilibrium of the water is a spread of (nearly) 0.
  double suction_spread(double boundary_suction) const;
  // --- pores (liquid and full modes): flooding at s_sat; full mode: vapour, dry air, dissolved
  // air (src/model/pore_water.cpp; docs/theory/water_laws.md, sections 9 and 10) ---
  water::PoreField pore_field;       // the pore network of the current bonds and its contents
  std::vector<double> grain_air;     // dissolved air of the grain films [kg] (full mode)
  double air_boundary_inflow = 0.0;  // cumulative dry + dissolved air in from the exterior [kg]
  double initial_air = 0.0;          // [kg]
  struct PoreEvents {
    long rebuilds = 0, floods = 0, drains = 0, submerged = 0;
  } pore_events;
  // Builds the pore network (after initialise_liquid); in full mode the closed pores take the
  // exterior gas and each meniscus the air of Henry's equilibrium at 1 atm.
  void initialise_pores(double boundary_suction);
  // After water_flow_step: rebuilds the pore network carrying the pores' contents, floods, submerges
  // and drains pores, and in full mode one explicit step of the gas exchanges (water/pore_gas.hpp).
  void pore_water_step(double dt, double boundary_suction);
  // The gas network of the current pore field, which both integrators' gas exchanges use: a
  // GasPore per pore with its contents (a closed pore flooded as the field says; the exterior's
  // flag is left false: whether it is flooded follows the boundary suction, the caller's
  // business), a GasConduit per bond between two different pores, and for each contact the pores
  // on its bond's two sides ({-1, -1}: not a bond of the field).
  struct GasNetwork {
    std::vector<water::GasPore> pores;
    std::vector<water::GasConduit> conduits;
    std::vector<std::array<int, 2>> sides;  // per contact
  };
  GasNetwork gas_network() const;
  // Flooded-pore water plus pore vapour as liquid [m^3] (a part of total_water()).
  double pore_water() const;
  int flooded_pore_count() const;
  // Pore air + dissolved air of menisci and films [kg]; (total - initial - inflow) / initial.
  double total_air() const;
  double air_balance_error() const;

  // Largest |F| / mean contact force over grains, with the boundary tractions included: the
  // equilibrium measure of the hold segments.
  double unbalanced_force_ratio() const;
};

}  // namespace wetgrain
