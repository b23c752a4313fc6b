#pragma once
// Contacts and menisci between grain pairs, and the contact law of docs/theory/mechanics.md
// (its parts in contact_law.hpp):
// normal spring K_N on virgin loading and K_D on unloading/reloading (plastic overlap), tangential
// spring K_S with the Coulomb limit on the *mechanical* normal force (eq 15), normal and
// tangential dashpots, global damping; the capillary force of the pair's meniscus along the normal.
#include <string>
#include <utility>
#include <vector>

#include "wetgrain/capillary/water_parameters.hpp"
#include "wetgrain/geometry/neighbour_list.hpp"
#include "wetgrain/model/contact_law.hpp"
#include "wetgrain/model/materials.hpp"
#include "wetgrain/model/particles.hpp"

namespace wetgrain {

// How much water physics a scene carries (docs/theory/integration.md): each mode removes its states.
enum class WaterMode { dry, uniform, liquid, full };
WaterMode water_mode_by_name(const std::string& name);
const char* water_mode_name(WaterMode mode);

// One interacting pair (i < j): its history and the forces of the last evaluation.
struct Contact {
  int i = 0, j = 0;
  // history
  double tangential_displacement = 0.0;  // xi: elongation of the tangential spring [m]
  double max_overlap = 0.0;              // delta_max: largest overlap since the solids touched [m]
  bool has_meniscus = false;
  bool sliding = false;                  // at the Coulomb limit in the last evaluation
  // Discrete modes of the implicit integrator (changed only by its events, docs/theory/integration.md):
  bool contact_mode = false;             // the solids touch
  bool unloading = false;                // normal law on K_D (else virgin loading, delta_max = delta)
  int slip_sign = 0;                     // 0 sticking; +1/-1 sliding with T = slip_sign mu N
  // last evaluation (outputs, measures)
  Vec2 normal;                 // unit, from i to j
  double gap = 0.0;            // surface separation D [m] (negative: overlap)
  double spring_force = 0.0;   // N_delta [N], >= 0
  double damping_force = 0.0;  // N_eta [N]
  double capillary_force = 0.0;  // F_w [N], attractive, >= 0
  double tangential_force = 0.0; // T on grain i along perp(normal) [N]
  double meniscus_volume = 0.0;  // [m^3]
  double suction = 0.0;          // meniscus suction [Pa]
  double psi_hint = 0.0;         // filling angle of the last solve: the next solve's start
  // Full water mode: the air dissolved in the meniscus's water [kg].
  double dissolved_air = 0.0;
  // Flooding (liquid and full modes): the meniscus was submerged in flooded pores and its water
  // joined theirs; no meniscus forms again on these touching solids until they separate or the
  // pores drain (GranularModel::pore_water_step).
  bool submerged = false;

  bool touching() const { return gap < 0.0; }
  double mechanical_normal() const { return spring_force + damping_force; }
  double total_normal() const { return spring_force + damping_force - capillary_force; }
};

// The settings of one force evaluation (some change along the loading path).
struct ForceSettings {
  ContactParameters law;
  WaterMode water_mode = WaterMode::uniform;
  double suction = 0.0;             // uniform suction [Pa]
  double saturation_suction = 1e3;  // below it menisci are submerged: no capillary force [Pa]
  double contact_angle = 0.0;       // [rad]
  double surface_tension = constants::surface_tension;
  double friction = 0.5;            // current mu
  // The water-transfer laws' parameters (Table II): the scene's one set, which every water and
  // gas law of both integrators takes from here.
  capillary::WaterTransferParameters water_transfer;
  // Liquid mode: the film water of each grain (from ruptured menisci), owned by the model.
  std::vector<double>* grain_water = nullptr;
  // Full mode: the dissolved air of each grain's film (from ruptured menisci) [kg].
  std::vector<double>* grain_air = nullptr;
};

// Counts of discrete changes, for statistics.
struct ContactEvents {
  long contacts_made = 0, contacts_lost = 0, menisci_formed = 0, menisci_ruptured = 0;
  long slips = 0;  // stick -> slip transitions
};

// Normal spring force of the hysteretic law from the history (docs/theory/mechanics.md):
// K_N delta on virgin loading (delta >= delta_max), else K_D (delta - delta_max (1 - K_N/K_D)),
// never below 0. The law itself is contact_law::hysteretic_spring.
inline double normal_spring_force(const ContactParameters& law, double overlap, double max_overlap) {
  return contact_law::hysteretic_spring(law, overlap, max_overlap);
}

// At rupture: the meniscus is gone. With water as state (grain_water given) its water goes to the
// films of its two grains, half each (exactly: the halves sum to the volume), and from there to
// their remaining menisci (GranularModel::settle_water); its dissolved air likewise to grain_air
// when given (full mode). Every integrator's and the neighbour list's rupture goes through here.
void release_meniscus(Contact& c, std::vector<double>* grain_water, std::vector<double>* grain_air);

// The largest surface gap at which a meniscus can exist at `suction` between the largest grains:
// the neighbour list's reach. Zero in dry mode.
double meniscus_reach(const ForceSettings& settings, double max_radius);

// Merges the histories of `contacts` into the pairs of a freshly built neighbour list (both sorted),
// keeping every pair of the list. A pair that still interacts is always in the list (the list's
// reach covers every meniscus and contact), so no history is lost.
void refresh_contacts(std::vector<Contact>& contacts, const NeighbourList& list);

// One force evaluation for the explicit scheme: contact and capillary forces on every grain
// (global damping is the scheme's: it enters its velocity update in centred form), from positions and (half-step) velocities, updating the contact histories by the
// paper's incremental rules over dt: xi += v_t dt truncated at mu N / K_S, delta_max = max,
// menisci formed on touching and ruptured beyond the rupture distance. force/torque are
// overwritten (sized to the grain count).
void explicit_contact_forces(const Particles& particles, std::vector<Contact>& contacts,
                             const ForceSettings& settings, double dt, std::vector<Vec2>& force,
                             std::vector<double>& torque, ContactEvents& events);

}  // namespace wetgrain
