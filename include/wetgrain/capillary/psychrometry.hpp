#pragma once
// Thermodynamic equilibria of the water transfer: the psychrometric law (paper eq 8), the
// ideal-gas law for vapour and dry air in the pores, and Henry's law for dissolved air (eq 11).
// docs/theory/water_laws.md §3 (eq 8, ideal gas, eq 11). Pure functions, SI in and SI out.
//
// Pressures are absolute partial pressures [Pa]; suction s = p_a - p_w [Pa] is a pressure
// difference and may be negative (water above air pressure). Every function throws
// std::invalid_argument naming the argument and its value when an input, or a parameter it
// uses, is not admissible.
#include "wetgrain/capillary/water_parameters.hpp"

namespace wetgrain::capillary {

// Eq 8, psychrometric (Kelvin) law: the vapour pressure in equilibrium with water at suction s,
//   p_v,eq(s) = p_v0 exp(-s M_w / (rho_w R T)).
// The paper writes the exponent as -g s/(R_g T) with s as a head; with s in Pa it is the form
// above (docs/theory/water_laws.md §3, "Psychrometric law, eq 8"). suction [Pa], any finite value -> p_v,eq [Pa], > 0.
// Uses temperature, gas_constant, water_molar_mass, water_density, saturated_vapour_pressure.
double equilibrium_vapour_pressure(double suction, const WaterTransferParameters& parameters = {});

// d p_v,eq / d s = -p_v,eq(s) M_w / (rho_w R T). suction [Pa] -> [Pa/Pa] = [-], < 0.
double equilibrium_vapour_pressure_derivative(double suction,
                                              const WaterTransferParameters& parameters = {});

// Inverse of eq 8: the suction in equilibrium with vapour pressure p_v,
//   s = -(rho_w R T / M_w) ln(p_v / p_v0).
// vapour_pressure [Pa], > 0 -> suction [Pa]; negative above p_v0 (supersaturated gas).
// Conditioning: near p_v0 the logarithm loses relative accuracy in s (s -> p -> s is exact to
// about 1e-16 x rho_w R T / M_w = 1e-8 Pa absolute, not relative to s).
double suction_from_vapour_pressure(double vapour_pressure,
                                    const WaterTransferParameters& parameters = {});

// Ideal gas: mass concentration of water vapour at partial pressure p_v,
//   C_vap = p_v M_w / (R T).  vapour_pressure [Pa], >= 0 -> C_vap [kg/m^3].
double vapour_concentration(double vapour_pressure, const WaterTransferParameters& parameters = {});

// Inverse of vapour_concentration: p_v = C_vap R T / M_w. concentration [kg/m^3], >= 0 -> [Pa].
double vapour_pressure_from_concentration(double concentration,
                                          const WaterTransferParameters& parameters = {});

// Ideal gas: density of dry air at partial pressure p_a, rho_a = p_a M_a / (R T).
// dry_air_pressure [Pa], >= 0 -> rho_a [kg/m^3] (about 1.204 at 1 atm and 293 K).
double dry_air_density(double dry_air_pressure, const WaterTransferParameters& parameters = {});

// Inverse of dry_air_density: p_a = rho_a R T / M_a. density [kg/m^3], >= 0 -> [Pa].
double dry_air_pressure_from_density(double density,
                                     const WaterTransferParameters& parameters = {});

// Eq 11, Henry's law: mass concentration of air dissolved in water in equilibrium with dry air
// at partial pressure p_a,
//   C_air,eq = 1.6 (p_a / C_H) rho_w.
// p_a/C_H is the mole fraction of air in the water (C_H is Henry's constant in the pressure /
// mole-fraction form, 6.5e9 Pa, docs/theory/water_laws.md §5, corrections), and 1.6 ~ M_a/M_w = 1.608 turns it into
// a mass ratio. At p_a = 1 atm: 0.0249 kg/m^3, the known solubility of air in water.
// dry_air_pressure [Pa], >= 0 -> C_air,eq [kg/m^3].
// Uses henry_mass_ratio, henry_constant, water_density.
double henry_equilibrium_concentration(double dry_air_pressure,
                                       const WaterTransferParameters& parameters = {});

// d C_air,eq / d p_a = 1.6 rho_w / C_H, a constant (eq 11 is linear) [kg/(m^3 Pa)].
double henry_equilibrium_concentration_derivative(const WaterTransferParameters& parameters = {});

}  // namespace wetgrain::capillary
