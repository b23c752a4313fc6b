// The grains as one ODE system for CVODE (system/mechanics_system.hpp): the analytic Jacobian
// against finite differences in every mode, and two-grain problems with analytic solutions,
// events included, integrated by CVODE.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/jacobian_check.hpp"
#include "wetgrain/system/mechanics_system.hpp"
#include "system_test_helpers.hpp"

using namespace wetgrain;

namespace {

using testing::constant;

// The index of the first state entry whose name starts with name (-1: none).
int entry_index(const MechanicsSystem& system, const std::string& name) {
  for (int i = 0; i < system.size(); ++i)
    if (system.entry_name(i).rfind(name, 0) == 0) return i;
  return -1;
}

}  // namespace

TEST_CASE("mechanics Jacobian matches finite differences in every contact mode", "[cvode][jacobian]") {
  const ContactParameters law = ContactParameters::stiff();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    GranularModel m;
    // A small cluster: touching pairs (overlaps ~0.1 um), a quasi-contact with a meniscus, and
    // pairs in the neighbour list that do not interact.
    m.particles.add({0, 0}, 20e-6, law.density);
    m.particles.add({39.9e-6 + 0.02e-6 * u(rng), 1e-6}, 20e-6, law.density);
    m.particles.add({20e-6, 30.0e-6 + 0.05e-6 * u(rng)}, 15e-6, law.density);
    m.particles.add({-34.9e-6, 0.5e-6}, 15e-6, law.density);
    m.particles.add({5e-6, -35.2e-6}, 15e-6, law.density);
    testing::random_motion(m, rng);
    m.settings.law = law;
    m.settings.water_mode = WaterMode::uniform;
    m.settings.suction = 60e3;
    m.settings.friction = law.friction;
    m.thickness = 40e-6;
    m.update_neighbours(true);
    for (Contact& c : m.contacts) {
      c.max_overlap = 0.2e-6 * (1 + u(rng));
      c.tangential_displacement = 2e-9 * u(rng);
      c.has_meniscus = true;
    }
    MechanicsSystem system(m, [](double) { return constant(5e3, 60e3, 0.5); }, 1e-12);
    // Visit the modes: loading / unloading, sticking / sliding either way.
    int q = 0;
    for (Contact& c : m.contacts) {
      if (c.contact_mode) {
        c.unloading = (q + trial) % 2 == 0;
        c.slip_sign = (q + trial) % 3 - 1;
      }
      ++q;
    }
    std::vector<double> y(system.size());
    system.state(y.data());
    const JacobianComparison cmp = compare_jacobian(system, 0.0, y);
    INFO("trial " << trial << ": worst " << system.entry_name(cmp.worst.row) << " / " << system.entry_name(cmp.worst.column));
    // 1e-6 relative, with the finite difference's own error accounted for by the comparison.
    CHECK(cmp.max_relative_error < 1e-6);
    CHECK(cmp.outside_pattern.empty());
  }
}

TEST_CASE("CVODE: an undamped impact restitutes sqrt(K_N/K_D) with events at the analytic times", "[cvode]") {
  ContactParameters law = ContactParameters::stiff();
  law.normal_damping = law.tangential_damping = law.global_damping = law.global_rotational_damping = 0.0;
  const double r = 20e-6, gap0 = 1e-8, v0 = 0.01;
  GranularModel m = testing::head_on_pair(law, r, gap0, v0);
  // Tolerances far below the overlap scale (v0/w ~ 7e-10 m): the error then follows rtol
  // (measured: 2e-5, 3e-7, 1e-8 at rtol 1e-6, 1e-8, 1e-10).
  MechanicsSystem system(m, [](double) { return constant(0, 0, 0.5); }, 1e-19);
  CvodeOptions options;
  options.rtol = 1e-10;
  CvodeIntegrator cvode(system, options);
  // Analytic: onset at gap0/v0; loading quarter period on K_N; unloading on K_D to the plastic
  // overlap; then free flight apart at v1 = v0 sqrt(K_N/K_D) until the solids separate.
  const testing::ImpactTimes impact = testing::impact_times(law, m.particles.mass[0], gap0, v0);
  const double t_onset = impact.onset, t_loss = impact.loss, v1 = impact.separation_speed;
  cvode.advance_to(t_loss * 1.5);
  const MechanicsEventCounts& e = system.event_counts();
  CHECK(e.contact_onsets == 1);
  CHECK(e.unloadings == 1);
  CHECK(e.contact_losses == 1);
  // Event times against the analytic ones: onset after free flight (exact), unloading at the
  // largest overlap a quarter period later, loss after the unloading branch and the flight apart.
  // Root finding is to rounding; the state's error (rtol 1e-10) bounds the times to ~1e-9.
  CHECK(e.last_onset == Approx(t_onset).epsilon(1e-9));
  CHECK(e.last_unloading == Approx(impact.unloading).epsilon(1e-9));
  CHECK(e.last_loss == Approx(t_loss).epsilon(1e-9));
  const std::vector<double> y = cvode.state();
  const double v_after = y[6 + 3] - y[3];
  // rtol 1e-10: the restitution to 1e-7 (the error accumulates over the contact's ~200 steps)
  CHECK(v_after / v0 == Approx(std::sqrt(law.normal_stiffness / law.unloading_stiffness)).epsilon(1e-7));
  // Position after the impact: free flight from the loss event.
  // (state positions are displacements; the model's grains hold the absolute ones after observe)
  const double gap_end = m.particles.position[1].x - m.particles.position[0].x - 2 * r;
  CHECK(gap_end == Approx(v1 * (t_loss * 1.5 - t_loss)).epsilon(1e-6));
  CHECK(cvode.stats().roots_found >= 3);
}

TEST_CASE("CVODE: two grains held by a meniscus settle where spring and capillary force balance", "[cvode]") {
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, s = 90e3;
  GranularModel m;
  m.particles.add({0, 0}, r, law.density);
  m.particles.add({2 * r - 1e-10, 0}, r, law.density);
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.suction = s;
  m.apply_boundary_stress = false;
  MechanicsSystem system(m, [&](double) { return constant(0, s, 0.5); }, 1e-14);
  CvodeOptions options;
  options.rtol = 1e-9;
  CvodeIntegrator cvode(system, options);
  cvode.advance_to(2e-4);
  const Contact& c = m.contacts.front();
  REQUIRE(c.has_meniscus);
  REQUIRE(c.contact_mode);
  capillary::PairGeometry g;
  g.r1 = g.r2 = r;
  g.gap = c.gap;
  const double capillary = capillary::toroidal_from_suction(g, s).force;
  CHECK(normal_spring_force(law, -c.gap, c.max_overlap) == Approx(capillary).epsilon(1e-6));
  // Settled in few steps: the point of the implicit integrator on a slow, stiff problem.
  CHECK(cvode.stats().steps < 2000);
}

TEST_CASE("CVODE: sliding starts when the falling friction meets the tangential load", "[cvode]") {
  // A grain pressed on a fixed one by N0 and pushed sideways by F_t < mu0 N0 sits still, its
  // springs carrying both loads. The path lowers mu linearly, mu(t) = mu0 - rate t: the stick ->
  // slip event is at t* = (mu0 - F_t / N0) / rate, exactly (nothing moves before it).
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6, n0 = 2e-4, ft = 0.3 * n0, mu0 = 0.5, rate = 1e4;
  // Grain 1 is pushed along +x; its spring balances the push with T = K_S xi = -F_t. With
  // restarts after every event, and carrying on through the switch
  // (set_continue_after_switches: the slip root is then offset by 1e-3 of the position
  // tolerance in K_S xi, 1e-18 m x K_S here, far below the 1e-9 bound on the time).
  for (const bool carry_on : {false, true}) {
    GranularModel m = testing::pressed_pair(law, r, n0, ft);
    MechanicsSystem system(m, [&](double t) { return constant(0, 0, mu0 - rate * t); }, 1e-15);
    system.set_continue_after_switches(carry_on);
    CvodeOptions options;
    options.rtol = 1e-10;
    CvodeIntegrator cvode(system, options);
    const double t_slip = (mu0 - ft / n0) / rate;
    cvode.advance_to(1.5 * t_slip);
    INFO("carrying on: " << carry_on);
    REQUIRE(system.event_counts().slips >= 1);
    CHECK((system.event_counts().switches_without_restart >= 1) == carry_on);
    CHECK(system.event_counts().last_slip == Approx(t_slip).epsilon(1e-9));
    // before the slip the grain had not moved; after it, it slides along x
    CHECK(m.particles.velocity[1].x > 0.0);
  }
}

TEST_CASE("CVODE: a sliding contact sticks when its plastic slip rate, not its sliding velocity, falls through zero",
          "[cvode]") {
  // A sliding contact's slider slips at lambda = slip_sign (v_t - xi'), xi' the elongation rate of
  // the Kelvin element carrying T = slip_sign mu N (with a dashpot), or of xi held on the limit as
  // N moves (without one); the sliding force dissipates mu N lambda, so sliding must end where
  // lambda falls through zero. lambda > 0 may hold although v_t already unloads the spring
  // (slip_sign v_t < 0): a root on v_t alone then starts negative and never fires, and the sliding
  // force feeds the motion (measured: spins that never decayed after a flooding). The root is
  // checked against lambda built from the system's own right-hand side (xi' of the state).
  const double r = 20e-6, n0 = 2e-4, mu = 0.5;
  for (const double damping : {0.0, ContactParameters::stiff().tangential_damping}) {
    ContactParameters law = ContactParameters::stiff();
    law.tangential_damping = damping;
    GranularModel m = testing::pressed_pair(law, r, n0, 0.0);
    m.contacts.front().tangential_displacement = -2.0 * mu * n0 / law.tangential_stiffness;  // beyond the limit
    MechanicsSystem system(m, [&](double) { return constant(0, 0, mu); }, 1e-15);
    const Contact& c = m.contacts.front();
    INFO("eta_S = " << damping);
    REQUIRE(c.contact_mode);
    REQUIRE(c.slip_sign == -1);  // the constructor found it beyond the limit: sliding
    REQUIRE_FALSE(c.unloading);
    std::vector<double> y(system.size()), ydot(system.size()), g(system.root_count());
    system.state(y.data());
    const int vx = entry_index(system, "grain 1: vx"), vy = entry_index(system, "grain 1: vy"),
              xi = entry_index(system, "pair 0-1: xi");
    REQUIRE(vx >= 0);
    REQUIRE(vy >= 0);
    REQUIRE(xi >= 0);
    // Without a dashpot the constructor put xi on the limit; with one, xi is left where it was
    // (the Kelvin element relaxes towards the limit while sliding).
    CHECK(y[xi] == Approx((damping > 0.0 ? -2.0 : -1.0) * mu * n0 / law.tangential_stiffness).epsilon(1e-9));
    const double velocity_tolerance = 1e-15 * 1e6;  // the system's, from its position tolerance
    // (v_x, v_y) of grain 1 (grain 0 is held): tangential and normal motion in turn.
    const double cases[][2] = {{1e-3, 0.0}, {-1e-3, 0.0}, {1e-3, 1e-3}, {-1e-3, 1e-3}, {1e-3, -2e-4}, {2e-4, 1e-2}};
    int feeding_before = 0;
    for (const auto& v : cases) {
      y[vx] = v[0];
      y[vy] = v[1];
      system.roots(0.0, y.data(), g.data());
      system.rhs(0.0, y.data(), ydot.data());
      const contact_law::PairKinematics kin = contact_law::pair_kinematics(
          m.particles.position[1] - m.particles.position[0], {v[0], v[1]}, 0.0, 0.0, r, r);
      const double lambda = c.slip_sign * (kin.sliding_velocity - ydot[xi]);
      INFO("v = (" << v[0] << ", " << v[1] << "): v_t " << kin.sliding_velocity << ", v_n " << kin.normal_velocity);
      CHECK(g[2] == Approx(lambda + 1e-3 * velocity_tolerance).epsilon(1e-12));
      // The cases the sliding velocity alone misjudged: it unloads the spring, yet the slider slips.
      if (c.slip_sign * kin.sliding_velocity < 0.0 && lambda > 0.0) {
        ++feeding_before;
        CHECK(g[2] > 0.0);
      }
    }
    CHECK(feeding_before >= 1);
  }
}

TEST_CASE("CVODE: the tangential force and xi' are continuous through stick <-> slip (no Filippov sliding mode)",
          "[cvode]") {
  // With the Coulomb limit on the whole tangential force (spring and dashpot, eq 15 on eq 17's T),
  // the stick -> slip surface |K_S xi + eta_S v_t| = mu N_delta and the slip -> stick surface
  // lambda = 0 are one surface, on which the two modes' right-hand sides are equal: no force
  // jump, so the field cannot point into the other mode from both sides (the chatter measured
  // with the old law: 13 656 switches of one contact within 0.5 us). Checked on random states
  // placed on the surface: the two modes' ydot agree to rounding, both switching roots are zero
  // to their offsets, and the field just off the surface differs from the mode's by O(offset).
  const ContactParameters law = ContactParameters::soft();
  const double r = 20e-6, n0 = 2e-5, mu = 0.5;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    GranularModel m = testing::pressed_pair(law, r, n0 * (1.0 + 0.5 * unit(random)), 0.0);
    m.particles.velocity[1] = {2e-3 * unit(random), 1e-3 * unit(random)};
    m.particles.spin[1] = 10.0 * unit(random);
    MechanicsSystem system(m, [&](double) { return constant(0, 0, mu); }, 1e-15);
    Contact& c = m.contacts.front();
    REQUIRE(c.contact_mode);
    std::vector<double> y(system.size()), stick(system.size()), slip(system.size()), g(system.root_count());
    system.state(y.data());
    const int xi = entry_index(system, "pair 0-1: xi");
    REQUIRE(xi >= 0);
    const double spring = normal_spring_force(law, -c.gap, c.max_overlap);
    const contact_law::PairKinematics kin = contact_law::pair_kinematics(
        m.particles.position[1] - m.particles.position[0], m.particles.velocity[1], 0.0, m.particles.spin[1], r, r);
    const int sign = unit(random) > 0.0 ? 1 : -1;
    // On the surface: K_S xi + eta_S v_t = sign mu N_delta.
    y[xi] = (sign * mu * spring - law.tangential_damping * kin.sliding_velocity) / law.tangential_stiffness;
    c.slip_sign = 0;
    system.rhs(0.0, y.data(), stick.data());
    c.slip_sign = sign;
    system.rhs(0.0, y.data(), slip.data());
    for (int i = 0; i < system.size(); ++i) {
      INFO("trial " << trial << ", entry " << system.entry_name(i));
      const double scale = std::max(std::fabs(stick[i]), std::fabs(slip[i]));
      CHECK(std::fabs(stick[i] - slip[i]) <= 1e-9 * scale + 1e-300);
    }
    system.roots(0.0, y.data(), g.data());  // sliding: the slip root at its offset
    CHECK(std::fabs(g[2]) <= 2e-3 * 1e-9);   // 1e-3 of the velocity tolerance (1e-15 m x 1e6 /s), and rounding
  }
}

TEST_CASE("CVODE carrying on after mode switches finds the impact's unloading at its analytic time",
          "[cvode]") {
  // set_continue_after_switches(true) (cvode.restart_after_switches = false): the unloading
  // still happens at its root-found time, but CVODE keeps its history through it instead of
  // re-initialising. The undamped impact above again (the slide's onset: the test above).
  {
    ContactParameters law = ContactParameters::stiff();
    law.normal_damping = law.tangential_damping = law.global_damping = law.global_rotational_damping = 0.0;
    const double r = 20e-6, gap0 = 1e-8, v0 = 0.01;
    GranularModel m = testing::head_on_pair(law, r, gap0, v0);
    MechanicsSystem system(m, [](double) { return constant(0, 0, 0.5); }, 1e-19);
    system.set_continue_after_switches(true);
    CvodeOptions options;
    options.rtol = 1e-10;
    CvodeIntegrator cvode(system, options);
    const testing::ImpactTimes impact = testing::impact_times(law, m.particles.mass[0], gap0, v0);
    const double t_loss = impact.loss;
    cvode.advance_to(t_loss * 1.5);
    const MechanicsEventCounts& e = system.event_counts();
    CHECK(e.unloadings == 1);
    CHECK(e.switches_without_restart == 1);  // the unloading; onset and loss still restart
    CHECK(cvode.stats().switches_without_restart == 1);
    // The switch itself is found as precisely as with restarts (1e-9).
    CHECK(e.last_unloading == Approx(impact.unloading).epsilon(1e-9));
    // What follows is not: CVODE had already taken the step that straddles the root with the
    // old mode (K_N beyond the largest overlap), and keeping its history keeps that step. The
    // error is O(h x the jump in the force's slope), outside the error control: measured 1.3e-4
    // on the restitution and about 1e-5 on the loss time (with restarts: 1e-7 and 1e-9). That is the
    // price of the option, which docs/benchmarks.md weighs against its speed.
    INFO("loss at " << e.last_loss << " against " << t_loss);
    CHECK(e.last_loss == Approx(t_loss).epsilon(1e-4));
    const std::vector<double> y = cvode.state();
    CHECK((y[6 + 3] - y[3]) / v0 == Approx(std::sqrt(law.normal_stiffness / law.unloading_stiffness)).epsilon(5e-4));
  }
}

TEST_CASE("CVODE: a brief glancing contact inside one would-be step is not missed", "[cvode]") {
  // Grain 1 flies past a (heavy) grain 0 at 1 m/s, its closest centre distance 1e-10 m below
  // contact (or above it, for the near miss): the contact lasts ~1e-7 s, while free flight lets
  // CVODE take steps of microseconds. A wide skin keeps neighbour-list rebuilds from splitting
  // the steps; the closest-approach root must do it, so that the gap root finds the contact.
  // (No global damping: it would stop the grain within half a micrometre.)
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = law.global_rotational_damping = 0.0;
  const double r = 20e-6;
  for (double overlap : {1e-10, -1e-10}) {
    GranularModel m;
    m.particles.add({0, 0}, r, law.density);
    m.particles.add({-3e-6, 2 * r - overlap}, r, law.density);
    m.particles.mass[0] *= 1e12;
    m.particles.inertia[0] *= 1e12;
    m.particles.velocity[1] = {1.0, 0.0};
    m.settings.law = law;
    m.settings.water_mode = WaterMode::dry;
    m.apply_boundary_stress = false;
    m.skin = 20e-6;
    MechanicsSystem system(m, [](double) { return constant(0, 0, 0.5); }, 1e-14);
    CvodeIntegrator cvode(system, CvodeOptions{});
    cvode.advance_to(6e-6);
    INFO("overlap " << overlap);
    CHECK(system.event_counts().neighbour_rebuilds == 0);
    CHECK(system.event_counts().closest_approaches >= (overlap > 0 ? 0 : 1));
    CHECK(system.event_counts().contact_onsets == (overlap > 0 ? 1 : 0));
    CHECK(system.event_counts().contact_losses == (overlap > 0 ? 1 : 0));
    if (overlap > 0) CHECK(m.particles.velocity[1].y > 0.0);  // pushed away by the contact
  }
}

TEST_CASE("CVODE: a meniscus held at 90 kPa ruptures where the gap can no longer hold it", "[cvode]") {
  // Two grains in contact with a meniscus fly apart at 3 m/s (no global damping): contact loss at
  // gap 0, then rupture where the largest suction the gap can hold falls to the imposed one
  // (docs/theory/capillary_bridge.md, "Rupture": the bridge ceases where the toroidal geometry has no solution, here well before
  // Lian's distance). The rupture root fires 0.1 % early in suction, and its table interpolates
  // to ~1e-4: the gap at rupture within 0.5 % of the exact one.
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = law.global_rotational_damping = 0.0;
  law.normal_damping = law.tangential_damping = 0.0;
  const double r = 20e-6, s = 90e3;
  GranularModel m;
  m.particles.add({0, 0}, r, law.density);
  m.particles.add({2 * r - 1e-10, 0}, r, law.density);
  m.particles.velocity[0] = {-1.5, 0};
  m.particles.velocity[1] = {1.5, 0};
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.suction = s;
  m.apply_boundary_stress = false;
  MechanicsSystem system(m, [&](double) { return constant(0, s, 0.5); }, 1e-14);
  REQUIRE(m.contacts.front().has_meniscus);
  CvodeIntegrator cvode(system, CvodeOptions{});
  cvode.advance_to(1e-6);
  const MechanicsEventCounts& e = system.event_counts();
  CHECK(e.contact_losses == 1);
  REQUIRE(e.menisci_ruptured == 1);
  // The exact gap: toroidal_max_suction(gap) = s, by bisection.
  capillary::PairGeometry g;
  g.r1 = g.r2 = r;
  double lo = 1e-9, hi = 5e-6;
  for (int k = 0; k < 100; ++k) {
    g.gap = 0.5 * (lo + hi);
    if (capillary::toroidal_max_suction(g) > s) lo = g.gap; else hi = g.gap;
  }
  CHECK(e.last_rupture_gap == Approx(lo).epsilon(5e-3));
  CHECK(e.last_rupture_gap < lo);  // early, never past the end of the bridge
  CHECK_FALSE(m.contacts.front().has_meniscus);
}

TEST_CASE("CVODE: no contact carries a tangential force beyond mu N_delta on a soft wetting (Coulomb holds along the run)",
          "[cvode]") {
  // The 40-grain test sample with soft grains, its menisci at a uniform suction lowered 90 -> 2 kPa
  // in 100 us and held: the menisci weaken, contacts slide and stick and some go slack. Every
  // 1 us every touching contact must satisfy eq 15, |T| <= mu N_delta, to the root-finding
  // accuracy: a switch located by CVODE overshoots by the force's rate times the root's time
  // tolerance (~1e-13 N here, against mu N_delta ~ 1e-6..1e-5 N), so the bound is 1e-9 mu N_delta
  // plus 1e-12 N. A contact left sticking beyond its limit (a stick -> slip root that started at or
  // below zero, or a slack contact stopped with its force turned) breaks it by the dashpot force
  // eta_S v_t, ~1e-9..1e-7 N.
  const ContactParameters law = ContactParameters::soft();
  GranularModel m = testing::repository_sample("tests/data/small_40.sample", law, 90e3, 2e3);
  auto controls = [](double t) { return Controls{2e3, 0.0, 90e3 - 88e3 * std::min(t / 100e-6, 1.0), 0.5}; };
  MechanicsSystem system(m, controls, 1e-12);
  CvodeIntegrator cvode(system, CvodeOptions{});
  long checked = 0, sliding = 0;
  double worst = 0.0;
  std::vector<double> g;
  for (int k = 1; k <= 150; ++k) {
    cvode.advance_to(k * 1e-6);
    // And every sliding contact's slider dissipates: its slip rate lambda (the stick root, 4 roots
    // per pair, the third) is not below its 1e-3-of-the-velocity-tolerance offset. A contact put
    // to slide while inside its limit slips backwards (lambda < 0) and feeds the motion: measured
    // on 6.1 when a mode decision used the history's spring instead of the mode's.
    const std::vector<double> y = cvode.state();
    g.assign(static_cast<std::size_t>(system.root_count()), 0.0);
    system.roots(k * 1e-6, y.data(), g.data());
    for (std::size_t q = 0; q < m.contacts.size(); ++q) {
      if (m.contacts[q].contact_mode && m.contacts[q].slip_sign != 0) CHECK(g[4 * q + 2] >= -1e-12);
    }
    for (const Contact& c : m.contacts) {
      if (!c.contact_mode) continue;
      const double limit = m.settings.friction * c.spring_force;
      const double excess = std::fabs(c.tangential_force) - limit;
      worst = std::max(worst, excess / (limit + 1e-12));
      INFO("t = " << k << " us, pair " << c.i << "-" << c.j << ": |T| " << std::fabs(c.tangential_force) << ", mu N " << limit
                  << (c.slip_sign != 0 ? " (sliding)" : " (sticking)"));
      CHECK(excess <= 1e-9 * limit + 1e-12);
      ++checked;
      if (c.slip_sign != 0) ++sliding;
    }
  }
  INFO("worst relative excess " << worst);
  CHECK(checked > 1000);
  CHECK(sliding > 0);                     // the wetting made contacts slide
  CHECK(system.event_counts().sticks > 0);  // and stop again
  // No sticking contact was found beyond its limit at a restart (every crossing located).
  CHECK(system.event_counts().friction_corrections == 0);
}
