#include "wetgrain/model/granular_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wetgrain {

void GranularModel::update_neighbours(bool force_rebuild) {
  if (!force_rebuild && neighbours.builds() > 0 && !neighbours.expired(particles.position)) return;
  if (skin <= 0.0) skin = 0.05 * particles.mean_diameter();
  const double reach = meniscus_reach(settings, particles.max_radius());
  neighbours.build(particles.position, particles.radius, reach, skin);
  refresh_contacts(contacts, neighbours);
}

void GranularModel::update_boundary() { boundary = outer_boundary(particles.position, bond_pairs(contacts)); }

void GranularModel::evaluate_explicit_forces(double dt) {
  explicit_contact_forces(particles, contacts, settings, dt, force, torque, events);
  if (apply_boundary_stress && stress.p != 0.0) {
    add_boundary_tractions(boundary, particles.position, stress.sigma_horizontal(),
                           stress.sigma_vertical(), thickness, force);
  }
  for (std::size_t k = 0; k < external_force.size() && k < force.size(); ++k) force[k] += external_force[k];
}

double GranularModel::unbalanced_force_ratio() const {
  double largest = 0.0, sum = 0.0;
  int n = 0;
  for (const Contact& c : contacts) {
    if (c.touching()) {
      sum += std::fabs(c.mechanical_normal()) + c.capillary_force;
      ++n;
    }
  }
  // Damping forces vanish at rest; what is left of `force` is the unbalanced part.
  for (std::size_t k = 0; k < force.size(); ++k) largest = std::max(largest, norm(force[k]));
  const double mean = n ? sum / n : 0.0;
  return mean > 0.0 ? largest / mean : (largest > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
}

}  // namespace wetgrain
