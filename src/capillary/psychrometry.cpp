// Psychrometric law (eq 8), ideal-gas concentrations and Henry's law (eq 11).
// See psychrometry.hpp and docs/theory/water_laws.md.
#include "wetgrain/capillary/psychrometry.hpp"

#include <cmath>

#include "water_law_checks.hpp"

namespace wetgrain::capillary {

namespace {

using water_law_checks::require_finite;
using water_law_checks::require_non_negative;
using water_law_checks::require_positive;

// R T [J/mol], after checking the two parameters it is made of.
double molar_thermal_energy(const char* law, const WaterTransferParameters& parameters) {
  require_positive(law, "parameters.temperature", parameters.temperature);
  require_positive(law, "parameters.gas_constant", parameters.gas_constant);
  return parameters.gas_constant * parameters.temperature;
}

// rho_w R T / M_w [Pa]: the suction at which p_v,eq falls by a factor e (about 1.35e8 Pa).
double kelvin_pressure(const char* law, const WaterTransferParameters& parameters) {
  const double thermal = molar_thermal_energy(law, parameters);
  require_positive(law, "parameters.water_density", parameters.water_density);
  require_positive(law, "parameters.water_molar_mass", parameters.water_molar_mass);
  return parameters.water_density * thermal / parameters.water_molar_mass;
}

}  // namespace

double equilibrium_vapour_pressure(double suction, const WaterTransferParameters& parameters) {
  constexpr const char* law = "equilibrium_vapour_pressure (eq 8)";
  require_finite(law, "suction", suction);
  require_positive(law, "parameters.saturated_vapour_pressure",
                   parameters.saturated_vapour_pressure);
  return parameters.saturated_vapour_pressure * std::exp(-suction / kelvin_pressure(law, parameters));
}

double equilibrium_vapour_pressure_derivative(double suction,
                                              const WaterTransferParameters& parameters) {
  constexpr const char* law = "equilibrium_vapour_pressure_derivative (eq 8)";
  require_finite(law, "suction", suction);
  require_positive(law, "parameters.saturated_vapour_pressure",
                   parameters.saturated_vapour_pressure);
  const double scale = kelvin_pressure(law, parameters);
  return -parameters.saturated_vapour_pressure * std::exp(-suction / scale) / scale;
}

double suction_from_vapour_pressure(double vapour_pressure,
                                    const WaterTransferParameters& parameters) {
  constexpr const char* law = "suction_from_vapour_pressure (eq 8)";
  // p_v = 0 would be an infinite suction: no water can be in equilibrium with perfectly dry gas.
  require_positive(law, "vapour_pressure", vapour_pressure);
  require_positive(law, "parameters.saturated_vapour_pressure",
                   parameters.saturated_vapour_pressure);
  return -kelvin_pressure(law, parameters) *
         std::log(vapour_pressure / parameters.saturated_vapour_pressure);
}

double vapour_concentration(double vapour_pressure, const WaterTransferParameters& parameters) {
  constexpr const char* law = "vapour_concentration";
  require_non_negative(law, "vapour_pressure", vapour_pressure);
  require_positive(law, "parameters.water_molar_mass", parameters.water_molar_mass);
  return vapour_pressure * parameters.water_molar_mass / molar_thermal_energy(law, parameters);
}

double vapour_pressure_from_concentration(double concentration,
                                          const WaterTransferParameters& parameters) {
  constexpr const char* law = "vapour_pressure_from_concentration";
  require_non_negative(law, "concentration", concentration);
  require_positive(law, "parameters.water_molar_mass", parameters.water_molar_mass);
  return concentration * molar_thermal_energy(law, parameters) / parameters.water_molar_mass;
}

double dry_air_density(double dry_air_pressure, const WaterTransferParameters& parameters) {
  constexpr const char* law = "dry_air_density";
  require_non_negative(law, "dry_air_pressure", dry_air_pressure);
  require_positive(law, "parameters.air_molar_mass", parameters.air_molar_mass);
  return dry_air_pressure * parameters.air_molar_mass / molar_thermal_energy(law, parameters);
}

double dry_air_pressure_from_density(double density, const WaterTransferParameters& parameters) {
  constexpr const char* law = "dry_air_pressure_from_density";
  require_non_negative(law, "density", density);
  require_positive(law, "parameters.air_molar_mass", parameters.air_molar_mass);
  return density * molar_thermal_energy(law, parameters) / parameters.air_molar_mass;
}

double henry_equilibrium_concentration(double dry_air_pressure,
                                       const WaterTransferParameters& parameters) {
  constexpr const char* law = "henry_equilibrium_concentration (eq 11)";
  require_non_negative(law, "dry_air_pressure", dry_air_pressure);
  return dry_air_pressure * henry_equilibrium_concentration_derivative(parameters);
}

double henry_equilibrium_concentration_derivative(const WaterTransferParameters& parameters) {
  constexpr const char* law = "henry_equilibrium_concentration (eq 11)";
  require_positive(law, "parameters.henry_mass_ratio", parameters.henry_mass_ratio);
  require_positive(law, "parameters.henry_constant", parameters.henry_constant);
  require_positive(law, "parameters.water_density", parameters.water_density);
  return parameters.henry_mass_ratio * parameters.water_density / parameters.henry_constant;
}

}  // namespace wetgrain::capillary
