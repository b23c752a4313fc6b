#pragma once
// Sample-scale measures (docs/theory/mechanics.md, "Measures").
#include <vector>

#include "wetgrain/geometry/boundary.hpp"
#include "wetgrain/model/contacts.hpp"
#include "wetgrain/model/particles.hpp"

namespace wetgrain {

struct SampleMeasures {
  BoundaryMeasures boundary;
  double coordination = 0.0;         // 2 x solid contacts / grains
  double kinetic_energy = 0.0;       // translational + rotational [J]
  double love_weber_p = 0.0;         // mean stress from the contact forces (sigma_xx + sigma_yy)/2 [Pa]
  double love_weber_xx = 0.0, love_weber_yy = 0.0, love_weber_xy = 0.0;  // [Pa]
  double negative_normal_fraction = 0.0;  // solid contacts whose total normal force is < 0
  // The same among the contacts the force pictures draw: |total force| above `drawn_fraction` of
  // the largest (the paper's Figure 13 draws those above 15 %).
  double negative_drawn_fraction = 0.0;
  int solid_contacts = 0;
  int menisci = 0;
  double mean_contact_force = 0.0;   // mean |total normal| over solid contacts [N]
  double water_volume = 0.0;         // sum of meniscus volumes [m^3]
};

// Bonds of the graph whose outer face is the boundary: solid contacts and menisci.
std::vector<std::pair<int, int>> bond_pairs(const std::vector<Contact>& contacts);
// The contact pairs whose discs overlap at the current positions (whose lenses the porosity takes
// off once).
std::vector<std::pair<int, int>> overlapping_pairs(const Particles& p, const std::vector<Contact>& contacts);

// Love-Weber: sigma = (1 / (A t)) sum over pairs of f (x) l, with f the total force of i on j
// (mechanical and capillary) and l the branch vector from i to j. In equilibrium under boundary
// tractions it equals the applied net stress exactly (the tractions' virial is -sigma A t).
SampleMeasures measure_sample(const Particles& particles, const std::vector<Contact>& contacts,
                              const Boundary& boundary, double thickness, double drawn_fraction = 0.15);

}  // namespace wetgrain
