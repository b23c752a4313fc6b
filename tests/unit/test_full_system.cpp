// The full water mode in the implicit system (system/mechanics_gas.cpp and the film air terms of
// mechanics_water.cpp): the layout of the pore gases, the Jacobian against finite differences,
// the two linear invariants (water with vapour, and air), the return to the exact equilibrium of
// a perturbed pore gas at the explicit scheme's rate, and conservation through events.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "wetgrain/capillary/psychrometry.hpp"
#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/jacobian_check.hpp"
#include "wetgrain/system/mechanics_system.hpp"
#include "system_test_helpers.hpp"

using namespace wetgrain;

namespace {

using testing::constant;
using testing::hexagon;

const capillary::WaterTransferParameters kPar{};

// Sums of the entries whose names contain `key`.
double sum_of(const MechanicsSystem& system, const std::vector<double>& v, const std::string& key) {
  double s = 0.0;
  for (int i = 0; i < system.size(); ++i) {
    if (system.entry_name(i).find(key) != std::string::npos) s += v[i];
  }
  return s;
}

int entry(const MechanicsSystem& system, const std::string& key) {
  for (int i = 0; i < system.size(); ++i) {
    if (system.entry_name(i).find(key) != std::string::npos) return i;
  }
  return -1;
}

}  // namespace

TEST_CASE("full system: the layout holds dissolved air per pair, vapour and dry air per closed pore, two inflows",
          "[cvode][full]") {
  GranularModel m = hexagon(WaterMode::full);
  REQUIRE(m.pore_field.network.closed_pore_count() == 6);
  MechanicsSystem system(m, [](double) { return constant(0, 90e3, 0.5); }, 1e-12);
  const int pairs = static_cast<int>(m.contacts.size());
  // 7 grains x 6, 4 entries per pair, 6 pores x 2, the water and the air inflow.
  CHECK(system.size() == 7 * 6 + 4 * pairs + 6 * 2 + 2);
  CHECK(entry(system, "dissolved_air [kg]") >= 0);
  CHECK(entry(system, "vapour [kg]") >= 0);
  CHECK(entry(system, "air: boundary_inflow [kg]") == system.size() - 1);
  std::vector<double> y(system.size());
  system.state(y.data());
  // Each pore starts with the exterior gas: vapour at p_v,eq(90 kPa), dry air at 1 atm.
  const double v = m.pore_field.gas_volume[1];
  CHECK(y[entry(system, "pore 1: vapour")] ==
        Approx(capillary::vapour_concentration(capillary::equilibrium_vapour_pressure(90e3, kPar), kPar) * v)
            .epsilon(1e-12));
  CHECK(y[entry(system, "pore 1: dry_air")] ==
        Approx(capillary::dry_air_density(kPar.atmospheric_pressure, kPar) * v).epsilon(1e-12));
}

TEST_CASE("full system: Jacobian matches finite differences, gas and dissolved air included", "[cvode][full][jacobian]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 3; ++trial) {
    GranularModel m = hexagon(WaterMode::full);
    // Off the hexagon's symmetry, where the angle between opposite menisci is exactly pi (a kink
    // of the film law's angle in [0, pi]): every grain moved by up to 40 nm (the ring's contacts
    // may open into quasi-contacts; their menisci stay).
    for (std::size_t k = 0; k < m.particles.size(); ++k) {
      m.particles.position[k] += Vec2{40e-9 * u(rng), 40e-9 * u(rng)};
      m.particles.velocity[k] = {0.01 * u(rng), 0.01 * u(rng)};
    }
    // Uneven water and air, pores away from equilibrium, so that every term carries a flow.
    for (Contact& c : m.contacts) {
      if (!c.has_meniscus) continue;
      c.meniscus_volume *= 1.0 + 0.3 * u(rng);
      c.dissolved_air *= 1.0 + 0.5 * u(rng);
    }
    for (water::PoreContent& p : m.pore_field.content) {
      p.vapour_mass *= 1.0 + 0.2 * u(rng);
      p.air_mass *= 1.0 + 0.01 * u(rng);
    }
    // Trial 2: the exterior at s_sat or below (flooded, no exchange with it).
    const double s_b = trial == 2 ? 0.5e3 : 20e3;
    MechanicsSystem system(m, [s_b](double) { return constant(0, s_b, 0.5); }, 1e-12);
    std::vector<double> y(system.size());
    system.state(y.data());
    JacobianCheckOptions options;
    options.finite_difference.typical_scale.assign(y.size(), 0.0);
    for (int i = 0; i < system.size(); ++i) {
      double scale = std::max(std::fabs(y[i]), system.layout().tolerance(i) / 1e-6);
      // Positions: ten times that (a 6e-11 m step). The grains' rows hold the capillary force of
      // each bridge solved iteratively from its volume, whose convergence noise divided by the
      // step showed at 1.6e-6 of the smallest (transverse) entries with the 6e-12 m step, and fell
      // 25-fold at ten times the step (a truncation error would have grown): noise of the twin,
      // not an error of the analytic Jacobian. The comparison's own error estimate covers the
      // larger step's truncation.
      const std::string name = system.entry_name(i);
      if (name.find(": x [") != std::string::npos || name.find(": y [") != std::string::npos) scale *= 10.0;
      options.finite_difference.typical_scale[i] = scale;
    }
    const JacobianComparison cmp = compare_jacobian(system, 0.0, y, options);
    INFO("trial " << trial << ":\n" << cmp.report(system));
    // 1e-6 relative, with the finite difference's own error accounted for by the comparison.
    CHECK(cmp.max_relative_error < 1e-6);
    CHECK(cmp.outside_pattern.empty());
    // The invariants' rates: water (meniscus volumes and vapour as liquid) against the water
    // inflow, air (dissolved and pore dry air) against the air inflow, to rounding of the sums.
    std::vector<double> ydot(y.size());
    REQUIRE(system.rhs(0.0, y.data(), ydot.data()) == 0);
    const double water = sum_of(system, ydot, ": V [") + sum_of(system, ydot, ": vapour [") / kPar.water_density;
    const double water_in = ydot[entry(system, "water: boundary_inflow")];
    const double air = sum_of(system, ydot, "dissolved_air [") + sum_of(system, ydot, ": dry_air [");
    const double air_in = ydot[entry(system, "air: boundary_inflow")];
    double water_scale = 0.0, air_scale = 0.0;  // the largest single rate, for rounding
    for (int i = 0; i < system.size(); ++i) {
      const std::string name = system.entry_name(i);
      if (name.find("vapour [") != std::string::npos) water_scale = std::max(water_scale, std::fabs(ydot[i]) / kPar.water_density);
      if (name.find(": V [") != std::string::npos) water_scale = std::max(water_scale, std::fabs(ydot[i]));
      if (name.find("air [") != std::string::npos) air_scale = std::max(air_scale, std::fabs(ydot[i]));
    }
    REQUIRE(air_scale > 0.0);
    CHECK(std::fabs(water - water_in) <= 1e-12 * water_scale);
    CHECK(std::fabs(air - air_in) <= 1e-12 * air_scale);
  }
}

TEST_CASE("full system: a perturbed pore vapour returns to the exact equilibrium, at the explicit scheme's rate",
          "[cvode][full]") {
  // The hexagon at rest with every meniscus at the boundary's suction: the equilibrium is vapour
  // at p_v,eq(s) and dry air at 1 atm in every pore (eqs 4-9: no flow at equal potentials). The
  // six pores start with 20 % more vapour and as much less dry air as keeps their total pressure
  // (so that the fast convective mode, tau ~ 3e-8 s, starts at rest). The vapour then diffuses
  // out and condenses (tau ~ 2e-5 s). CVODE and the explicit relaxation (water/pore_gas.cpp,
  // itself tested against the analytic two-reservoir solution) must agree on the way back, and
  // CVODE must land on the equilibrium.
  const double s = 90e3;
  const double vap_c = kPar.gas_constant * kPar.temperature / kPar.water_molar_mass;
  const double air_c = kPar.gas_constant * kPar.temperature / kPar.air_molar_mass;
  auto perturbed = [&] {
    GranularModel m = hexagon(WaterMode::full);
    m.boundary_films = false;  // the films would exchange nothing anyway (equal suctions)
    for (std::size_t p = 1; p < m.pore_field.content.size(); ++p) {
      water::PoreContent& c = m.pore_field.content[p];
      const double extra = 0.2 * c.vapour_mass;
      c.vapour_mass += extra;
      c.air_mass -= extra * vap_c / air_c;
    }
    m.initial_water = m.total_water();  // the balances start from the perturbed contents
    m.initial_air = m.total_air();
    return m;
  };
  const int pore = 1;
  GranularModel a = perturbed();
  const double volume = a.pore_field.gas_volume[pore];
  const double vapour_eq = capillary::vapour_concentration(capillary::equilibrium_vapour_pressure(s, kPar), kPar) * volume;
  const double air_eq = capillary::dry_air_density(kPar.atmospheric_pressure, kPar) * volume;
  const double vapour0 = a.pore_field.content[pore].vapour_mass;
  MechanicsSystem system(a, [s](double) { return constant(0, s, 0.5); }, 1e-14);
  CvodeOptions options;
  options.rtol = 1e-8;
  CvodeIntegrator cvode(system, options);
  GranularModel b = perturbed();
  // The explicit exchanges alone (the grains at rest: no mechanics to step), at 1e-8 s: a
  // thousandth of the vapour's relaxation time.
  const double dt = 1e-8;
  double t = 0.0, worst = 0.0, relaxation_seen = 0.0;
  for (int k = 1; k <= 80; ++k) {
    const double target = k * 2.5e-6;
    cvode.advance_to(target);
    while (t < target - 0.5 * dt) {
      b.pore_water_step(dt, s);
      t += dt;
    }
    const double va = a.pore_field.content[pore].vapour_mass, vb = b.pore_field.content[pore].vapour_mass;
    worst = std::max(worst, std::fabs(va - vb) / (vapour0 - vapour_eq));
    if (k == 4) relaxation_seen = (va - vapour_eq) / (vapour0 - vapour_eq);
    REQUIRE(std::fabs(a.water_balance_error()) < 1e-13);
    REQUIRE(std::fabs(a.air_balance_error()) < 1e-13);
  }
  INFO("after 10 us the perturbation is at " << relaxation_seen << "; the largest difference " << worst);
  CHECK(relaxation_seen < 0.9);   // under way within 10 us
  CHECK(relaxation_seen > 0.05);  // and resolved by the outputs
  // The explicit pairwise splitting errs by at most O(dt / tau) ~ 1e-3 of the perturbation; its
  // exponential pair updates do far better here (2.2e-7 measured).
  CHECK(worst < 1e-5);
  // At 200 us (~10 tau): the equilibrium, to 1e-3 of the perturbation (the tail e^-10 ~ 5e-5;
  // the condensed water moves the menisci's p_v,eq by ~1e-7).
  CHECK(std::fabs(a.pore_field.content[pore].vapour_mass - vapour_eq) < 1e-3 * (vapour0 - vapour_eq));
  CHECK(a.pore_field.content[pore].air_mass == Approx(air_eq).epsilon(1e-5));
}

TEST_CASE("liquid and full systems: water and air are conserved through formation, rupture and a pore opening",
          "[cvode][full][liquid]") {
  // test_pore_gas_model.cpp's ring, now with CVODE: six touching grains around one closed pore
  // and a seventh approaching grain 0; one ring grain leaves fast enough to break its menisci,
  // the pore opens and its gas goes out (counted as outflow). The boundary is at 10 kPa, where
  // the flooding root watches the menisci too: the stretched menisci's suction falls through
  // s_sat before they rupture, and the rupture must still be found (it was not, once: the
  // flooding component, negative after its crossing, hid the rupture's inside their min).
  for (const WaterMode mode : {WaterMode::liquid, WaterMode::full}) {
    const double r = 20e-6, ring = 2.0 * r - 1e-9;
    GranularModel m = testing::leaving_ring(mode, ring + 2.0 * r + 0.2e-6);  // 0.2 um from grain 0
    REQUIRE(m.pore_field.network.closed_pore_count() == 1);
    MechanicsSystem system(m, [](double) { return constant(0, 10e3, 0.5); }, 1e-13);
    CvodeOptions options;
    options.rtol = 1e-8;
    CvodeIntegrator cvode(system, options);
    double worst_water = 0.0, worst_air = 0.0;
    for (int k = 1; k <= 80; ++k) {
      cvode.advance_to(k * 0.1e-6);
      worst_water = std::max(worst_water, std::fabs(m.water_balance_error()));
      worst_air = std::max(worst_air, std::fabs(m.air_balance_error()));
    }
    INFO(water_mode_name(mode));
    const MechanicsEventCounts& e = system.event_counts();
    CHECK(e.menisci_ruptured >= 2);
    CHECK(e.contact_onsets >= 1);
    CHECK(e.menisci_formed >= 1);
    CHECK(e.neighbour_rebuilds >= 1);  // the leaving grain outruns the list: the layout is rebuilt
    CHECK(m.pore_field.network.closed_pore_count() == 0);  // the pore opened
    CHECK(m.boundary_inflow > 0.0);
    // Every carry at an event moves one double from one store to another, and BDF keeps the
    // linear invariants between events: rounding only.
    CHECK(worst_water < 1e-13);
    // Each event's own carries, as the system measures them (stats.json reports these): rounding.
    CHECK(e.worst_event_water_change < 1e-14);
    CHECK(e.worst_event_air_change < 1e-14);
    if (mode == WaterMode::full) {
      CHECK(m.air_boundary_inflow != 0.0);
      CHECK(worst_air < 1e-13);
      // No closed pore is left, so no pore-geometry refresh after the opening.
      const long refreshes = system.pore_refreshes();
      cvode.advance_to(9e-6);
      CHECK(system.pore_refreshes() == refreshes);
    }
  }
}
