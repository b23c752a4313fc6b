#pragma once
// Shared set-ups of the system tests that drive a MechanicsSystem without a path: constant
// controls, and the two-grain problems with analytic solutions.
#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"

namespace wetgrain::testing {

inline Controls constant(double p, double suction, double friction) {
  Controls c;
  c.p = p;
  c.suction = suction;
  c.friction = friction;
  return c;
}

// Two dry grains of radius r approaching head-on at relative speed v0 from a gap gap0, no
// boundary stress (the impact tests).
inline GranularModel head_on_pair(const ContactParameters& law, double r, double gap0, double v0) {
  GranularModel m;
  m.particles.add({0, 0}, r, law.density);
  m.particles.add({2 * r + gap0, 0}, r, law.density);
  m.particles.velocity[0] = {0.5 * v0, 0};
  m.particles.velocity[1] = {-0.5 * v0, 0};
  m.settings.law = law;
  m.settings.water_mode = WaterMode::dry;
  m.apply_boundary_stress = false;
  return m;
}

// A dry grain of radius r pressed by n0 on a fixed (1e12 times heavier) one below it and pushed
// sideways along +x by ft, spinning not at all (inertia 1e12 times larger): its contact loaded
// on the virgin branch and its tangential spring carrying the push (the pair's tangent, with
// n = +y from grain 0 to 1, is t = -x, so T = K_S xi = -ft balances it). The stick/slip tests.
inline GranularModel pressed_pair(const ContactParameters& law, double r, double n0, double ft) {
  GranularModel m;
  m.particles.add({0, 0}, r, law.density);
  m.particles.add({0, 2 * r - n0 / law.normal_stiffness}, r, law.density);
  m.particles.mass[0] *= 1e12;
  m.particles.inertia[0] *= 1e12;
  m.particles.inertia[1] *= 1e12;  // no rolling
  m.settings.law = law;
  m.settings.water_mode = WaterMode::dry;
  m.apply_boundary_stress = false;
  m.external_force = {{0, 0}, {ft, -n0}};
  m.update_neighbours(true);
  Contact& c = m.contacts.front();
  c.max_overlap = n0 / law.normal_stiffness;
  c.tangential_displacement = -ft / law.tangential_stiffness;
  return m;
}

}  // namespace wetgrain::testing
