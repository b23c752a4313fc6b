#include "wetgrain/integrators/explicit_scheme.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "wetgrain/model/contact_law.hpp"

namespace wetgrain {

double critical_time_step(const Particles& p, const std::vector<Contact>& contacts,
                          const ContactParameters& law, int assumed_contacts, double mass_scale) {
  std::vector<int> count(p.size(), 0);
  for (const Contact& c : contacts) {
    if (c.touching()) {
      ++count[c.i];
      ++count[c.j];
    }
  }
  // Central differences with the damping force at the lagged half-step velocity are stable for
  // (w dt)^2 + 4 zeta (w dt) < 4, i.e. dt < (2/w)(sqrt(1 + zeta^2) - zeta), zeta = c / (2 m w).
  // w^2 and c/m are bounded by Gershgorin row sums (diagonal plus coupling: twice the diagonal).
  auto stable = [](double omega2, double damping_rate) {
    const double omega = std::sqrt(omega2);
    const double zeta = damping_rate / (2.0 * omega);
    return 2.0 / omega * (std::sqrt(1.0 + zeta * zeta) - zeta);
  };
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double n = std::max(count[k], std::max(assumed_contacts, 1));
    const double m = mass_scale * p.mass[k], r2 = p.radius[k] * p.radius[k], inertia = mass_scale * p.inertia[k];
    // Global damping is centred in the update (unconditionally stable): it does not enter.
    const double translation = stable(2.0 * n * (law.unloading_stiffness + law.tangential_stiffness) / m,
                                      2.0 * n * (law.normal_damping + law.tangential_damping) / m);
    // Rotation: a tangential spring of lever r on both grains, 2 x 2 r^2 K_S per contact.
    const double rotation = stable(4.0 * n * law.tangential_stiffness * r2 / inertia,
                                   4.0 * n * law.tangential_damping * r2 / inertia);
    dt = std::min({dt, translation, rotation});
  }
  return dt;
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
  const contact_law::GlobalDamping damping = contact_law::GlobalDamping::of(m.settings.law);
  const double scale = options_.density_scaling, alpha = options_.local_damping;
  // Cundall's damping of one component: F - alpha |F| sign(v_mid), v_mid the mid-step velocity.
  auto cundall = [&](double f, double v_half, double inv_mass) {
    const double v_mid = v_half + 0.5 * dt_ * f * inv_mass;
    return v_mid > 0.0 ? f - alpha * std::fabs(f) : v_mid < 0.0 ? f + alpha * std::fabs(f) : f;
  };
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double mass = scale * p.mass[k], inertia = scale * p.inertia[k];
    Vec2 force = m.force[k];
    double torque = m.torque[k];
    if (alpha > 0.0) {
      force = {cundall(force.x, p.velocity[k].x, 1.0 / mass), cundall(force.y, p.velocity[k].y, 1.0 / mass)};
      torque = cundall(torque, p.spin[k], 1.0 / inertia);
    }
    // Global damping in centred form (contact_law::GlobalDamping): stable at any dt.
    p.velocity[k] = damping.centred_velocity(p.velocity[k], force, dt_, mass);
    p.spin[k] = damping.centred_spin(p.spin[k], torque, dt_, inertia);
    const Vec2 move = dt_ * p.velocity[k];
    if (!(norm(move) < limit) || !std::isfinite(p.spin[k])) {
      std::ostringstream msg;
      msg << "explicit scheme diverged at t = " << t << " s (step " << steps_ << ", dt = " << dt_
          << " s): grain " << k << " at (" << p.position[k].x << ", " << p.position[k].y
          << ") m would move " << norm(move) << " m in one step (limit " << limit
          << " m); velocity (" << p.velocity[k].x << ", " << p.velocity[k].y << ") m/s, spin " << p.spin[k] << " rad/s, force ("
          << m.force[k].x << ", " << m.force[k].y << ") N. The step is probably above the critical one ("
          << (reported_critical_step > 0.0 ? reported_critical_step : critical_time_step(p, m.contacts, m.settings.law, 1, scale))
          << " s" << (reported_critical_step > 0.0 ? ", the estimate given at the start" : "") << ").";
      throw BlowUp(msg.str());
    }
    p.position[k] += move;
    p.angle[k] += dt_ * p.spin[k];
  }
  ++steps_;
}

}  // namespace wetgrain
