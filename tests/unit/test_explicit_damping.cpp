// The explicit scheme's quasi-static options (ExplicitOptions): Cundall's local non-viscous damping
// and density scaling, on a one-grain oscillator: a grain pressed by a constant external force
// against a grain 1e12 times heavier (a wall), on the elastic normal spring (K_D = K_N), without
// any dashpot. About the equilibrium overlap d0 = F / K_N it is a linear oscillator of
// w = sqrt(K_N / m).
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/model/granular_model.hpp"

using namespace wetgrain;

namespace {

constexpr double radius = 20e-6;
constexpr double push = 1e-4;  // N: d0 = push / K_N ~ 1e-8 m

ContactParameters elastic_undamped() {
  ContactParameters law = ContactParameters::stiff();
  law.unloading_stiffness = law.normal_stiffness;
  law.normal_damping = law.tangential_damping = 0.0;
  law.global_damping = law.global_rotational_damping = 0.0;
  return law;
}

// Grain 0 is the wall; grain 1 starts at overlap d0 + offset, at rest.
GranularModel oscillator(const ContactParameters& law, double offset) {
  const double d0 = push / law.normal_stiffness;
  GranularModel m;
  m.particles.add({0.0, 0.0}, radius, 1e12 * law.density);
  m.particles.add({2 * radius - d0 - offset, 0.0}, radius, law.density);
  m.settings.law = law;
  m.settings.water_mode = WaterMode::dry;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  m.external_force = {{push, 0.0}, {-push, 0.0}};
  m.update_neighbours(true);
  return m;
}

double omega(const GranularModel& m, const ContactParameters& law) { return std::sqrt(law.normal_stiffness / m.particles.mass[1]); }

double overlap(const GranularModel& m) {
  return 2 * radius - norm(m.particles.position[1] - m.particles.position[0]);
}

// The kinetic-energy peaks of grain 1 (one per half cycle, at the equilibrium crossings).
std::vector<double> energy_peaks(GranularModel& m, ExplicitScheme& scheme, int steps) {
  std::vector<double> peaks;
  double previous = 0.0, before = 0.0;
  for (int k = 0; k < steps; ++k) {
    scheme.step(k * scheme.time_step());
    const double v = m.particles.velocity[1].x;
    const double e = 0.5 * m.particles.mass[1] * v * v;
    if (k >= 2 && previous > before && previous >= e) peaks.push_back(previous);
    before = previous;
    previous = e;
  }
  return peaks;
}

}  // namespace

TEST_CASE("local damping keeps (1 - alpha)/(1 + alpha) of an oscillator's energy per half cycle", "[explicit_damping]") {
  // Moving towards equilibrium the damped force is (1 - alpha) K x, moving away (1 + alpha) K x:
  // the kinetic energy at successive equilibrium crossings falls by (1 - alpha)/(1 + alpha).
  const ContactParameters law = elastic_undamped();
  const double d0 = push / law.normal_stiffness;
  for (double alpha : {0.0, 0.1, 0.3}) {
    GranularModel m = oscillator(law, 0.5 * d0);  // stays in contact: amplitude below d0
    const double dt = 2 * constants::pi / omega(m, law) / 2000;  // 2000 steps per period
    ExplicitOptions options;
    options.local_damping = alpha;
    ExplicitScheme scheme(m, dt, options);
    const std::vector<double> peaks = energy_peaks(m, scheme, 6000);  // 3 periods: 6 peaks
    REQUIRE(peaks.size() >= 5);
    INFO("alpha = " << alpha);
    for (std::size_t k = 1; k < peaks.size(); ++k) {
      // Peaks sampled every step miss the true maximum by ~(w dt)^2 / 8 = 1e-6 relative; the sign
      // of the velocity is taken half a step late at the turning points, an O(w dt) = 3e-3 effect
      // on the half-cycle's work: 1e-2 relative covers both.
      CHECK(peaks[k] / peaks[k - 1] == Approx((1 - alpha) / (1 + alpha)).epsilon(1e-2));
    }
  }
}

TEST_CASE("density scaling raises the critical step by sqrt(f)", "[explicit_damping]") {
  const ContactParameters law = elastic_undamped();
  const double d0 = push / law.normal_stiffness;
  const double f = 16.0;
  {
    // The estimate: Gershgorin bounds on springs alone scale exactly with sqrt(mass).
    const GranularModel m = oscillator(law, 0.0);
    const double base = critical_time_step(m.particles, m.contacts, law, 1, 1.0);
    CHECK(critical_time_step(m.particles, m.contacts, law, 1, f) / base == Approx(std::sqrt(f)).epsilon(1e-12));
  }
  // The true limit: central differences on x'' = -w^2 x are stable for w dt < 2. With f = 16 the
  // limit is 2 sqrt(f) / w = 8 / w: 0.95 of it stays bounded (the leapfrog amplitude of x is at
  // most A / sqrt(1 - (w dt / 2)^2) ~ 3.2 A), 1.05 of it grows (|lambda| = 1.37 per step).
  // Without scaling, 0.95 of the scaled limit is 3.8 times the limit and grows at once.
  // Amplitude A = 1e-3 d0: the contact never opens before the growth is seen (100 A).
  auto largest_deviation = [&](double dt_over_limit, double scale) {
    GranularModel m = oscillator(law, 1e-3 * d0);
    const double dt = dt_over_limit * 2 * std::sqrt(f) / omega(m, law);
    ExplicitOptions options;
    options.density_scaling = scale;
    ExplicitScheme scheme(m, dt, options);
    double worst = 0.0;
    for (int k = 0; k < 400; ++k) {
      scheme.step(k * dt);
      worst = std::max(worst, std::fabs(overlap(m) - d0) / (1e-3 * d0));
      if (worst > 100.0) break;
    }
    return worst;
  };
  CHECK(largest_deviation(0.95, f) < 4.0);
  CHECK(largest_deviation(1.05, f) > 100.0);
  CHECK(largest_deviation(0.95, 1.0) > 100.0);
}

TEST_CASE("density scaling and local damping leave a static equilibrium unchanged", "[explicit_damping]") {
  // The forces do not depend on the inertia: every run comes to rest at the overlap F / K_N.
  const ContactParameters law = elastic_undamped();
  const double d0 = push / law.normal_stiffness;
  for (double f : {1.0, 100.0}) {
    GranularModel m = oscillator(law, 0.5 * d0);
    ExplicitOptions options;
    options.density_scaling = f;
    options.local_damping = 0.7;  // keeps 0.18 of the energy per half cycle, whatever f
    const double dt = 0.1 * 2 * std::sqrt(f) / omega(m, law);  // 31 steps per period at any f
    ExplicitScheme scheme(m, dt, options);
    for (int k = 0; k < 3000; ++k) scheme.step(k * dt);  // ~100 periods: e^-170 of the energy
    INFO("f = " << f);
    // Rest at rounding: the overlap is a difference of ~4e-5 m positions, 1e-20 m apart.
    CHECK(overlap(m) == Approx(d0).epsilon(1e-9));
    CHECK(std::fabs(m.particles.velocity[1].x) < 1e-12);
  }
}
