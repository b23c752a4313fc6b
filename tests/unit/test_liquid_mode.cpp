// Water as state (water.mode = liquid) in the explicit scheme: the meniscus life cycle and the
// water balance (docs/theory/water_laws.md §4, "Meniscus life cycle"; issue: pores and water).
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/model/granular_model.hpp"

using namespace wetgrain;

TEST_CASE("liquid mode: formation takes water from the grains' menisci, rupture gives it back", "[water][liquid]") {
  ContactParameters law = ContactParameters::stiff();
  law.global_damping = law.global_rotational_damping = 0.0;
  const double r = 20e-6;
  GranularModel m;
  m.particles.add({0, 0}, r, law.density);             // A
  m.particles.add({2 * r - 1e-9, 0}, r, law.density);  // B, touching A
  m.particles.add({4 * r + 0.05e-6, 0}, r, law.density);  // C, approaching B
  m.particles.velocity[0] = {-1.0, 0};  // A leaves fast enough to escape its meniscus: rupture
  m.particles.velocity[2] = {-0.2, 0};  // C arrives: a B-C meniscus will form
  m.settings.law = law;
  m.settings.water_mode = WaterMode::liquid;
  m.settings.suction = 90e3;
  m.settings.friction = law.friction;
  m.apply_boundary_stress = false;
  m.update_neighbours(true);
  m.evaluate_explicit_forces(0.0);
  m.initialise_liquid(90e3);
  const double water0 = m.total_water();
  REQUIRE(water0 > 0.0);
  ExplicitScheme scheme(m, 2e-9);
  bool formed = false, ruptured = false;
  for (int k = 0; k < 4000; ++k) {
    scheme.step(k * 2e-9);
    // Three grains: every one is on the boundary walk, so the boundary films (at 90 kPa) take
    // part and what they exchange is counted as inflow.
    if (k % 50 == 49) m.water_flow_step(50 * 2e-9, 90e3);
    formed = formed || m.events.menisci_formed > 0;
    ruptured = ruptured || m.events.menisci_ruptured > 0;
    // Conserved at every step to rounding: every exchange moves one double from one place to another.
    INFO("step " << k << ": water " << m.total_water() << " of " << water0 << ", formed " << m.events.menisci_formed
                 << ", ruptured " << m.events.menisci_ruptured);
    REQUIRE(std::fabs(m.total_water() - water0 - m.boundary_inflow) <= 1e-13 * water0);
  }
  CHECK(formed);
  CHECK(ruptured);
  // The A-B meniscus is gone: B's half of its water went on into B-C, A's half stays on A's
  // film (A has no meniscus left to take it).
  double bc = 0.0;
  bool ab = false;
  for (const Contact& c : m.contacts) {
    if (c.i == 1 && c.j == 2 && c.has_meniscus) bc = c.meniscus_volume;
    if (c.i == 0 && c.j == 1 && c.has_meniscus) ab = true;
  }
  CHECK_FALSE(ab);
  CHECK(m.grain_water[0] > 0.0);
  CHECK(m.grain_water[1] == 0.0);
  CHECK(m.grain_water[2] == 0.0);
  CHECK(bc + m.grain_water[0] == Approx(m.total_water()).epsilon(1e-12));
}
