#include "wetgrain/integrators/explicit_scheme.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace wetgrain {

double critical_time_step(const Particles& p, const std::vector<Contact>& contacts,
                          const ContactParameters& law) {
  std::vector<int> count(p.size(), 0);
  for (const Contact& c : contacts) {
    if (c.touching()) {
      ++count[c.i];
      ++count[c.j];
    }
  }
  double omega2 = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double n = std::max(count[k], 1);
    const double translation = 2.0 * n * (law.unloading_stiffness + law.tangential_stiffness) / p.mass[k];
    const double rotation = 2.0 * n * law.tangential_stiffness * 2.0 * p.radius[k] * p.radius[k] / p.inertia[k];
    omega2 = std::max({omega2, translation, rotation});
  }
  return omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : INFINITY;
}

void ExplicitScheme::step(double t) {
  GranularModel& m = model_;
  Particles& p = m.particles;
  const int builds_before = m.neighbours.builds();
  m.update_neighbours();
  if (m.neighbours.builds() != builds_before || steps_ % boundary_refresh_interval == 0) m.update_boundary();
  m.evaluate_explicit_forces(dt_);
  double rmin = INFINITY;
  for (double r : p.radius) rmin = std::min(rmin, r);
  const double limit = 0.05 * rmin;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.velocity[k] += (dt_ / p.mass[k]) * m.force[k];
    p.spin[k] += dt_ / p.inertia[k] * m.torque[k];
    const Vec2 move = dt_ * p.velocity[k];
    if (!(norm(move) < limit) || !std::isfinite(p.spin[k])) {
      std::ostringstream msg;
      msg << "explicit scheme diverged at t = " << t << " s (step " << steps_ << ", dt = " << dt_
          << " s): grain " << k << " at (" << p.position[k].x << ", " << p.position[k].y
          << ") m would move " << norm(move) << " m in one step (limit " << limit
          << " m); velocity (" << p.velocity[k].x << ", " << p.velocity[k].y << ") m/s, spin " << p.spin[k] << " rad/s, force ("
          << m.force[k].x << ", " << m.force[k].y << ") N. The step is probably above the critical one ("
          << critical_time_step(p, m.contacts, m.settings.law) << " s).";
      throw BlowUp(msg.str());
    }
    p.position[k] += move;
    p.angle[k] += dt_ * p.spin[k];
  }
  ++steps_;
}

}  // namespace wetgrain
