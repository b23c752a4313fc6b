#pragma once
// The gas phase's exchanges (eqs 4-11) as functions of the integrators' states, written once for
// both integrators: the explicit relaxation step (water::pore_gas_step, which integrates each
// exchange exactly over its step from the rate's conductance, potentials and capacities with
// water::two_reservoir_transfer) and the
// implicit system's right-hand side and Jacobian (MechanicsSystem::gas_rhs / gas_jacobian, which
// take the rates and their partial derivatives from here). docs/theory/water_laws.md section 9.
//
// Unlike the checked laws of gas_transfer.hpp (which reject negative pressures), these take the
// integrators' trial states as they come: a state within its tolerance of zero may be slightly
// negative. Each expression keeps one floating-point operation order.
//
// Every exchange has eq 3's form, rate into i = K (p_j - p_i); a species' potential p is linear in
// the masses, p = coefficient M / V, so that d(rate)/dM_i = -K coefficient_i / V_i (the
// "sensitivity" below) and its capacity dp/dM = coefficient / V.
#include "wetgrain/capillary/bridge.hpp"
#include "wetgrain/capillary/psychrometry.hpp"
#include "wetgrain/capillary/water_parameters.hpp"

namespace wetgrain::capillary {

// The constants the gas exchanges use, derived once from the scene's transfer parameters.
struct GasLaw {
  double vapour = 0.0;  // R T / M_w: dp_v / d(M_v / V), ideal gas [Pa m^3/kg]
  double air = 0.0;     // R T / M_a: dp_a / d(M_a / V) [Pa m^3/kg]
  double henry_slope = 0.0;     // dC_eq/dp_a, Henry's law (eq 11) [kg/(m^3 Pa)]
  double vapour_kinetic = 0.0;  // K_vap, eq 9 [kg/(N s)]
  double henry_kinetic = 0.0;   // beta_H, eq 10 [m/s]
  double water_density = 0.0;   // rho_w [kg/m^3]

  static GasLaw of(const WaterTransferParameters& p) {
    GasLaw law;
    const double RT = p.gas_constant * p.temperature;
    law.vapour = RT / p.water_molar_mass;
    law.air = RT / p.air_molar_mass;
    law.henry_slope = henry_equilibrium_concentration_derivative(p);
    law.vapour_kinetic = p.vapour_kinetic;
    law.henry_kinetic = p.henry_kinetic;
    law.water_density = p.water_density;
    return law;
  }

  // --- a closed pore's gas (ideal gas at its volume) -----------------------------------------
  double gas_pressure(double vapour_mass, double air_mass, double volume) const {
    return (vapour_mass * vapour + air_mass * air) / volume;  // p_g = p_v + p_a
  }
  double vapour_pressure(double vapour_mass, double volume) const { return vapour_mass * vapour / volume; }
  double dry_air_pressure(double air_mass, double volume) const { return air_mass * air / volume; }
  static double vapour_concentration(double vapour_mass, double volume) { return vapour_mass / volume; }
  // Henry's law (eq 11) is linear, C_eq = slope p_a: written as such, so that a trial state with a
  // slightly negative pore air is not an error.
  double henry_concentration(double dry_air_pressure) const { return henry_slope * dry_air_pressure; }

  // --- pore <-> pore (eqs 4-7): K_a and K_v are the conduit's (gas_transfer.hpp) -------------
  // Dry air into i by Poiseuille convection, driven by the total gas pressure (eqs 4-6).
  static double dry_air_flow(double air_conductance, double gas_pressure_i, double gas_pressure_j) {
    return air_conductance * (gas_pressure_j - gas_pressure_i);
  }
  // Vapour into i by Fick diffusion, driven by the vapour concentration (eq 7).
  static double vapour_flow(double vapour_conductance, double concentration_i, double concentration_j) {
    return vapour_conductance * (concentration_j - concentration_i);
  }
  // |d(rate)/dM| of a rate K (p_j - p_i) through p = coefficient M / V: K coefficient / V.
  static double sensitivity(double conductance, double coefficient, double volume) {
    return conductance * coefficient / volume;
  }

  // --- pore <-> meniscus (eqs 8-11), over the interface area A facing the pore --------------
  // Eq 9: K_vap A, the conductance of evaporation into the pore, driven by p_v,eq(s) - p_v.
  double evaporation_conductance(double area) const { return vapour_kinetic * area; }
  // Eq 10: beta_H A, the conductance of dissolution into the meniscus, driven by C_eq(p_a) - C.
  double dissolution_conductance(double area) const { return henry_kinetic * area; }
  // Vapour into the pore from the meniscus [kg/s] (its water loses it / rho_w).
  double evaporation_flow(double area, double equilibrium_vapour_pressure, double vapour_pressure) const {
    return evaporation_conductance(area) * (equilibrium_vapour_pressure - vapour_pressure);
  }
  // Air into the meniscus from the pore [kg/s].
  double dissolution_flow(double area, double dry_air_pressure, double concentration) const {
    return dissolution_conductance(area) * (henry_concentration(dry_air_pressure) - concentration);
  }
};

// The rates of one meniscus side and their partial derivatives in the implicit system's
// variables: the meniscus's water V and dissolved air M, the pair's gap (through the bridge at
// fixed V), and the pore's vapour and dry air. `factor` is 1, or 0 for a flooded exterior (the
// entries are then emitted as zeros); `share` is the side's fraction of A_LAT.
struct MeniscusSideRates {
  double evaporation = 0.0, dissolution = 0.0;  // E into the pore, H into the meniscus [kg/s]
  double dE_dV = 0.0, dE_dgap = 0.0, dE_dvapour = 0.0;
  double dH_dV = 0.0, dH_dgap = 0.0, dH_dair = 0.0, dH_dpore_air = 0.0;
};
struct MeniscusSideInputs {
  double factor = 1.0, share = 1.0;
  double interface_area = 0.0;           // A_LAT of the whole meniscus [m^2]
  double darea_dvolume = 0.0, darea_dgap = 0.0;          // at fixed V / along V
  double dsuction_dvolume = 0.0, dsuction_dgap = 0.0;    // at fixed V / along V
  double equilibrium_vapour_pressure = 0.0, dpeq_dsuction = 0.0;  // eq 8 at the meniscus's suction
  double vapour_pressure = 0.0, dry_air_pressure = 0.0;  // the pore's (or the exterior's)
  double water_volume = 0.0, dissolved_air = 0.0;       // the meniscus's V, M
  double pore_volume = 0.0;  // the pore's gas volume; 0 for the exterior (no pore derivatives)
};
// The meniscus's own inputs from its bridge (solved from its volume V with derivatives): the
// interface area and suction and their sensitivities, and eq 8's p_v,eq at that suction. The
// side's share, factor and the pore's (or exterior's) pressures are the caller's.
inline MeniscusSideInputs meniscus_inputs(const BridgeState& bridge, const BridgeDerivatives& d,
                                          const WaterTransferParameters& parameters) {
  MeniscusSideInputs in;
  in.interface_area = bridge.interface_area;
  in.darea_dvolume = d.darea_dvolume;
  in.darea_dgap = d.darea_dgap_at_volume;
  in.dsuction_dvolume = d.dsuction_dvolume;
  in.dsuction_dgap = d.dsuction_dgap_at_volume;
  in.equilibrium_vapour_pressure = equilibrium_vapour_pressure(bridge.suction, parameters);
  in.dpeq_dsuction = equilibrium_vapour_pressure_derivative(bridge.suction, parameters);
  return in;
}
inline MeniscusSideRates meniscus_side_rates(const GasLaw& law, const MeniscusSideInputs& in) {
  MeniscusSideRates r;
  const double area = in.share * in.interface_area;
  const double concentration = in.dissolved_air / in.water_volume;
  const double ceq = law.henry_concentration(in.dry_air_pressure);
  const double undersaturation = in.equilibrium_vapour_pressure - in.vapour_pressure;
  const double deficit = ceq - concentration;
  const double Kv = in.factor * law.vapour_kinetic, Kh = in.factor * law.henry_kinetic;
  r.evaporation = Kv * area * undersaturation;
  r.dissolution = Kh * area * deficit;
  r.dE_dV = Kv * (in.share * in.darea_dvolume * undersaturation + area * in.dpeq_dsuction * in.dsuction_dvolume);
  r.dE_dgap = Kv * (in.share * in.darea_dgap * undersaturation + area * in.dpeq_dsuction * in.dsuction_dgap);
  r.dH_dV = Kh * (in.share * in.darea_dvolume * deficit +
                  area * in.dissolved_air / (in.water_volume * in.water_volume));
  r.dH_dgap = Kh * in.share * in.darea_dgap * deficit;
  r.dH_dair = -Kh * area / in.water_volume;
  if (in.pore_volume > 0.0) {
    r.dE_dvapour = -GasLaw::sensitivity(Kv * area, law.vapour, in.pore_volume);
    r.dH_dpore_air = GasLaw::sensitivity(Kh * area * law.henry_slope, law.air, in.pore_volume);
  }
  return r;
}

}  // namespace wetgrain::capillary
