// The pores' gas and the menisci's dissolved air (water.mode = full; water/pore_gas.hpp): each
// exchange of the explicit relaxation against its analytic single- or two-reservoir solution
// (eqs 4-11), and exact conservation of water, vapour and air through forced splits and merges of
// pores (docs/theory/pores.md, "Pores split and merge"; docs/theory/water_laws.md §9).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "wetgrain/capillary/gas_transfer.hpp"
#include "wetgrain/capillary/psychrometry.hpp"
#include "wetgrain/water/pore_gas.hpp"

using namespace wetgrain;
using namespace wetgrain::water;

namespace {

const capillary::WaterTransferParameters par;
const double RT = par.gas_constant * par.temperature;

// A pore about 20 um across in a sample 40 um thick (water_laws.md's example pore).
GasPore closed_pore(double free_area = 4e-10, Vec2 centroid = {0, 0}) {
  GasPore p;
  p.free_area = free_area;
  p.volume = free_area * 40e-6;
  p.centroid = centroid;
  return p;
}

GasPore exterior_pore() {
  GasPore p;
  p.open = true;
  return p;
}

}  // namespace

TEST_CASE("a closed pore's vapour relaxes to the psychrometric pressure of its meniscus (eqs 8-9)", "[pore_gas]") {
  // One closed pore, one meniscus at 90 kPa held as a reservoir (ds/dV = 0): eq 9 with the ideal
  // gas gives dp_v/dt = (RT/(M_w V)) K_vap A_LAT (p_v,eq - p_v), so p_v - p_v,eq decays as
  // exp(-t/tau), tau = M_w V / (R T K_vap A_LAT). The meniscus faces the pore on both sides here,
  // so all its interface counts.
  std::vector<GasPore> pores{exterior_pore(), closed_pore()};
  const double s = 90e3, area = 5.42e-11;  // A_LAT of a 20 um strict-contact bridge at 90 kPa
  const double peq = capillary::equilibrium_vapour_pressure(s, par);
  const double p0 = par.saturated_vapour_pressure;  // a wet pore: the meniscus condenses vapour
  pores[1].vapour_mass = capillary::vapour_concentration(p0, par) * pores[1].volume;
  GasMeniscus m;
  m.pores = {1, 1};
  m.interface_area = area;
  m.suction = s;
  m.dsuction_dvolume = 0.0;
  m.water_volume = 3.87e-17;
  std::vector<GasMeniscus> menisci{m};
  const double tau = par.water_molar_mass * pores[1].volume / (RT * par.vapour_kinetic * area);
  // The scale: 0.43 s, very slow next to the films (water_laws.md section 7).
  CHECK(tau == Approx(0.43).epsilon(0.05));
  const double dt = tau / 20.0;
  const double water0 = menisci[0].water_volume * par.water_density + pores[1].vapour_mass;
  for (int k = 1; k <= 60; ++k) {
    pore_gas_step(pores, {}, menisci, exterior_gas(s, par), dt, par);
    const double expected = peq + (p0 - peq) * std::exp(-k * dt / tau);
    // The pair update is the exact solution of the linear problem: only rounding (of p_v near
    // 2250 Pa, relative 1e-15, i.e. 1e-12 Pa) is left, against a difference of 1.5 Pa.
    REQUIRE(pore_vapour_pressure(pores[1], par) - peq == Approx(expected - peq).epsilon(1e-9));
    // Water (liquid + vapour) is conserved: what the pore loses the meniscus gains.
    REQUIRE(menisci[0].water_volume * par.water_density + pores[1].vapour_mass ==
            Approx(water0).epsilon(1e-15));
  }
  CHECK(menisci[0].water_volume > 3.87e-17);  // condensed
  // With the meniscus's own compliance (ds/dV < 0) the equilibrium is reached all the same:
  menisci[0].dsuction_dvolume = -7.0e-22;
  for (int k = 0; k < 400; ++k) pore_gas_step(pores, {}, menisci, exterior_gas(s, par), tau, par);
  CHECK(std::fabs(pore_vapour_pressure(pores[1], par) - peq) < 1e-9 * peq);
}

TEST_CASE("dissolved air tends to Henry's equilibrium (eqs 10-11)", "[pore_gas]") {
  const double area = 5.42e-11, volume = 3.87e-17;  // the 90 kPa bridge
  const double beta = par.henry_kinetic;
  SECTION("facing the exterior: eq 10 exactly") {
    std::vector<GasPore> pores{exterior_pore(), closed_pore()};
    GasMeniscus m;
    m.pores = {0, 0};
    m.interface_area = area;
    m.suction = 90e3;
    m.water_volume = volume;
    std::vector<GasMeniscus> menisci{m};
    const double ceq = capillary::henry_equilibrium_concentration(par.atmospheric_pressure, par);
    const double tau = capillary::dissolved_air_relaxation_time(area, volume, par);
    CHECK(tau == Approx(8.0e-3).epsilon(0.01));  // water_laws.md section 7
    double c = 0.0;
    GasStepResult total;
    for (int k = 0; k < 30; ++k) {
      const GasStepResult r = pore_gas_step(pores, {}, menisci, exterior_gas(90e3, par), tau / 5.0, par);
      total.air_inflow += r.air_inflow;
      c = capillary::dissolved_air_after_step(c, ceq, area, volume, tau / 5.0, par);
      // The paper's eq 10 over each step; the two forms differ only by rounding.
      REQUIRE(menisci[0].dissolved_air / volume == Approx(c).epsilon(1e-12));
    }
    CHECK(menisci[0].dissolved_air / volume == Approx(ceq * (1.0 - std::exp(-6.0))).epsilon(1e-12));
    CHECK(total.air_inflow == Approx(menisci[0].dissolved_air).epsilon(1e-14));  // counted as inflow
  }
  SECTION("in a closed pore: the pore's air pressure falls as the meniscus takes it") {
    std::vector<GasPore> pores{exterior_pore(), closed_pore(2e-12)};  // a tiny pore, so that it shows
    pores[1].air_mass = capillary::dry_air_density(par.atmospheric_pressure, par) * pores[1].volume;
    GasMeniscus m;
    m.pores = {1, 1};
    m.interface_area = area;
    m.suction = 90e3;
    m.water_volume = volume;
    // The pore's vapour in equilibrium with the meniscus, so that only air moves (the pore is as
    // small as the meniscus: evaporation would otherwise change V_w by 3e-5).
    pores[1].vapour_mass =
        capillary::vapour_concentration(capillary::equilibrium_vapour_pressure(90e3, par), par) * pores[1].volume;
    std::vector<GasMeniscus> menisci{m};
    // Two linear reservoirs: C_eq = k p_a, p_a = M_a R T/(M_air V_p); with alpha = k RT/(M_air V_p)
    // the equilibrium is C* = alpha M_tot / (1 + alpha V_w) and C - C_eq(p_a) decays at the rate
    // beta A (1/V_w + alpha).
    const double alpha = capillary::henry_equilibrium_concentration_derivative(par) * RT / par.air_molar_mass /
                         pores[1].volume;
    const double total = pores[1].air_mass;
    const double rate = beta * area * (1.0 / volume + alpha);
    const double dt = 0.2 / rate;
    const double gap0 = alpha * total;  // C_eq - C at the start (C = 0)
    for (int k = 1; k <= 100; ++k) {
      pore_gas_step(pores, {}, menisci, exterior_gas(90e3, par), dt, par);
      const double c = menisci[0].dissolved_air / volume;
      const double gap = capillary::henry_equilibrium_concentration(pore_dry_air_pressure(pores[1], par), par) - c;
      // Exact pair solution: rounding of C_eq (relative 1e-16 of 0.025 kg/m^3) against gap0.
      REQUIRE(gap == Approx(gap0 * std::exp(-rate * k * dt)).epsilon(1e-8).margin(1e-13 * gap0));
      REQUIRE(pores[1].air_mass + menisci[0].dissolved_air == Approx(total).epsilon(1e-15));
    }
    // After 20 relaxation times (e^-20 = 2e-9 of the gap left): Henry's equilibrium with the
    // pore's remaining air.
    const double c_star = alpha * total / (1.0 + alpha * volume);
    CHECK(menisci[0].dissolved_air / volume == Approx(c_star).epsilon(1e-8));
  }
}

TEST_CASE("two closed pores equalise their gas pressure and vapour (eqs 4-7)", "[pore_gas]") {
  std::vector<GasPore> pores{exterior_pore(), closed_pore(4e-10, {0, 0}), closed_pore(2e-10, {40e-6, 0})};
  const double rho_air = capillary::dry_air_density(par.atmospheric_pressure, par);
  pores[1].air_mass = 1.02 * rho_air * pores[1].volume;  // 2 % above 1 atm
  pores[2].air_mass = rho_air * pores[2].volume;
  const double cv = capillary::vapour_concentration(2000.0, par);
  pores[1].vapour_mass = cv * pores[1].volume;  // same vapour concentration: only air moves
  pores[2].vapour_mass = cv * pores[2].volume;
  const std::vector<GasConduit> conduits{{1, 2, {20e-6, 0}}};
  std::vector<GasMeniscus> none;
  const double K = capillary::convective_dry_air_mass_conductance(4e-10, 2e-10, 40e-6, par).conductance;
  const double c1 = RT / par.air_molar_mass / pores[1].volume, c2 = RT / par.air_molar_mass / pores[2].volume;
  const double rate = K * (c1 + c2);
  // Gas equalises in nanoseconds (water_laws.md: K_m = 2.1e-11 kg/(Pa s) for these pores).
  CHECK(1.0 / rate < 1e-7);
  auto gas_pressure = [&](const GasPore& p) {
    return pore_dry_air_pressure(p, par) + pore_vapour_pressure(p, par);
  };
  const double dp0 = gas_pressure(pores[1]) - gas_pressure(pores[2]);
  const double air_total = pores[1].air_mass + pores[2].air_mass;
  const double dt = 0.3 / rate;
  for (int k = 1; k <= 30; ++k) {
    pore_gas_step(pores, conduits, none, exterior_gas(90e3, par), dt, par);
    // Exact pair solution of eq 6; rounding of p (1e5 Pa x 1e-16) against dp0 = 2 kPa.
    REQUIRE(gas_pressure(pores[1]) - gas_pressure(pores[2]) ==
            Approx(dp0 * std::exp(-rate * k * dt)).epsilon(1e-8).margin(1e-10));
    REQUIRE(pores[1].air_mass + pores[2].air_mass == Approx(air_total).epsilon(1e-15));
  }
  // Vapour: eq 7, driven by the concentration, decays at K_D (1/V_1 + 1/V_2) whatever the air does.
  pores[1].vapour_mass = capillary::vapour_concentration(2250.0, par) * pores[1].volume;
  const double KD = capillary::vapour_diffusion_conductance(4e-10, 2e-10, 40e-6, par).conductance;
  const double vrate = KD * (1.0 / pores[1].volume + 1.0 / pores[2].volume);
  const double dc0 = pores[1].vapour_mass / pores[1].volume - pores[2].vapour_mass / pores[2].volume;
  const double vapour_total = pores[1].vapour_mass + pores[2].vapour_mass;
  for (int k = 1; k <= 20; ++k) {
    pore_gas_step(pores, conduits, none, exterior_gas(90e3, par), 0.25 / vrate, par);
    const double dc = pores[1].vapour_mass / pores[1].volume - pores[2].vapour_mass / pores[2].volume;
    REQUIRE(dc == Approx(dc0 * std::exp(-0.25 * k)).epsilon(1e-8).margin(1e-14 * dc0));
    REQUIRE(pores[1].vapour_mass + pores[2].vapour_mass == Approx(vapour_total).epsilon(1e-15));
  }
  // The convective step equalised the total pressures meanwhile (its rate is 1e4 x faster): what
  // is left is the vapour pressure difference the last diffusion step made, 1 - e^-0.25 of the
  // remaining e^-4.75 of the start's 250 Pa, i.e. 0.5 Pa.
  CHECK(std::fabs(gas_pressure(pores[1]) - gas_pressure(pores[2])) < 1.0);
  // A huge step (1e6 x the gas relaxation time) cannot overshoot: the exponential update.
  pores[1].air_mass *= 1.05;
  pore_gas_step(pores, conduits, none, exterior_gas(90e3, par), 1e6 / rate, par);
  // (the first huge step also equalised the vapour left over, which shifted p_v once more)
  pore_gas_step(pores, conduits, none, exterior_gas(90e3, par), 1e6 / rate, par);
  CHECK(std::fabs(gas_pressure(pores[1]) - gas_pressure(pores[2])) < 1e-9 * par.atmospheric_pressure);
}

TEST_CASE("a pore next to the exterior takes the exterior gas; exchanges are counted", "[pore_gas]") {
  std::vector<GasPore> pores{exterior_pore(), closed_pore(4e-10, {0, 0})};
  pores[1].air_mass = 0.9 * capillary::dry_air_density(par.atmospheric_pressure, par) * pores[1].volume;
  const ExteriorGas ext = exterior_gas(10e3, par);
  std::vector<GasMeniscus> none;
  const double air0 = pores[1].air_mass, vapour0 = pores[1].vapour_mass;
  GasStepResult sum;
  for (int k = 0; k < 200; ++k) {
    const GasStepResult r = pore_gas_step(pores, {{1, 0, {20e-6, 0}}}, none, ext, 1e-4, par);
    sum.air_inflow += r.air_inflow;
    sum.vapour_inflow += r.vapour_inflow;
  }
  CHECK(pore_vapour_pressure(pores[1], par) == Approx(ext.vapour_pressure).epsilon(1e-9));
  CHECK(pore_dry_air_pressure(pores[1], par) == Approx(ext.dry_air_pressure).epsilon(1e-9));
  CHECK(pores[1].air_mass - air0 == Approx(sum.air_inflow).epsilon(1e-12));
  CHECK(pores[1].vapour_mass - vapour0 == Approx(sum.vapour_inflow).epsilon(1e-12));
}

namespace {

// A hand-built field: a 4 x 4 square lattice of touching grains (nine square pores when every
// lattice bond is present), bonds switched on and off to force splits, merges, openings and
// closings of pores.
struct Lattice {
  static constexpr double R = 20e-6;
  std::vector<Vec2> centres;
  std::vector<double> radii;
  std::vector<std::pair<int, int>> all;
  Lattice() {
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        centres.push_back({2 * R * x, 2 * R * y});
        radii.push_back(R);
      }
    }
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        const int k = 4 * y + x;
        if (x < 3) all.emplace_back(k, k + 1);
        if (y < 3) all.emplace_back(k, k + 4);
      }
    }
    // The diagonals of the inner squares split them (bonds need not touch for the network).
    all.emplace_back(0, 5);
    all.emplace_back(6, 11);
    all.emplace_back(9, 14);
  }
  std::vector<std::pair<int, int>> bonds(const std::vector<char>& on) const {
    std::vector<std::pair<int, int>> out;
    for (std::size_t b = 0; b < all.size(); ++b) {
      if (on[b]) out.push_back(all[b]);
    }
    return out;
  }
};

}  // namespace

TEST_CASE("water, vapour and air are conserved through forced pore splits and merges", "[pore_gas]") {
  const Lattice lattice;
  const ExteriorGas ext = exterior_gas(90e3, par);
  std::vector<char> on(lattice.all.size(), 1);
  on[lattice.all.size() - 1] = 0;
  PoreField field;
  field.initialise(lattice.centres, lattice.radii, lattice.bonds(on), {}, 40e-6, &ext);
  REQUIRE(field.network.closed_pore_count() == 11);  // nine squares, two split by diagonals
  // Give every pore its own contents, some flooded, so that a wrong carry would show.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> factor(0.5, 1.5);
  for (std::size_t p = 1; p < field.content.size(); ++p) {
    field.content[p].vapour_mass *= factor(random);
    field.content[p].air_mass *= factor(random);
    if (p % 3 == 0) {
      field.content[p].flooded = true;
      field.content[p].water_volume = 1e-16 * factor(random);
    }
  }
  double vapour = field.vapour_total(), air = field.air_total(), water = field.water_total();
  double vapour_in = 0.0, air_in = 0.0, water_in = 0.0;
  int splits = 0, merges = 0, opened = 0, closed = 0;
  std::uniform_int_distribution<std::size_t> pick(0, lattice.all.size() - 1);
  for (int step = 0; step < 300; ++step) {
    const std::size_t b = pick(random);
    on[b] = !on[b];
    const CarryResult r = field.rebuild(lattice.centres, lattice.radii, lattice.bonds(on), {}, 40e-6, &ext);
    vapour_in += r.vapour_inflow;
    air_in += r.air_inflow;
    water_in += r.water_inflow;
    splits += r.splits;
    merges += r.merges;
    opened += r.opened;
    closed += r.closed;
    // Exact to rounding: each carry adds or splits the same doubles (the last part is the rest).
    INFO("step " << step << ", bond " << b << (on[b] ? " on" : " off"));
    REQUIRE(field.vapour_total() == Approx(vapour + vapour_in).epsilon(1e-14).margin(1e-14 * vapour));
    REQUIRE(field.air_total() == Approx(air + air_in).epsilon(1e-14).margin(1e-14 * air));
    REQUIRE(field.water_total() == Approx(water + water_in).margin(1e-14 * water));
    REQUIRE(field.content[field.network.exterior].vapour_mass == 0.0);
  }
  // The sequence did exercise every kind of change.
  CHECK(splits >= 3);
  CHECK(merges >= 3);
  CHECK(opened >= 3);
  CHECK(closed >= 3);
}

TEST_CASE("a split shares a pore's gas in proportion to volume, a merge sums it", "[pore_gas]") {
  const Lattice lattice;
  std::vector<char> on(lattice.all.size(), 1);
  const std::size_t diagonal = lattice.all.size() - 3;  // the diagonal 0-5 of the first square
  on[diagonal] = 0;
  PoreField field;
  const ExteriorGas ext = exterior_gas(90e3, par);
  field.initialise(lattice.centres, lattice.radii, lattice.bonds(on), {}, 40e-6, &ext);
  const int square = pore_containing(field.network, lattice.centres, {Lattice::R, Lattice::R});
  REQUIRE(square != field.network.exterior);
  field.content[square].air_mass *= 1.3;
  const double air = field.content[square].air_mass, volume = field.gas_volume[square];
  on[diagonal] = 1;  // split the square into two triangles
  field.rebuild(lattice.centres, lattice.radii, lattice.bonds(on), {}, 40e-6, &ext);
  const int a = pore_containing(field.network, lattice.centres, {1.5 * Lattice::R, 0.5 * Lattice::R});
  const int b = pore_containing(field.network, lattice.centres, {0.5 * Lattice::R, 1.5 * Lattice::R});
  REQUIRE(a != b);
  // Equal pressures after the split: masses in proportion to the volumes.
  CHECK(field.content[a].air_mass / field.gas_volume[a] == Approx(field.content[b].air_mass / field.gas_volume[b]).epsilon(1e-14));
  CHECK(field.content[a].air_mass + field.content[b].air_mass == Approx(air).epsilon(1e-15));
  CHECK(field.gas_volume[a] + field.gas_volume[b] == Approx(volume).epsilon(1e-12));
  field.content[a].air_mass *= 2.0;
  const double sum = field.content[a].air_mass + field.content[b].air_mass;
  on[diagonal] = 0;  // and merge them again
  field.rebuild(lattice.centres, lattice.radii, lattice.bonds(on), {}, 40e-6, &ext);
  const int merged = pore_containing(field.network, lattice.centres, {Lattice::R, Lattice::R});
  CHECK(field.content[merged].air_mass == Approx(sum).epsilon(1e-15));
}

TEST_CASE("film water carries its dissolved air upwind, and the boundary film brings Henry's 1 atm air",
          "[pore_gas]") {
  // Meniscus 0 holds 2e-17 m^3 at C = 0.02 kg/m^3, meniscus 1 holds 4e-17 m^3 at C = 0.01.
  std::vector<double> volumes{2e-17, 4e-17}, air{0.02 * 2e-17, 0.01 * 4e-17};
  const double cb = boundary_dissolved_air_concentration(par);
  CHECK(cb == Approx(0.02494).epsilon(1e-3));  // eq 11 at 1 atm (water_laws.md section 7)
  double inflow = 0.0;
  // 1e-17 into 1 from 0 (brings 0's concentration), then 5e-18 into 0 from the boundary film,
  // then 3e-18 out of 1 to the boundary film (takes 1's concentration at that moment).
  const std::vector<FilmTransfer> transfers{{1, 0, 1e-17}, {0, -1, 5e-18}, {1, -1, -3e-18}};
  carry_dissolved_air(transfers, volumes, air, cb, inflow);
  const double c1 = (0.01 * 4e-17 + 0.02 * 1e-17) / 5e-17;  // after the first transfer
  CHECK(air[1] == Approx(c1 * (5e-17 - 3e-18)).epsilon(1e-14));
  CHECK(air[0] == Approx(0.02 * 1e-17 + cb * 5e-18).epsilon(1e-14));
  CHECK(volumes[0] == Approx(1.5e-17).epsilon(1e-14));
  CHECK(volumes[1] == Approx(4.7e-17).epsilon(1e-14));
  CHECK(inflow == Approx(cb * 5e-18 - c1 * 3e-18).epsilon(1e-12));
  // Conservation: what is held now = what was held + what came in.
  CHECK(air[0] + air[1] == Approx(0.02 * 2e-17 + 0.01 * 4e-17 + inflow).epsilon(1e-14));
}
