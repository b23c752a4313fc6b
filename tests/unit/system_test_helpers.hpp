#pragma once
// Shared set-ups of the system tests that drive a MechanicsSystem without a path: constant
// controls, and the two-grain problems with analytic solutions.
#include <cmath>
#include <random>

#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/model/sample.hpp"

namespace wetgrain::testing {

// A sample of the repository (a path below its root) with the given grains, its menisci at a
// uniform suction (s_sat = 1 kPa), friction the material's, the boundary stress p, its neighbours
// and boundary built.
inline GranularModel repository_sample(const std::string& sample_path, const ContactParameters& law, double suction,
                                       double p) {
  const SampleFile sample = read_sample(std::string(WETGRAIN_SOURCE_DIR) + "/" + sample_path, law.density);
  GranularModel m;
  m.particles = sample.particles;
  m.contacts = sample.contacts;
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.saturation_suction = 1e3;
  m.thickness = m.particles.mean_diameter();
  m.settings.suction = suction;
  m.settings.friction = law.friction;
  m.stress.p = p;
  m.update_neighbours(true);
  m.update_boundary();
  return m;
}

// Every grain given a random velocity (each component within +-0.01 m/s) and spin (within
// +-300 rad/s), for the Jacobian checks that need the dashpots and the sliding directions
// exercised.
inline void random_motion(GranularModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t k = 0; k < m.particles.size(); ++k) {
    m.particles.velocity[k] = {0.01 * u(rng), 0.01 * u(rng)};
    m.particles.spin[k] = 300 * u(rng);
  }
}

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

// A ring of six touching grains of radius 20 um around one closed pore, a seventh grain at
// (seventh_x, 0) approaching grain 0 at 0.2 m/s, and ring grain 3 leaving at 3 m/s, fast enough
// to break its two menisci and open the pore; no damping, water at 90 kPa, pores built.
inline GranularModel leaving_ring(WaterMode mode, double seventh_x) {
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = law.global_rotational_damping = 0.0;
  const double r = 20e-6;
  GranularModel m;
  const double ring = 2.0 * r - 1e-9;
  for (int k = 0; k < 6; ++k) {
    const double a = k * constants::pi / 3.0;
    m.particles.add({ring * std::cos(a), ring * std::sin(a)}, r, law.density);
  }
  m.particles.add({seventh_x, 0.0}, r, law.density);
  m.particles.velocity[6] = {-0.2, 0.0};
  m.particles.velocity[3] = {-3.0, 0.0};
  m.settings.law = law;
  m.settings.water_mode = mode;
  m.settings.suction = 90e3;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  m.thickness = 2.0 * r;
  m.update_neighbours(true);
  m.update_boundary();
  m.evaluate_explicit_forces(0.0);
  m.initialise_liquid(90e3);
  m.initialise_pores(90e3);
  return m;
}

// The analytic undamped head-on impact of head_on_pair (gap0, v0): onset after free flight, the
// largest overlap a quarter period of K_N later (unloading), the loss after the unloading branch
// on K_D down to the plastic overlap and the flight apart; restitution sqrt(K_N / K_D).
struct ImpactTimes {
  double onset = 0.0, unloading = 0.0, loss = 0.0, separation_speed = 0.0;
};
inline ImpactTimes impact_times(const ContactParameters& law, double grain_mass, double gap0, double v0) {
  const double m_red = 0.5 * grain_mass;
  const double wn = std::sqrt(law.normal_stiffness / m_red), wd = std::sqrt(law.unloading_stiffness / m_red);
  const double d_max = v0 / wn, plastic = d_max * (1 - law.normal_stiffness / law.unloading_stiffness);
  ImpactTimes t;
  t.onset = gap0 / v0;
  t.unloading = t.onset + 0.5 * constants::pi / wn;
  t.separation_speed = (d_max - plastic) * wd;
  t.loss = t.unloading + 0.5 * constants::pi / wd + plastic / t.separation_speed;
  return t;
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
