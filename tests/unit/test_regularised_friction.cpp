// The regularised friction option of the implicit system (MechanicsSystem::set_friction_relaxation):
// the Jacobian against finite differences, and the viscoplastic return to the Coulomb limit on a
// grain made to slide by a falling friction coefficient.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/jacobian_check.hpp"
#include "wetgrain/system/mechanics_system.hpp"
#include "system_test_helpers.hpp"

using namespace wetgrain;

namespace {

Controls friction_only(double mu) {
  Controls c;
  c.friction = mu;
  return c;
}

}  // namespace

TEST_CASE("regularised friction: Jacobian matches finite differences on and past the limit", "[cvode][jacobian]") {
  // (Half the trials also read the normal law's branch from the state: cvode.normal_branch.)
  const ContactParameters law = ContactParameters::stiff();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 4; ++trial) {
    GranularModel m;
    m.particles.add({0, 0}, 20e-6, law.density);
    m.particles.add({39.9e-6, 1e-6}, 20e-6, law.density);
    m.particles.add({20e-6, 29.9e-6}, 15e-6, law.density);
    m.particles.add({-34.9e-6, 0.5e-6}, 15e-6, law.density);
    testing::random_motion(m, rng);
    m.settings.law = law;
    m.settings.water_mode = WaterMode::dry;
    m.apply_boundary_stress = false;
    m.update_neighbours(true);
    for (Contact& c : m.contacts) c.max_overlap = 0.1e-6 * (1 + 0.5 * u(rng));
    MechanicsSystem system(m, [](double) { return friction_only(0.5); }, 1e-12);
    system.set_friction_relaxation(1e-9);
    system.set_normal_branch_by_state(trial % 2 == 0);  // and the normal law's branch from the state
    // Springs inside and beyond the limit mu K_N delta (about 2.5e-8 m of xi for these overlaps).
    std::vector<double> y(system.size());
    system.state(y.data());
    for (int i = 0; i < system.size(); ++i) {
      if (system.entry_name(i).find(": xi ") != std::string::npos) y[i] = 6e-8 * u(rng);
    }
    // Keep delta_max 2e-9 m off the overlap (either side), away from the branch's kink: the
    // finite differences' steps (~1e-12 m) must not straddle it.
    for (std::size_t q = 0; q < m.contacts.size(); ++q) {
      const Contact& c = m.contacts[q];
      if (!c.contact_mode) continue;
      for (int i = 0; i < system.size(); ++i) {
        const std::string name = system.entry_name(i);
        if (name.find("pair " + std::to_string(c.i) + "-" + std::to_string(c.j) + ": delta_max") == 0) {
          y[i] = -c.gap + (q % 2 == 0 ? 2e-9 : -2e-9);
        }
      }
    }
    const JacobianComparison cmp = compare_jacobian(system, 0.0, y);
    INFO("trial " << trial << ": worst " << system.entry_name(cmp.worst.row) << " / " << system.entry_name(cmp.worst.column));
    // 1e-6 relative, with the finite difference's own error accounted for by the comparison.
    CHECK(cmp.max_relative_error < 1e-6);
    CHECK(cmp.outside_pattern.empty());
  }
}

TEST_CASE("regularised friction: the spring returns to mu N plus K_S tau |v_t| while sliding, without events", "[cvode]") {
  // The setup of the stick -> slip event test: a grain pressed on a fixed one by N0 and pushed
  // sideways by F_t, with mu falling. Before mu N0 reaches F_t nothing moves; after, the grain
  // slides and the tangential force is held at the viscoplastic balance
  // |T| = mu(t) N0 + K_S tau |v_t| (tau = 1e-9 s, far below the time scales of mu and v).
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, n0 = 2e-4, ft = 0.3 * n0, mu0 = 0.5, rate = 1e4, tau = 1e-9;
  GranularModel m = testing::pressed_pair(law, r, n0, ft);
  MechanicsSystem system(m, [&](double t) { return friction_only(mu0 - rate * t); }, 1e-15);
  system.set_friction_relaxation(tau);
  CvodeOptions options;
  options.rtol = 1e-10;
  CvodeIntegrator cvode(system, options);
  const double t_slip = (mu0 - ft / n0) / rate;
  cvode.advance_to(0.9 * t_slip);
  CHECK(std::fabs(m.particles.velocity[1].x) < 1e-9);  // still stuck (m/s)
  // Shortly after the slip: the grain has moved little, so the contact normal has hardly turned
  // (later the grain rolls over its neighbour's curve and N changes with it).
  cvode.advance_to(1.05 * t_slip);
  CHECK(system.event_counts().slips == 0);
  const double v = m.particles.velocity[1].x;
  REQUIRE(v > 1e-3);  // sliding along +x
  const double mu = mu0 - rate * 1.05 * t_slip;
  const Contact& now = m.contacts.front();  // (the system rebuilt the contact list)
  const double spring = std::fabs(now.tangential_force);  // spring and dashpot
  const double normal = now.spring_force;
  // Quasi-steady return: the excess e = |T| - mu N obeys de/dt = K_S v + eta_S dv/dt - d(mu N)/dt
  // - e / tau, so e = tau (K_S v + eta_S dv/dt + rate N) + O(tau^2 K_S dv/dt); the tolerance, 2e-5
  // of mu N, covers the tau^2 term (dv/dt from the grain's equation of motion) and CVODE's.
  // the grain's acceleration along x from its equation of motion (push, friction, global damping)
  const double a = (ft - spring - law.global_damping * v) / m.particles.mass[1];
  const double excess = tau * (law.tangential_stiffness * v + law.tangential_damping * a + rate * normal);
  INFO("spring " << spring << " mu N " << mu * normal << " excess " << excess << " a " << a);
  CHECK(std::fabs(spring - mu * normal - excess) < 2e-5 * mu * normal);
  // The excess is well above the tolerance, so the check tells this balance from plain Coulomb.
  CHECK(excess > 10 * 2e-5 * mu * normal);
}

TEST_CASE("normal branch from the state: an undamped impact still restitutes sqrt(K_N/K_D)", "[cvode]") {
  // The impact test of the event mode (test_mechanics_system.cpp) with the loading/unloading
  // switch left to error control: no unloading event, the same rebound. Tolerance: 1e-6 on the
  // restitution (1e-7 with the event; the kink at the largest overlap costs error control some
  // accuracy; measured below).
  ContactParameters law = ContactParameters::stiff();
  law.normal_damping = law.tangential_damping = law.global_damping = law.global_rotational_damping = 0.0;
  const double r = 20e-6, gap0 = 1e-8, v0 = 0.01;
  GranularModel m = testing::head_on_pair(law, r, gap0, v0);
  MechanicsSystem system(m, [](double) { return friction_only(0.5); }, 1e-19);
  system.set_normal_branch_by_state(true);
  CvodeOptions options;
  options.rtol = 1e-10;
  CvodeIntegrator cvode(system, options);
  const double t_loss = testing::impact_times(law, m.particles.mass[0], gap0, v0).loss;
  cvode.advance_to(1.5 * t_loss);
  CHECK(system.event_counts().unloadings == 0);
  CHECK(system.event_counts().contact_losses == 1);
  CHECK(system.event_counts().last_loss == Approx(t_loss).epsilon(1e-6));
  const std::vector<double> y = cvode.state();
  const double v_after = y[6 + 3] - y[3];
  INFO("restitution error " << v_after / v0 / std::sqrt(law.normal_stiffness / law.unloading_stiffness) - 1);
  CHECK(v_after / v0 == Approx(std::sqrt(law.normal_stiffness / law.unloading_stiffness)).epsilon(1e-6));
}
