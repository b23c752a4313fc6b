#pragma once
// Physical constants of the model, SI units throughout.
// Table II of Gili & Alonso (2002), with the three corrections of docs/theory/water_laws.md §5 (marked CORRECTED),
// and the mechanical constants that the paper leaves implicit.
namespace wetgrain::constants {

constexpr double pi = 3.14159265358979323846;

// --- Table II -------------------------------------------------------------------------------
constexpr double surface_tension = 0.0727;        // sigma [N/m]
// CORRECTED: the table prints 6.5e-2 kN/m^2 (exponent lost). 6.5e6 kPa = 6.5e9 Pa gives, through
// eq 11, the known solubility of air in water at 1 atm, about 0.024 kg/m^3.
constexpr double henry_constant = 6.5e9;          // C_H [Pa]
constexpr double henry_kinetic = 8.9e-5;          // beta_H [m/s], eq 10
constexpr double vapour_kinetic = 5.1e-9;         // K_vap [kg/(N s)], eq 9
constexpr double water_viscosity = 1.005e-3;      // eta_w [Pa s], eq 13
constexpr double dissolved_air_diffusivity = 2e-9;  // D_ad [m^2/s], eq 14
constexpr double air_viscosity = 1.8e-5;          // eta_a [Pa s], eq 6
// CORRECTED: the table's 8.206e-2 atm l/(K mol) is R in other units; SI value used.
constexpr double gas_constant = 8.314;            // R [J/(mol K)]
constexpr double temperature = 293.16;            // T [K]
// CORRECTED: the table prints 239e-5 m^2/s, 100x the physical diffusivity of vapour in air.
constexpr double vapour_diffusivity = 2.39e-5;    // D_vap [m^2/s], eq 7
constexpr double saturated_vapour_pressure = 2.25e3;  // p_v0 [Pa], eq 8
constexpr double kovacs_constant = 2.5e-3;        // C_K [-], eq 12 (cm units inside the law)
constexpr double kovacs_shape = 6.0;              // alpha [-], eq 12, spheres

// --- constants the paper uses without listing --------------------------------------------
constexpr double water_density = 1000.0;          // rho_w [kg/m^3]
constexpr double gravity = 9.81;                  // g [m/s^2], converts suction to head
constexpr double water_unit_weight = water_density * gravity;  // gamma_w [N/m^3]
constexpr double water_molar_mass = 0.018015;     // M_w [kg/mol], eq 8
constexpr double air_molar_mass = 0.028965;       // M_a [kg/mol], gas law for dry air
constexpr double atmospheric_pressure = 101325.0; // p_atm [Pa]
constexpr double solid_density = 2650.0;          // quartz [kg/m^3] (docs/theory/mechanics.md, "Grains"; docs/theory/model.md §2)

}  // namespace wetgrain::constants
