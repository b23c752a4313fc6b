// Pore-pore gas convection (eqs 4-6) and vapour diffusion (eq 7); pore-meniscus evaporation
// (eq 9) and air dissolution (eqs 10-11). See gas_transfer.hpp and docs/theory/water_laws.md.
#include "wetgrain/capillary/gas_transfer.hpp"

#include <cmath>
#include <limits>

#include "water_law_checks.hpp"
#include "wetgrain/capillary/gas_exchange.hpp"
#include "wetgrain/capillary/psychrometry.hpp"

namespace wetgrain::capillary {

namespace {

using constants::pi;
using water_law_checks::require_finite;
using water_law_checks::require_non_negative;
using water_law_checks::require_positive;

// Eqs 4 and the l_eq rule, after checking the geometry.
struct Conduit {
  double area;    // A_eq [m^2]
  double length;  // l_eq [m]
};

Conduit checked_conduit(const char* law, double free_area_i, double free_area_j,
                        double centroid_distance, const WaterTransferParameters& parameters) {
  require_non_negative(law, "free_area_i", free_area_i);
  require_non_negative(law, "free_area_j", free_area_j);
  require_positive(law, "centroid_distance", centroid_distance);
  require_positive(law, "parameters.conduit_length_factor", parameters.conduit_length_factor);
  return {0.5 * (free_area_i + free_area_j), parameters.conduit_length_factor * centroid_distance};
}

// Eq 6 with K = A_eq^2 / (8 pi eta_a l_eq) (R_eq^4 = A_eq^2 / pi^2).
PoreConductance poiseuille_conductance(const char* law, double free_area_i, double free_area_j,
                                       double centroid_distance,
                                       const WaterTransferParameters& parameters) {
  const Conduit conduit =
      checked_conduit(law, free_area_i, free_area_j, centroid_distance, parameters);
  require_positive(law, "parameters.air_viscosity", parameters.air_viscosity);
  const double resistance_factor = 8.0 * pi * parameters.air_viscosity * conduit.length;
  PoreConductance conductance;
  conductance.conductance = conduit.area * conduit.area / resistance_factor;
  // dA_eq/dA_i = 1/2, so dK/dA_i = 2 A_eq (1/2) / (8 pi eta_a l_eq).
  conductance.dconductance_dfree_area = conduit.area / resistance_factor;
  conductance.dconductance_dcentroid_distance = -conductance.conductance / centroid_distance;
  return conductance;
}

}  // namespace

double exchange_rate_into_i(double conductance, double potential_i, double potential_j) {
  constexpr const char* law = "exchange_rate_into_i (eq 3)";
  require_non_negative(law, "conductance", conductance);
  require_finite(law, "potential_i", potential_i);
  require_finite(law, "potential_j", potential_j);
  return conductance * (potential_j - potential_i);
}

PoreConduit pore_conduit(double free_area_i, double free_area_j, double centroid_distance,
                         const WaterTransferParameters& parameters) {
  const Conduit conduit = checked_conduit("pore_conduit (eqs 4-5)", free_area_i, free_area_j,
                                          centroid_distance, parameters);
  return {conduit.area, std::sqrt(conduit.area / pi), conduit.length};
}

PoreConductance convective_gas_volume_conductance(double free_area_i, double free_area_j,
                                                  double centroid_distance,
                                                  const WaterTransferParameters& parameters) {
  return poiseuille_conductance("convective_gas_volume_conductance (eq 6)", free_area_i,
                                free_area_j, centroid_distance, parameters);
}

PoreConductance convective_dry_air_mass_conductance(double free_area_i, double free_area_j,
                                                    double centroid_distance,
                                                    const WaterTransferParameters& parameters) {
  PoreConductance conductance =
      poiseuille_conductance("convective_dry_air_mass_conductance (eq 6)", free_area_i,
                             free_area_j, centroid_distance, parameters);
  // Eq 6 counts volume at 1 atm: one normalised cubic metre holds rho_a(1 atm, T) of dry air.
  const double normal_density = dry_air_density(parameters.atmospheric_pressure, parameters);
  conductance.conductance *= normal_density;
  conductance.dconductance_dfree_area *= normal_density;
  conductance.dconductance_dcentroid_distance *= normal_density;
  return conductance;
}

PoreConductance vapour_diffusion_conductance(double free_area_i, double free_area_j,
                                             double centroid_distance,
                                             const WaterTransferParameters& parameters) {
  constexpr const char* law = "vapour_diffusion_conductance (eq 7)";
  const Conduit conduit =
      checked_conduit(law, free_area_i, free_area_j, centroid_distance, parameters);
  require_positive(law, "parameters.vapour_diffusivity", parameters.vapour_diffusivity);
  const double diffusivity_per_length = parameters.vapour_diffusivity / conduit.length;
  PoreConductance conductance;
  conductance.conductance = diffusivity_per_length * conduit.area;  // pi R_eq^2 = A_eq
  conductance.dconductance_dfree_area = 0.5 * diffusivity_per_length;
  conductance.dconductance_dcentroid_distance = -conductance.conductance / centroid_distance;
  return conductance;
}

MeniscusEvaporation meniscus_evaporation(double pore_vapour_pressure, double meniscus_suction,
                                         double interface_area,
                                         const WaterTransferParameters& parameters) {
  constexpr const char* law = "meniscus_evaporation (eq 9)";
  require_non_negative(law, "pore_vapour_pressure", pore_vapour_pressure);
  require_finite(law, "meniscus_suction", meniscus_suction);
  require_non_negative(law, "interface_area", interface_area);
  require_positive(law, "parameters.vapour_kinetic", parameters.vapour_kinetic);
  // The integrators' law (gas_exchange.hpp), checked.
  const GasLaw gas = GasLaw::of(parameters);
  MeniscusEvaporation evaporation;
  evaporation.equilibrium_vapour_pressure =
      equilibrium_vapour_pressure(meniscus_suction, parameters);
  const double kinetic_conductance = gas.evaporation_conductance(interface_area);  // [kg/(Pa s)]
  const double undersaturation = evaporation.equilibrium_vapour_pressure - pore_vapour_pressure;
  evaporation.vapour_flow_into_pore =
      gas.evaporation_flow(interface_area, evaporation.equilibrium_vapour_pressure, pore_vapour_pressure);
  evaporation.dflow_dvapour_pressure = -kinetic_conductance;
  evaporation.dflow_dsuction =
      kinetic_conductance * equilibrium_vapour_pressure_derivative(meniscus_suction, parameters);
  evaporation.dflow_dinterface_area = parameters.vapour_kinetic * undersaturation;
  return evaporation;
}

double dissolved_air_concentration_rate(double concentration, double equilibrium_concentration,
                                        double interface_area, double water_volume,
                                        const WaterTransferParameters& parameters) {
  constexpr const char* law = "dissolved_air_concentration_rate (eq 10)";
  require_non_negative(law, "concentration", concentration);
  require_non_negative(law, "equilibrium_concentration", equilibrium_concentration);
  require_non_negative(law, "interface_area", interface_area);
  require_positive(law, "water_volume", water_volume);
  require_positive(law, "parameters.henry_kinetic", parameters.henry_kinetic);
  return parameters.henry_kinetic * interface_area / water_volume *
         (equilibrium_concentration - concentration);
}

double dissolved_air_relaxation_time(double interface_area, double water_volume,
                                     const WaterTransferParameters& parameters) {
  constexpr const char* law = "dissolved_air_relaxation_time (eq 10)";
  require_non_negative(law, "interface_area", interface_area);
  require_positive(law, "water_volume", water_volume);
  require_positive(law, "parameters.henry_kinetic", parameters.henry_kinetic);
  // A submerged meniscus (no interface) never exchanges air with a pore.
  if (interface_area == 0.0) return std::numeric_limits<double>::infinity();
  return water_volume / (parameters.henry_kinetic * interface_area);
}

double dissolved_air_after_step(double concentration_start, double equilibrium_concentration,
                                double interface_area, double water_volume, double time_step,
                                const WaterTransferParameters& parameters) {
  constexpr const char* law = "dissolved_air_after_step (eq 10)";
  require_non_negative(law, "concentration_start", concentration_start);
  require_non_negative(law, "equilibrium_concentration", equilibrium_concentration);
  require_non_negative(law, "interface_area", interface_area);
  require_positive(law, "water_volume", water_volume);
  require_non_negative(law, "time_step", time_step);
  require_positive(law, "parameters.henry_kinetic", parameters.henry_kinetic);
  const double exponent = -parameters.henry_kinetic * interface_area / water_volume * time_step;
  // 1 - exp(x) = -expm1(x): accurate for the small steps of an integrator, where 1 - exp would
  // cancel; exactly 1 once exp underflows, so the result is then C_eq.
  const double fraction_reached = -std::expm1(exponent);
  return concentration_start + (equilibrium_concentration - concentration_start) * fraction_reached;
}

DissolvedAirExchange dissolved_air_exchange(double dry_air_pressure, double concentration,
                                            double interface_area,
                                            const WaterTransferParameters& parameters) {
  constexpr const char* law = "dissolved_air_exchange (eqs 10-11)";
  require_non_negative(law, "dry_air_pressure", dry_air_pressure);
  require_non_negative(law, "concentration", concentration);
  require_non_negative(law, "interface_area", interface_area);
  require_positive(law, "parameters.henry_kinetic", parameters.henry_kinetic);
  // The integrators' law (gas_exchange.hpp), checked.
  const GasLaw gas = GasLaw::of(parameters);
  DissolvedAirExchange exchange;
  exchange.equilibrium_concentration = henry_equilibrium_concentration(dry_air_pressure, parameters);
  const double kinetic_conductance = gas.dissolution_conductance(interface_area);  // [m^3/s]
  const double deficit = exchange.equilibrium_concentration - concentration;
  exchange.air_flow_into_meniscus = gas.dissolution_flow(interface_area, dry_air_pressure, concentration);
  exchange.dflow_dconcentration = -kinetic_conductance;
  exchange.dflow_ddry_air_pressure = kinetic_conductance * gas.henry_slope;
  exchange.dflow_dinterface_area = parameters.henry_kinetic * deficit;
  return exchange;
}

}  // namespace wetgrain::capillary
