// The contact law and the explicit scheme against analytic solutions (docs/theory/mechanics.md, "The contact law" and "The explicit scheme").
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "system_test_helpers.hpp"

using namespace wetgrain;

namespace {

ContactParameters undamped(ContactParameters law) {
  law.normal_damping = law.tangential_damping = 0.0;
  law.global_damping = law.global_rotational_damping = 0.0;
  return law;
}

// testing::head_on_pair with water, the law's friction and the neighbour list built.
GranularModel two_grains(double r, double gap, double approach_speed, const ContactParameters& law,
                         WaterMode mode = WaterMode::dry, double suction = 0.0) {
  GranularModel m = testing::head_on_pair(law, r, gap, approach_speed);
  m.settings.water_mode = mode;
  m.settings.suction = suction;
  m.settings.friction = law.friction;
  m.update_neighbours(true);
  return m;
}

// Runs until the grains separate again (or a time limit); returns the relative normal speed.
double separation_speed(GranularModel& m, double dt, double t_end, double* max_overlap = nullptr) {
  ExplicitScheme scheme(m, dt);
  double t = 0.0, deepest = 0.0;
  bool touched = false;
  while (t < t_end) {
    scheme.step(t);
    t += dt;
    const double gap = norm(m.particles.position[1] - m.particles.position[0]) - 2 * m.particles.radius[0];
    if (gap < 0) touched = true;
    deepest = std::max(deepest, -gap);
    if (touched && gap > 0) break;
  }
  if (max_overlap) *max_overlap = deepest;
  return m.particles.velocity[1].x - m.particles.velocity[0].x;
}

}  // namespace

TEST_CASE("normal impact without damping: the K_N/K_D loop returns K_N/K_D of the energy", "[mechanics]") {
  // Loading on K_N stores 1/2 K_N d^2; unloading on K_D from the plastic offset returns
  // 1/2 K_N^2 d^2 / K_D: restitution e = sqrt(K_N / K_D) = 1/sqrt(2) for Table III.
  const ContactParameters law = undamped(ContactParameters::stiff());
  const double v0 = 0.01, r = 20e-6;
  GranularModel m = two_grains(r, 1e-9, v0, law);
  const double m_red = 0.5 * m.particles.mass[0];
  const double dt = 1e-10;  // ~1/600 of the contact's period: O(dt) error ~ 1e-3
  double deepest = 0.0;
  const double v1 = separation_speed(m, dt, 1e-5, &deepest);
  CHECK(v1 / v0 == Approx(std::sqrt(law.normal_stiffness / law.unloading_stiffness)).epsilon(3e-3));
  // Largest overlap: energy balance on the loading branch, 1/2 m_red v0^2 = 1/2 K_N d^2.
  CHECK(deepest == Approx(v0 * std::sqrt(m_red / law.normal_stiffness)).epsilon(3e-3));
  // Dissipated energy: 1/2 m_red v0^2 (1 - K_N/K_D).
  const double lost = 0.5 * m_red * (v0 * v0 - v1 * v1);
  CHECK(lost == Approx(0.5 * m_red * v0 * v0 * (1 - law.normal_stiffness / law.unloading_stiffness)).epsilon(5e-3));
}

TEST_CASE("normal impact with the dashpot matches the damped-oscillator solution", "[mechanics]") {
  // Loading: m d'' = -K_N d - eta d', d(0) = 0, d'(0) = v0, with roots l+- of m l^2 + eta l + K_N:
  // d(t) = v0 (e^{l+ t} - e^{l- t}) / (l+ - l-) (complex roots: the underdamped sine), largest at
  // t_m where d' = 0. Table III's eta_N is overdamped for a 40 um pair (zeta = 1.49); a third of
  // it is underdamped: both regimes.
  for (double fraction : {1.0, 0.3}) {
    ContactParameters law = undamped(ContactParameters::stiff());
    law.normal_damping = fraction * ContactParameters::stiff().normal_damping;
    const double v0 = 0.01, r = 20e-6;
    GranularModel m = two_grains(r, 1e-9, v0, law);
    const double m_red = 0.5 * m.particles.mass[0];
    const double w0 = std::sqrt(law.normal_stiffness / m_red);
    const double zeta = law.normal_damping / (2 * std::sqrt(law.normal_stiffness * m_red));
    double d_max = 0.0;
    if (zeta > 1.0) {
      const double lp = w0 * (-zeta + std::sqrt(zeta * zeta - 1)), lm = w0 * (-zeta - std::sqrt(zeta * zeta - 1));
      const double t_m = std::log(lm / lp) / (lp - lm);
      d_max = v0 * (std::exp(lp * t_m) - std::exp(lm * t_m)) / (lp - lm);
    } else {
      const double w = w0 * std::sqrt(1 - zeta * zeta);
      const double t_m = std::atan2(w, zeta * w0) / w;
      d_max = v0 / w * std::exp(-zeta * w0 * t_m) * std::sin(w * t_m);
    }
    INFO("zeta = " << zeta);
    double deepest = 0.0;
    const double v1 = separation_speed(m, 1e-10, 2e-6, &deepest);
    // The dashpot sees the half-step velocity: an O(dt w0) = 1e-3 error.
    CHECK(deepest == Approx(d_max).epsilon(5e-3));
    CHECK(v1 < v0 * std::sqrt(law.normal_stiffness / law.unloading_stiffness));  // more is lost
  }
}

TEST_CASE("a grain pushed along a fixed one slides at mu N (eq 15)", "[mechanics]") {
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = 1e-3;  // settle quickly
  GranularModel m;
  const double r = 20e-6;
  m.particles.add({0, 0}, r, law.density);
  m.particles.add({0, 2 * r - 1e-8}, r, law.density);
  m.particles.mass[0] *= 1e12;  // a fixed grain: its motion is negligible
  m.particles.inertia[0] *= 1e12;
  m.particles.inertia[1] *= 1e12;  // no rolling: a sphere pushed at its centre would roll off
  m.settings.law = law;
  m.settings.water_mode = WaterMode::dry;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  const double normal_push = 2e-4;  // N, towards grain 0
  m.external_force = {{0, 0}, {0, -normal_push}};
  m.update_neighbours(true);
  ExplicitScheme scheme(m, 2e-9);
  double t = 0;
  for (int k = 0; k < 20000; ++k, t += 2e-9) scheme.step(t);  // settle under the normal load
  // A tangential push below the limit: sticks. Above: slides with T = mu N.
  for (double ratio : {0.3, 1.5}) {
    m.external_force[1].x = ratio * law.friction * normal_push;
    m.particles.spin[1] = 0;
    for (int k = 0; k < 20000; ++k, t += 2e-9) scheme.step(t);
    const Contact& c = m.contacts.front();
    if (ratio < 1) {
      // at rest: the spring carries the normal push, the tangential spring the tangential push
      CHECK(c.spring_force == Approx(normal_push).epsilon(1e-3));
      // the contact normal tilts by ~xi/R as the spring stretches: a few 1e-3 of projection
      CHECK(std::fabs(c.tangential_force) == Approx(ratio * law.friction * normal_push).epsilon(5e-3));
      CHECK_FALSE(c.sliding);
      CHECK(std::fabs(c.tangential_force) < law.friction * c.spring_force);
    } else {
      CHECK(c.sliding);
      CHECK(std::fabs(c.tangential_force) == Approx(law.friction * c.spring_force).epsilon(1e-12));
    }
  }
}

TEST_CASE("two grains held by a meniscus settle where spring and capillary force balance", "[mechanics]") {
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, s = 90e3;
  GranularModel m = two_grains(r, 0.0, 0.0, law, WaterMode::uniform, s);
  ExplicitScheme scheme(m, 5e-9);
  double t = 0.0;
  for (int k = 0; k < 40000; ++k, t += 5e-9) scheme.step(t);
  const Contact& c = m.contacts.front();
  REQUIRE(c.has_meniscus);
  const double overlap = -c.gap;
  // Equilibrium on the branch the contact ended on: K_D (d - d_max (1 - K_N/K_D)) or K_N d
  // equals the capillary force of a bridge at gap -d (solved independently here).
  capillary::PairGeometry g;
  g.r1 = g.r2 = r;
  g.gap = -overlap;
  const double capillary = capillary::toroidal_from_suction(g, s).force;
  CHECK(normal_spring_force(law, overlap, c.max_overlap) == Approx(capillary).epsilon(1e-6));
  CHECK(c.total_normal() == Approx(0.0).margin(1e-6 * capillary));
  // The overlap is of the expected size: F_cap / K_D < d < F_cap / K_N.
  CHECK(overlap > 0.9 * capillary / law.unloading_stiffness);
  CHECK(overlap < 1.1 * capillary / law.normal_stiffness + 1e-15);
}

TEST_CASE("linear momentum is conserved without global damping or boundary", "[mechanics]") {
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = law.global_rotational_damping = 0.0;
  GranularModel m;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 6; ++a) {
    for (int b = 0; b < 6; ++b) {
      const int id = m.particles.add({a * 40.2e-6 + u(rng) * 1e-7, b * 40.2e-6}, (a + b) % 3 == 0 ? 20e-6 : 19.8e-6, law.density);
      m.particles.velocity[id] = {0.1 * u(rng), 0.1 * u(rng)};
      m.particles.spin[id] = 500 * u(rng);
    }
  }
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.suction = 50e3;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  m.update_neighbours(true);
  auto momentum = [&] {
    Vec2 total;
    for (std::size_t k = 0; k < m.particles.size(); ++k) total += m.particles.mass[k] * m.particles.velocity[k];
    return total;
  };
  double scale = 0;
  for (std::size_t k = 0; k < m.particles.size(); ++k) scale += m.particles.mass[k] * norm(m.particles.velocity[k]);
  const Vec2 before = momentum();
  ExplicitScheme scheme(m, 5e-9);
  for (int k = 0; k < 5000; ++k) scheme.step(k * 5e-9);
  CHECK(m.events.contacts_made > 0);
  const Vec2 after = momentum();
  // Pair forces cancel to rounding: 5000 steps x 1e-16 relative.
  CHECK(norm(after - before) < 1e-11 * scale);
}

TEST_CASE("the critical step: springs alone, and the dashpots that govern Table III", "[mechanics]") {
  const ContactParameters law = ContactParameters::stiff();
  GranularModel m = two_grains(15e-6, -1e-7, 0.0, law);
  // Springs alone: the ~6e-8 s of docs/theory/mechanics.md, "The explicit scheme" (Critical step), for a 30 um pair on K_D (reduced mass m/2); the bound adds
  // K_S, so a little below.
  const double springs = critical_time_step(m.particles, m.contacts, undamped(law));
  CHECK(springs == Approx(6e-8).epsilon(0.15));
  // With Table III's dashpots the damping bound dt < 2m/c governs and is several times smaller.
  const double damped = critical_time_step(m.particles, m.contacts, law);
  CHECK(damped < 0.5 * springs);
}

TEST_CASE("an explicit step far above the critical one is reported, not a NaN", "[mechanics]") {
  ContactParameters law = ContactParameters::stiff();
  GranularModel m = two_grains(15e-6, -1e-8, 0.0, law);
  m.external_force = {{2e-4, 0.0}, {-2e-4, 0.0}};  // keeps the pair pressed together
  const double critical = critical_time_step(m.particles, m.contacts, law);
  // Twelve times the (conservative, Gershgorin) bound diverges within a few steps. Between about
  // 4x and 8x this pair rattles in a bounded way instead, which the displacement check does not
  // flag: the stability study measures that regime by its energy.
  ExplicitScheme scheme(m, 12 * critical);
  bool blew_up = false;
  try {
    for (int k = 0; k < 100000; ++k) scheme.step(k * 12 * critical);
  } catch (const BlowUp& e) {
    blew_up = true;
    const std::string what = e.what();
    CHECK(what.find("grain") != std::string::npos);
    CHECK(what.find("critical") != std::string::npos);
    CHECK(what.find("nan") == std::string::npos);
  }
  CHECK(blew_up);
  // And at half the critical step the same pair settles.
  GranularModel calm = two_grains(15e-6, -1e-8, 0.0, law);
  calm.external_force = m.external_force;
  ExplicitScheme stable(calm, 0.5 * critical);
  CHECK_NOTHROW([&] { for (int k = 0; k < 20000; ++k) stable.step(k * 0.5 * critical); }());
  CHECK(calm.contacts.front().spring_force == Approx(2e-4).epsilon(1e-3));
}
