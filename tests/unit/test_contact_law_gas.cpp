// The gas exchanges' one law (capillary/gas_exchange.hpp): the ideal-gas potentials, the rates
// equal to the checked laws of gas_transfer.hpp, the meniscus side's partial derivatives against
// central finite differences through a real toroidal bridge, and the explicit step's exact
// two-reservoir integral in its limits.
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/capillary/gas_exchange.hpp"
#include "wetgrain/capillary/gas_transfer.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/water/pore_gas.hpp"

using namespace wetgrain;
using capillary::GasLaw;

TEST_CASE("gas law: ideal-gas potentials and the checked laws' rates") {
  const capillary::WaterTransferParameters par;
  const GasLaw law = GasLaw::of(par);
  CHECK(law.vapour == Approx(par.gas_constant * par.temperature / par.water_molar_mass).epsilon(1e-15));
  CHECK(law.air == Approx(par.gas_constant * par.temperature / par.air_molar_mass).epsilon(1e-15));
  const double mv = 3e-17, ma = 2e-15, V = 1e-14;
  // p_g = p_v + p_a (to rounding), and each agrees with psychrometry's conversions.
  CHECK(law.gas_pressure(mv, ma, V) ==
        Approx(law.vapour_pressure(mv, V) + law.dry_air_pressure(ma, V)).epsilon(1e-15));
  CHECK(law.vapour_pressure(mv, V) == Approx(capillary::vapour_pressure_from_concentration(mv / V, par)).epsilon(1e-14));
  CHECK(law.dry_air_pressure(ma, V) == Approx(capillary::dry_air_pressure_from_density(ma / V, par)).epsilon(1e-14));
  CHECK(law.henry_concentration(par.atmospheric_pressure) ==
        capillary::henry_equilibrium_concentration(par.atmospheric_pressure, par));
  // The checked laws are this law: the same rates to the bit.
  const double pv = 1800.0, s = 5e4, area = 3e-11, pa = 9e4, c = 0.01;
  const double peq = capillary::equilibrium_vapour_pressure(s, par);
  CHECK(capillary::meniscus_evaporation(pv, s, area, par).vapour_flow_into_pore == law.evaporation_flow(area, peq, pv));
  CHECK(capillary::dissolved_air_exchange(pa, c, area, par).air_flow_into_meniscus == law.dissolution_flow(area, pa, c));
  // Eq 3's sign: a pore below equilibrium gains vapour; a meniscus below Henry's C_eq gains air.
  CHECK(law.evaporation_flow(area, peq, 0.5 * peq) > 0.0);
  CHECK(law.dissolution_flow(area, pa, 0.5 * law.henry_concentration(pa)) > 0.0);
  CHECK(GasLaw::dry_air_flow(2.0, 1.0, 4.0) == 6.0);
  CHECK(GasLaw::vapour_flow(2.0, 4.0, 1.0) == -6.0);
}

TEST_CASE("gas law: a meniscus side's partial derivatives match finite differences") {
  const capillary::WaterTransferParameters par;
  const GasLaw law = GasLaw::of(par);
  const double r = 20e-6, gap0 = 1e-7;
  capillary::PairGeometry g{r, r, gap0, 0.0, 0.0727};
  const double V0 = capillary::toroidal_from_suction(g, 5e4).volume;
  const double M0 = 0.8 * law.henry_concentration(par.atmospheric_pressure) * V0;  // dissolved air [kg]
  const double pore_volume = 4e-14, mv0 = 0.9 * capillary::vapour_concentration(2250.0, par) * pore_volume;
  const double ma0 = 1.1 * capillary::dry_air_density(par.atmospheric_pressure, par) * pore_volume;
  // x = (V, gap, M, m_v, m_a) -> (E, H) and the analytic partials.
  auto rates = [&](const double* x, capillary::MeniscusSideRates* analytic) {
    capillary::PairGeometry gg = g;
    gg.gap = x[1];
    capillary::BridgeDerivatives d;
    const capillary::BridgeState b = capillary::toroidal_from_volume(gg, x[0], &d);
    capillary::MeniscusSideInputs in = capillary::meniscus_inputs(b, d, par);
    in.share = 0.5;
    in.water_volume = x[0];
    in.dissolved_air = x[2];
    in.vapour_pressure = law.vapour_pressure(x[3], pore_volume);
    in.dry_air_pressure = law.dry_air_pressure(x[4], pore_volume);
    in.pore_volume = pore_volume;
    const capillary::MeniscusSideRates out = capillary::meniscus_side_rates(law, in);
    if (analytic) *analytic = out;
    // The rates as the right-hand side computes them.
    const double area = in.share * in.interface_area;
    return std::make_pair(law.evaporation_flow(area, in.equilibrium_vapour_pressure, in.vapour_pressure),
                          law.dissolution_flow(area, in.dry_air_pressure, x[2] / x[0]));
  };
  const double x0[5] = {V0, gap0, M0, mv0, ma0};
  capillary::MeniscusSideRates a;
  const auto [E0, H0] = rates(x0, &a);
  CHECK(a.evaporation == E0);
  CHECK(a.dissolution == H0);
  const double analytic_E[5] = {a.dE_dV, a.dE_dgap, 0.0, a.dE_dvapour, 0.0};
  const double analytic_H[5] = {a.dH_dV, a.dH_dgap, a.dH_dair, 0.0, a.dH_dpore_air};
  for (int k = 0; k < 5; ++k) {
    const double h = 1e-5 * x0[k];
    double xp[5], xm[5];
    for (int e = 0; e < 5; ++e) xp[e] = xm[e] = x0[e];
    xp[k] += h;
    xm[k] -= h;
    const auto p = rates(xp, nullptr), m = rates(xm, nullptr);
    const double fd_E = (p.first - m.first) / (2.0 * h), fd_H = (p.second - m.second) / (2.0 * h);
    INFO("variable " << k);
    // Central differences: truncation ~(1e-5)^2, the bridge solve's 1e-13 relative over the 1e-5
    // step ~1e-8; 1e-6 relative, with a margin of 1e-9 of the rate's scale per unit variable.
    CHECK(analytic_E[k] == Approx(fd_E).epsilon(1e-6).margin(1e-9 * std::fabs(E0 / x0[k])));
    CHECK(analytic_H[k] == Approx(fd_H).epsilon(1e-6).margin(1e-9 * std::fabs(H0 / x0[k])));
  }
  // A flooded exterior (factor 0) gives zero rates and zero entries.
  capillary::MeniscusSideInputs off;
  off.factor = 0.0;
  off.interface_area = 1e-11;
  off.water_volume = V0;
  off.equilibrium_vapour_pressure = 2000.0;
  const capillary::MeniscusSideRates z = capillary::meniscus_side_rates(law, off);
  CHECK(z.evaporation == 0.0);
  CHECK(z.dE_dV == 0.0);
  CHECK(z.dH_dair == 0.0);
}

TEST_CASE("gas law: the explicit step's exact two-reservoir transfer in its limits") {
  const double K = 2e-3, pi = 100.0, pj = 300.0, ci = 5.0, cj = 3.0;
  // A short step: the rate times dt (relative error ~ K (ci + cj) dt / 2).
  const double dt = 1e-9;
  CHECK(water::two_reservoir_transfer(K, pi, pj, ci, cj, dt) == Approx(K * (pj - pi) * dt).epsilon(1e-10));
  // A long step: the two potentials equalise, amount = (pj - pi) / (ci + cj).
  CHECK(water::two_reservoir_transfer(K, pi, pj, ci, cj, 1e6) == Approx((pj - pi) / (ci + cj)).epsilon(1e-15));
  // No capacity (reservoirs of fixed potential): the linear rate.
  CHECK(water::two_reservoir_transfer(K, pi, pj, 0.0, 0.0, 2.0) == K * (pj - pi) * 2.0);
}
