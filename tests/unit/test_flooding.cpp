// Flooding at s_sat and draining (docs/theory/capillary_bridge.md, "Saturation"; docs/theory/water_laws.md §10), in the liquid and full water modes: a hexagonal cluster of seven touching grains
// (six triangular closed pores) wetted from its boundary floods, its menisci are submerged and stop
// pulling, and it drains again on drying; water is conserved throughout.
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/model/granular_model.hpp"

#include "system_test_helpers.hpp"

using namespace wetgrain;

namespace {

using testing::hexagon;

// Water steps only (the grains do not move): the film flow, the pores, then one force evaluation
// with dt = 0 so that every meniscus's suction and force follow its new volume.
void water_steps(GranularModel& m, int steps, double dt, double boundary_suction) {
  for (int k = 0; k < steps; ++k) {
    m.explicit_water_step(dt, boundary_suction);
    m.evaluate_explicit_forces(0.0);
    // Every move of water is one double from one store to another (target: 1e-12 per step).
    REQUIRE(std::fabs(m.water_balance_error()) <= 1e-13);
    if (m.settings.water_mode == WaterMode::full) REQUIRE(std::fabs(m.air_balance_error()) <= 1e-13);
  }
}

int menisci(const GranularModel& m) {
  int n = 0;
  for (const Contact& c : m.contacts) n += c.has_meniscus ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("a cluster wetted below s_sat floods, its menisci stop pulling; it drains on drying", "[water][flooding]") {
  const WaterMode mode = GENERATE(WaterMode::liquid, WaterMode::full);
  INFO("water mode " << water_mode_name(mode));
  GranularModel m = hexagon(mode);
  REQUIRE(m.pore_field.network.closed_pore_count() == 6);
  REQUIRE(menisci(m) == 12);
  REQUIRE(m.flooded_pore_count() == 0);

  // Wetting at 10 kPa: the suction falls, the menisci still pull (0.77 of 2 pi sigma R) and no pore
  // floods (every one is far from full: 7 um across against menisci ~1 um thick).
  water_steps(m, 100, 2e-5, 10e3);
  CHECK(m.flooded_pore_count() == 0);
  CHECK(menisci(m) == 12);
  CHECK(m.mean_suction() < 20e3);

  // Wetting at 0.5 kPa < s_sat: every meniscus falls below s_sat, every pore floods, and with the
  // exterior flooded too (s_b <= s_sat) every meniscus is submerged: no capillary force anywhere.
  water_steps(m, 400, 2e-5, 0.5e3);
  CHECK(m.flooded_pore_count() == 6);
  CHECK(menisci(m) == 0);
  for (const Contact& c : m.contacts) {
    if (!c.touching()) continue;
    CHECK(c.submerged);
    CHECK(c.capillary_force == 0.0);
  }
  CHECK(m.pore_field.water_total() > 0.0);  // the menisci's water is the pores' water now
  CHECK(m.pore_events.submerged == 12);

  // Drying at 200 kPa: the exterior holds air again and the suction at the boundary is above the
  // triangles' air-entry value (sigma L / A ~ 70 kPa): every pore drains, its water goes to the
  // grains' films and from there to menisci that form again on the touching grains.
  water_steps(m, 50, 2e-5, 200e3);
  CHECK(m.flooded_pore_count() == 0);
  CHECK(m.pore_field.water_total() == 0.0);
  CHECK(menisci(m) == 12);
  double pulling = 0.0;
  for (const Contact& c : m.contacts) pulling += c.capillary_force;
  CHECK(pulling > 0.0);
  // Every pore drained, at least once: a pore can flood again when the menisci that form from
  // its films' water fill it (free area <= 0), and drain again at the next step; how often
  // depends on the last bits of libm (measured 6 on one machine, 12 on another, at the same
  // commit), so the count is not the test. Each flood was undone by a drain.
  CHECK(m.pore_events.drains >= 6);
  CHECK(m.pore_events.drains == m.pore_events.floods);
}

TEST_CASE("flooding only where both pores are flooded: a ring's menisci facing the air pull again",
          "[water][flooding]") {
  // Flooded at 0.5 kPa, then dried at 30 kPa: above s_sat, so the exterior holds air again, but
  // below the triangles' air-entry value (~70 kPa), so they stay flooded. The six spokes between
  // two flooded triangles stay submerged; the six ring contacts face the air: their menisci form
  // again (from the boundary films) and pull.
  GranularModel m = hexagon(WaterMode::liquid);
  water_steps(m, 400, 2e-5, 0.5e3);
  REQUIRE(m.flooded_pore_count() == 6);
  water_steps(m, 50, 2e-5, 30e3);
  CHECK(m.flooded_pore_count() == 6);
  int spokes = 0, ring = 0;
  for (const Contact& c : m.contacts) {
    if (c.i == 0 && c.touching()) spokes += c.submerged && c.capillary_force == 0.0 ? 1 : 0;
    if (c.i != 0 && c.has_meniscus && c.capillary_force > 0.0) ++ring;
  }
  CHECK(spokes == 6);
  CHECK(ring == 6);
  CHECK(m.boundary_inflow > 0.0);
}

#include "wetgrain/model/core_porosity.hpp"

TEST_CASE("core porosity of a square lattice is 1 - pi/4", "[measures]") {
  Particles p;
  const double r = 20e-6;
  for (int y = -20; y <= 20; ++y) {
    for (int x = -20; x <= 20; ++x) p.add({2 * r * x, 2 * r * y}, r, 2650.0);
  }
  // The circle (radius ~ 0.6 x 20 spacings) cuts the lattice's cells at random: the difference
  // from the lattice's 1 - pi/4 is bounded by the discs that straddle its rim, an annulus of width
  // 2r over the circle's area, 4r/R_c ~ 0.08; measured much smaller (cancellation along the rim).
  const double n = core_porosity(p, {});
  CHECK(n == Approx(1.0 - constants::pi / 4.0).margin(0.01));
  // Moving one far-out grain does not change it (the median is robust, the grain is outside).
  p.position[0] = {1.0, 1.0};
  CHECK(core_porosity(p, {}) == Approx(n).margin(1e-3));
}
