// The divergence checks of model/state_checks.hpp: a non-finite number anywhere in the state is
// found and named; the energy audit's bound holds on a free flight and fails on made-up energy.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "wetgrain/model/state_checks.hpp"

using namespace wetgrain;

namespace {

GranularModel two_grains() {
  GranularModel m;
  m.particles.add({0.0, 0.0}, 1e-5, 2650);
  m.particles.add({3e-5, 0.0}, 1e-5, 2650);
  m.settings.law = ContactParameters::stiff();
  m.apply_boundary_stress = false;
  Contact c;
  c.i = 0;
  c.j = 1;
  c.gap = 1e-5;
  m.contacts.push_back(c);
  return m;
}

}  // namespace

TEST_CASE("a non-finite number anywhere in the state is found and named", "[state_checks]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GranularModel m = two_grains();
  CHECK(first_non_finite(m).empty());
  m.particles.velocity[1].y = nan;
  CHECK(first_non_finite(m) == "the velocity of grain 1 is not finite");
  m = two_grains();
  m.particles.spin[0] = std::numeric_limits<double>::infinity();
  CHECK(first_non_finite(m) == "the spin of grain 0 is not finite");
  m = two_grains();
  m.contacts[0].meniscus_volume = nan;
  CHECK(first_non_finite(m).find("meniscus water of contact 0-1") != std::string::npos);
  m = two_grains();
  m.grain_water = {0.0, nan};
  CHECK(first_non_finite(m) == "the film water of grain 1 is not finite");
}

TEST_CASE("the energy audit: a free flight keeps its energy, energy from nowhere exceeds the bound", "[state_checks]") {
  GranularModel m = two_grains();
  m.particles.velocity[0] = {1e-3, 0.0};
  EnergyAudit audit(m);
  const double k0 = audit.kinetic();
  REQUIRE(k0 > 0.0);
  m.particles.position[0].x += 1e-9;  // free flight: nothing changes the energy
  audit.update(m);
  CHECK(audit.available() == Approx(k0).epsilon(1e-15));
  CHECK_FALSE(audit.exceeded(2.0));
  m.particles.velocity[1] = {0.0, 2e-3};  // four times the start's energy, from no work at all
  audit.update(m);
  CHECK(audit.kinetic() == Approx(5.0 * k0 * m.particles.mass[1] / m.particles.mass[0]).epsilon(1e-12));
  CHECK(audit.exceeded(2.0));
}
