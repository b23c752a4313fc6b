#pragma once
// Parameters of the water-transfer laws (paper eqs 3-14, Table II; docs/theory/water_laws.md §5).
//
// One aggregate so that a scene file can change any entry in one place; every default is the
// Table II value (with the corrections of docs/theory/water_laws.md §5, see physics/constants.hpp) or a decision listed there.
// SI units throughout. The laws in psychrometry.hpp, film.hpp and gas_transfer.hpp take it as
// their last argument, defaulted to these values, and reject (std::invalid_argument) the entries
// they use when those are not admissible.
#include "wetgrain/physics/constants.hpp"

namespace wetgrain::capillary {

struct WaterTransferParameters {
  // --- thermodynamics (eqs 8, 11 and the ideal-gas law) ---------------------------------
  double temperature = constants::temperature;                    // T [K]
  double gas_constant = constants::gas_constant;                  // R [J/(mol K)] (CORRECTED)
  double water_molar_mass = constants::water_molar_mass;          // M_w [kg/mol]
  double air_molar_mass = constants::air_molar_mass;              // M_a [kg/mol]
  double water_density = constants::water_density;                // rho_w [kg/m^3]
  double gravity = constants::gravity;                            // g [m/s^2], suction -> head
  double saturated_vapour_pressure = constants::saturated_vapour_pressure;  // p_v0 [Pa], eq 8
  double atmospheric_pressure = constants::atmospheric_pressure;  // 1 atm [Pa], eqs 6, 11

  // --- dissolved air (eqs 10, 11, 14) ------------------------------------------------------
  double henry_constant = constants::henry_constant;  // C_H [Pa] (CORRECTED)
  // The paper's factor 1.6 in eq 11: the ratio of molar masses M_a/M_w = 1.608, which turns the
  // mole fraction p_a/C_H into a mass ratio. Kept as the paper's rounded value.
  double henry_mass_ratio = 1.6;                                   // [-]
  double henry_kinetic = constants::henry_kinetic;                 // beta_H [m/s], eq 10
  double dissolved_air_diffusivity = constants::dissolved_air_diffusivity;  // D_ad [m^2/s]

  // --- vapour (eqs 7, 9) ------------------------------------------------------------------
  double vapour_kinetic = constants::vapour_kinetic;          // K_vap [kg/(N s)], eq 9
  double vapour_diffusivity = constants::vapour_diffusivity;  // D_vap [m^2/s], eq 7 (CORRECTED)

  // --- gas convection (eqs 4-6) -----------------------------------------------------------
  double air_viscosity = constants::air_viscosity;  // eta_a [Pa s]
  // l_eq = conduit_length_factor x distance between the two pores' centroids; the paper's
  // "weighting factor", 0.5 in its examples.
  double conduit_length_factor = 0.5;  // [-]

  // --- adsorbed film (eqs 12-14) ----------------------------------------------------------
  double water_viscosity = constants::water_viscosity;  // eta_w [Pa s]
  double kovacs_constant = constants::kovacs_constant;  // C_K [-] (the law works in cm)
  double kovacs_shape = constants::kovacs_shape;        // alpha [-], 6 for spheres
  // Decision (docs/theory/water_laws.md §4): delta <= film_cap_fraction x R, so that delta stays finite as s -> 0.
  double film_cap_fraction = 0.1;  // [-]

  double water_unit_weight() const { return water_density * gravity; }  // gamma_w [N/m^3]
};

}  // namespace wetgrain::capillary
