// Liquid water in the implicit system (system/mechanics_water.cpp): the film-flow Jacobian
// against finite differences, the two-reservoir relaxation of eq 13 integrated by CVODE against
// its analytic rate, conservation of water through events, and agreement with the explicit
// film scheme.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/jacobian_check.hpp"
#include "wetgrain/system/mechanics_system.hpp"
#include "system_test_helpers.hpp"
#include "wetgrain/water/film_network.hpp"

using namespace wetgrain;

namespace {

using testing::constant;

double sum_of_volumes(const MechanicsSystem& system, const std::vector<double>& y) {
  double v = 0.0;
  for (int i = 0; i < system.size(); ++i) {
    if (system.entry_name(i).find(": V ") != std::string::npos) v += y[i];
  }
  return v;
}

int inflow_entry(const MechanicsSystem& system) {
  for (int i = 0; i < system.size(); ++i) {
    if (system.entry_name(i).find("boundary_inflow") != std::string::npos) return i;
  }
  return -1;
}

// A ring of touching grains around a centre grain, so that every grain has several menisci (film
// exchanges between them) and the outer ones are on the boundary (film exchanges with the
// boundary film), plus one quasi-contact meniscus; random velocities, histories and uneven water.
void wet_ring(GranularModel& m, std::mt19937& rng) {
  const ContactParameters law = ContactParameters::stiff();
  std::uniform_real_distribution<double> u(-1, 1);
  m.particles.add({0, 0}, 20e-6, law.density);
  const double radii[5] = {15e-6, 20e-6, 25e-6, 15e-6, 20e-6};
  for (int k = 0; k < 5; ++k) {
    const double a = 2.0 * 3.141592653589793 * k / 5.0 + 0.1 * u(rng);
    const double d = 20e-6 + radii[k] - 0.08e-6 + (k == 2 ? 0.3e-6 : 0.02e-6 * u(rng));
    m.particles.add({d * std::cos(a), d * std::sin(a)}, radii[k], law.density);
  }
  testing::random_motion(m, rng);
  m.settings.law = law;
  m.settings.water_mode = WaterMode::liquid;
  m.settings.suction = 40e3;
  m.thickness = 40e-6;
  m.update_neighbours(true);
  for (Contact& c : m.contacts) {
    const double gap = norm(m.particles.position[c.j] - m.particles.position[c.i]) - m.particles.radius[c.i] -
                       m.particles.radius[c.j];
    c.gap = gap;
    c.has_meniscus = gap < 0.5e-6;
    c.max_overlap = std::max(0.0, -gap) * (1.2 + 0.1 * u(rng));
    c.tangential_displacement = 2e-9 * u(rng);
  }
  m.update_boundary();
  m.initialise_liquid(40e3);
  // Uneven water, so that the films carry flow: volumes within +-30 % of the 40 kPa bridge.
  for (Contact& c : m.contacts) {
    if (c.has_meniscus) c.meniscus_volume *= 1.0 + 0.3 * u(rng);
  }
}

}  // namespace

TEST_CASE("liquid system: the layout carries a volume per pair and the boundary inflow", "[cvode][liquid]") {
  const ContactParameters law = ContactParameters::stiff();
  GranularModel m;
  m.particles.add({0, 0}, 20e-6, law.density);
  m.particles.add({39.95e-6, 0}, 20e-6, law.density);
  m.settings.law = law;
  m.settings.water_mode = WaterMode::liquid;
  m.settings.suction = 60e3;
  m.update_neighbours(true);
  for (Contact& c : m.contacts) {
    c.gap = -0.05e-6;
    c.has_meniscus = true;
  }
  m.initialise_liquid(60e3);
  MechanicsSystem system(m, [](double) { return constant(0, 60e3, 0.5); }, 1e-12);
  // 2 grains x 6 + 1 pair x 3 + the inflow entry.
  REQUIRE(system.size() == 16);
  CHECK(system.entry_name(14).find("V [m^3]") != std::string::npos);
  CHECK(system.entry_name(15).find("boundary_inflow") != std::string::npos);
  std::vector<double> y(system.size());
  system.state(y.data());
  // The state's volume is the bridge's at 60 kPa, the suction it was initialised at.
  capillary::PairGeometry g{20e-6, 20e-6, -0.05e-6, 0.0};
  CHECK(y[14] == Approx(capillary::toroidal_from_suction(g, 60e3).volume).epsilon(1e-12));
}

TEST_CASE("liquid system: Jacobian matches finite differences, film flow included", "[cvode][liquid][jacobian]") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    GranularModel m;
    wet_ring(m, rng);
    MechanicsSystem system(m, [](double) { return constant(5e3, 20e3, 0.5); }, 1e-12);
    REQUIRE(inflow_entry(system) >= 0);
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
    JacobianCheckOptions options;
    // A volume at rest has its natural scale (not atol / rtol, which is far below it).
    options.finite_difference.typical_scale.assign(y.size(), 0.0);
    for (int i = 0; i < system.size(); ++i) {
      const double atol = system.layout().tolerance(i);
      options.finite_difference.typical_scale[i] = std::max(std::fabs(y[i]), atol / 1e-6);
    }
    const JacobianComparison cmp = compare_jacobian(system, 0.0, y, options);
    INFO("trial " << trial << ": worst " << system.entry_name(cmp.worst.row) << " / "
                  << system.entry_name(cmp.worst.column) << " analytic " << cmp.worst.analytic << " fd "
                  << cmp.worst.finite_difference);
    // 1e-6 relative, with the finite difference's own error accounted for by the comparison.
    CHECK(cmp.max_relative_error < 1e-6);
    CHECK(cmp.outside_pattern.empty());
    // The water rows conserve: sum over volumes of d(V)/dt equals d(inflow)/dt.
    std::vector<double> ydot(y.size());
    REQUIRE(system.rhs(0.0, y.data(), ydot.data()) == 0);
    const double flow = sum_of_volumes(system, ydot);
    CHECK(std::fabs(flow - ydot[inflow_entry(system)]) <= 1e-12 * std::fabs(flow) + 1e-30);
  }
}

TEST_CASE("liquid system with the grains held: only the water moves, as in the whole system, and conserved",
          "[cvode][liquid][jacobian]") {
  // The quasi-static integrator's staggered water (quasistatic.water = cvode) integrates the
  // system with the grains held (MechanicsSystem's grains_frozen). Its water rows must be the
  // whole system's at the same state (the same film-flow code), every other row zero, its
  // Jacobian the finite differences' (the water block; the rest of the matrix is zero), and
  // CVODE on it must move no grain and no contact history while the water settles.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    GranularModel m;
    wet_ring(m, rng);
    const auto controls = [](double) { return constant(5e3, 20e3, 0.5); };
    MechanicsSystem whole(m, controls, 1e-12);
    std::vector<double> y(whole.size()), full_rate(whole.size());
    whole.state(y.data());
    REQUIRE(whole.rhs(0.0, y.data(), full_rate.data()) == 0);
    MechanicsSystem held(m, controls, 1e-12, true);
    REQUIRE(held.grains_frozen());
    REQUIRE(held.size() == whole.size());
    std::vector<double> y_held(held.size()), rate(held.size());
    held.state(y_held.data());
    CHECK(y_held == y);
    REQUIRE(held.rhs(0.0, y.data(), rate.data()) == 0);
    int water_rows = 0;
    for (int i = 0; i < held.size(); ++i) {
      const std::string name = held.entry_name(i);
      const bool water = name.find(": V ") != std::string::npos || name.find("boundary_inflow") != std::string::npos;
      INFO(name);
      if (water) {
        CHECK(rate[i] == full_rate[i]);  // the same computation on the same state: exactly
        water_rows += rate[i] != 0.0;
      } else {
        CHECK(rate[i] == 0.0);
      }
    }
    CHECK(water_rows >= 4);  // the uneven water flows
    JacobianCheckOptions options;
    options.finite_difference.typical_scale.assign(y.size(), 0.0);
    for (int i = 0; i < held.size(); ++i)
      options.finite_difference.typical_scale[i] = std::max(std::fabs(y[i]), held.layout().tolerance(i) / 1e-6);
    const JacobianComparison cmp = compare_jacobian(held, 0.0, y, options);
    INFO("trial " << trial << ": worst " << held.entry_name(cmp.worst.row) << " / " << held.entry_name(cmp.worst.column));
    CHECK(cmp.max_relative_error < 1e-6);  // as for the whole system
    CHECK(cmp.outside_pattern.empty());
    // No positions to eliminate: x' = 0 here, not v.
    CHECK(held.kinematic_pairs().empty());
    // CVODE on the held system: 20 us of film flow at the boundary's 20 kPa.
    const std::vector<Vec2> positions = m.particles.position;
    std::vector<double> xi, dmax;
    for (const Contact& c : m.contacts) {
      xi.push_back(c.tangential_displacement);
      dmax.push_back(c.max_overlap);
    }
    held.set_state(0.0, y);  // the contacts' suction records, from the volumes
    const double initial = m.total_water() - m.boundary_inflow;
    const double spread_before = m.suction_spread(20e3);
    CvodeIntegrator cvode(held, CvodeOptions{});
    cvode.advance_to(20e-6);
    held.set_state(20e-6, cvode.state());
    for (std::size_t k = 0; k < positions.size(); ++k) {
      CHECK(m.particles.position[k].x == positions[k].x);
      CHECK(m.particles.position[k].y == positions[k].y);
    }
    for (std::size_t k = 0; k < m.contacts.size(); ++k) {
      CHECK(m.contacts[k].tangential_displacement == xi[k]);
      CHECK(m.contacts[k].max_overlap == dmax[k]);
    }
    // Water conserved to rounding (the invariant sum V - inflow is linear: BDF keeps it).
    CHECK(std::fabs(m.total_water() - m.boundary_inflow - initial) < 1e-12 * initial);
    // ... and it flowed towards the boundary's suction.
    CHECK(m.suction_spread(20e3) < 0.5 * spread_before);
  }
}

TEST_CASE("liquid system: two menisci on one grain relax to equal suction at the eq 13 rate", "[cvode][liquid]") {
  // Three grains in a line, held still (huge global damping would change the mechanics; instead
  // the grains are heavy): the middle grain's two menisci exchange water through its film. With
  // c = -ds/dV of each bridge and K the film conductance, the two-reservoir linearisation gives
  // s_1 - s_2 decaying as exp(-K (c_1 + c_2) t). No boundary film (apply_boundary_stress off and
  // boundary films switched off).
  const ContactParameters law = ContactParameters::stiff();
  const double r = 20e-6;
  GranularModel m;
  m.particles.add({-2 * r + 0.05e-6, 0}, r, law.density * 1e9);
  m.particles.add({0, 0}, r, law.density * 1e9);
  m.particles.add({2 * r - 0.05e-6, 0.0}, r, law.density * 1e9);
  m.settings.law = law;
  m.settings.water_mode = WaterMode::liquid;
  m.settings.suction = 50e3;
  m.apply_boundary_stress = false;
  m.update_neighbours(true);
  for (Contact& c : m.contacts) {
    c.gap = norm(m.particles.position[c.j] - m.particles.position[c.i]) - 2 * r;
    c.has_meniscus = c.gap < 0.0;
  }
  m.initialise_liquid(50e3);
  // Meniscus 0-1 at 30 kPa, meniscus 1-2 at 70 kPa.
  capillary::PairGeometry g{r, r, -0.05e-6, 0.0};
  for (Contact& c : m.contacts) {
    if (!c.has_meniscus) continue;
    c.meniscus_volume = capillary::toroidal_from_suction(g, c.i == 0 ? 30e3 : 70e3).volume;
  }
  m.boundary_films = false;  // a closed system of two menisci
  MechanicsSystem system(m, [](double) { return constant(0, 50e3, 0.5); }, 1e-13);
  // The rate from the film law at the initial state.
  std::vector<water::FilmGrain> grains(3);
  for (int k = 0; k < 3; ++k) grains[k] = {m.particles.position[k], r, false, {}};
  std::vector<water::FilmMeniscus> menisci;
  for (const Contact& c : m.contacts) {
    if (c.has_meniscus) menisci.push_back({c.i, c.j, {r, r, c.gap, 0.0}, c.meniscus_volume, 0.0});
  }
  REQUIRE(menisci.size() == 2);
  const double K = water::film_pair_conductance(grains, menisci, 1, 0, 1, 0.0);
  double c_sum = 0.0;
  for (const water::FilmMeniscus& men : menisci) {
    capillary::BridgeDerivatives d;
    capillary::toroidal_from_volume(men.geometry, men.volume, &d);
    c_sum += -d.dsuction_dvolume;
  }
  const double tau = 1.0 / (K * c_sum);
  CvodeOptions options;
  options.rtol = 1e-8;
  CvodeIntegrator cvode(system, options);
  const double t1 = 0.05 * tau;  // early: the linearisation about the initial state holds
  cvode.advance_to(t1);
  double s_small[2];
  int n = 0;
  for (const Contact& c : m.contacts) {
    if (c.has_meniscus) s_small[n++] = c.suction;
  }
  // d(s1 - s2)/dt = -(s1 - s2) / tau at t = 0: over 0.05 tau the difference falls by
  // 1 - exp(-0.05) = 4.88 %; K and c change along the way by a few percent of that (their
  // suction dependence), so 0.3 % of the difference is the stated tolerance.
  const double expected = 40e3 * std::exp(-t1 / tau);
  CHECK(std::fabs(std::fabs(s_small[0] - s_small[1]) - expected) < 3e-3 * 40e3);
  // Late: equal suction, the water conserved.
  cvode.advance_to(20 * tau);
  n = 0;
  double total = 0.0;
  for (const Contact& c : m.contacts) {
    if (c.has_meniscus) {
      s_small[n++] = c.suction;
      total += c.meniscus_volume;
    }
  }
  CHECK(std::fabs(s_small[0] - s_small[1]) < 1e-4 * 50e3);  // e^-20 of 40 kPa, plus tolerance
  CHECK(std::fabs(total - menisci[0].volume - menisci[1].volume) <= 1e-12 * total);
}

TEST_CASE("liquid system: water is conserved through contact, rupture and formation events", "[cvode][liquid]") {
  // Two grains held by a meniscus are pulled apart until it ruptures (its water goes to the
  // grains' films), then a third grain hits one of them: the new contact's meniscus takes its
  // water from the film. sum V + films - inflow stays at its initial value to rounding.
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = law.global_rotational_damping = 0.0;  // (it stops a grain in 0.5 us)
  const double r = 20e-6;
  GranularModel m;
  m.particles.add({0, 0}, r, law.density);
  m.particles.add({2 * r - 0.02e-6, 0}, r, law.density);
  m.particles.add({-2 * r - 1.0e-6, 0}, r, law.density);
  m.particles.velocity[1] = {3.0, 0.0};  // enough to break the bridge (work ~ F D_rupt)
  m.particles.velocity[2] = {2.0, 0.0};
  m.settings.law = law;
  m.settings.water_mode = WaterMode::liquid;
  m.settings.suction = 90e3;
  m.apply_boundary_stress = false;
  m.update_neighbours(true);
  for (Contact& c : m.contacts) {
    c.gap = norm(m.particles.position[c.j] - m.particles.position[c.i]) - 2 * r;
    c.has_meniscus = c.gap < 0.0;
  }
  m.initialise_liquid(90e3);
  m.boundary_films = false;
  const double initial = m.total_water();
  REQUIRE(initial > 0.0);
  MechanicsSystem system(m, [](double) { return constant(0, 90e3, 0.5); }, 1e-14);
  CvodeOptions options;
  options.rtol = 1e-8;
  CvodeIntegrator cvode(system, options);
  double worst = 0.0;
  for (int k = 1; k <= 40; ++k) {
    cvode.advance_to(k * 1e-6);
    worst = std::max(worst, std::fabs(m.total_water() - initial - m.boundary_inflow) / initial);
  }
  const MechanicsEventCounts& e = system.event_counts();
  CHECK(e.menisci_ruptured >= 1);
  CHECK(e.contact_onsets >= 1);
  CHECK(e.menisci_formed >= 1);
  CHECK(e.water_settlements >= 1);
  // Rounding only: a few hundred additions of numbers of one size.
  CHECK(worst < 1e-13);
}

TEST_CASE("CVODE: the Schur-complement Newton solve gives the same trajectory as KLU on the whole matrix", "[cvode][liquid]") {
  // The wetting of a ring of menisci around a centre grain under a boundary stress: both linear
  // solvers solve the same Newton systems (to rounding).
  auto run = [](bool eliminate) {
    const ContactParameters law = ContactParameters::stiff();
    GranularModel m;
    m.particles.add({0, 0}, 20e-6, law.density);
    const double radii[5] = {15e-6, 20e-6, 25e-6, 15e-6, 20e-6};
    for (int k = 0; k < 5; ++k) {
      const double a = 2.0 * 3.141592653589793 * k / 5.0;
      const double d = 20e-6 + radii[k] - 0.05e-6;
      m.particles.add({d * std::cos(a), d * std::sin(a)}, radii[k], law.density);
    }
    m.settings.law = law;
    m.settings.water_mode = WaterMode::liquid;
    m.settings.suction = 90e3;
    m.thickness = 40e-6;
    m.update_neighbours(true);
    for (Contact& c : m.contacts) {
      c.gap = norm(m.particles.position[c.j] - m.particles.position[c.i]) - m.particles.radius[c.i] - m.particles.radius[c.j];
      c.has_meniscus = c.gap < 0.0;
    }
    m.update_boundary();
    m.initialise_liquid(90e3);
    MechanicsSystem system(m, [](double) { return constant(2e3, 10e3, 0.5); }, 1e-13);
    CvodeOptions options;
    options.rtol = 1e-8;
    options.eliminate_positions = eliminate;
    CvodeIntegrator cvode(system, options);
    cvode.advance_to(20e-6);
    return std::make_pair(cvode.state(), cvode.stats().steps);
  };
  const auto [whole, whole_steps] = run(false);
  const auto [schur, schur_steps] = run(true);
  REQUIRE(whole.size() == schur.size());
  // The two factorisations round differently, which changes CVODE's step choices a little: two
  // integrations of one ODE (measured: 464 and 458 steps, positions 3.5e-15 m apart). They must
  // agree to the run's own tolerance, 1e-13 m, and take about as many steps.
  CHECK(std::abs(whole_steps - schur_steps) <= whole_steps / 20);
  double largest = 0.0;
  for (std::size_t i = 0; i < 6 * 6; i += 6) largest = std::max({largest, std::fabs(whole[i] - schur[i]), std::fabs(whole[i + 1] - schur[i + 1])});
  INFO("largest position difference " << largest << " m; steps " << whole_steps << " / " << schur_steps);
  CHECK(largest < 1e-13);
}
