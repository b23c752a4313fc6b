// The full water mode in a granular model (GranularModel::pore_water_step): water and air are
// conserved at every step through meniscus formation and rupture, pore rebuilds and the gas
// exchanges (docs/theory/water_laws.md §§4 and 9; issue: pores and water).
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "system_test_helpers.hpp"

using namespace wetgrain;

TEST_CASE("full mode: water and air are conserved through formation, rupture and pore changes", "[water][full]") {
  // A ring of six touching grains (one closed pore) and a seventh approaching from outside;
  // one ring grain leaves fast enough to break its menisci: the pore opens.
  const double r = 20e-6, ring = 2.0 * r - 1e-9;
  GranularModel m = testing::leaving_ring(WaterMode::full, 2.0 * ring + 2.0 * r + 0.05e-6);
  REQUIRE(m.pore_field.network.closed_pore_count() == 1);
  const double water0 = m.total_water(), air0 = m.total_air();
  REQUIRE(m.pore_water() > 0.0);  // the pore's vapour counts as water
  REQUIRE(air0 > 0.0);
  ExplicitScheme scheme(m, 2e-9);
  for (int k = 0; k < 4000; ++k) {
    scheme.step(k * 2e-9);
    if (k % 50 == 49) {
      m.explicit_water_step(50 * 2e-9, 10e3);  // the boundary is wetter: inflow through the films
    }
    INFO("step " << k << ": water " << m.total_water() << " of " << water0 << ", air " << m.total_air() << " of "
                 << air0 << ", formed " << m.events.menisci_formed << ", ruptured " << m.events.menisci_ruptured);
    // Every exchange and carry moves one double from one place to another: the balances hold
    // to rounding of the sums (the target is 1e-12 per step).
    REQUIRE(std::fabs(m.water_balance_error()) <= 1e-13);
    REQUIRE(std::fabs(m.air_balance_error()) <= 1e-13);
  }
  CHECK(m.events.menisci_formed > 0);
  CHECK(m.events.menisci_ruptured > 0);
  CHECK(m.pore_field.network.closed_pore_count() == 0);  // opened: its gas went out, counted
  CHECK(m.boundary_inflow > 0.0);
  CHECK(m.air_boundary_inflow != 0.0);
}
