#pragma once
// Shared set-ups of the system tests that drive a MechanicsSystem without a path: constant
// controls, and the two-grain problems with analytic solutions.
#include <cmath>

#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"

namespace wetgrain::testing {

// Seven grains: a centre and a ring of six, all touching (1 nm overlap), at rest, with water
// (liquid or full mode) at 90 kPa and their pores built: six closed pores.
inline GranularModel hexagon(WaterMode mode) {
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, d = 2.0 * r - 1e-9;
  GranularModel m;
  m.particles.add({0.0, 0.0}, r, law.density);
  for (int k = 0; k < 6; ++k) {
    const double a = k * constants::pi / 3.0;
    m.particles.add({d * std::cos(a), d * std::sin(a)}, r, law.density);
  }
  m.settings.law = law;
  m.settings.water_mode = mode;
  m.settings.suction = 90e3;
  m.settings.saturation_suction = 1e3;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  m.thickness = 2.0 * r;
  m.update_neighbours(true);
  m.evaluate_explicit_forces(0.0);
  m.update_boundary();  // from the bonds the evaluation found
  m.initialise_liquid(90e3);
  m.initialise_pores(90e3);
  return m;
}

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
