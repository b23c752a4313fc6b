#pragma once
// Transfers through the gas phase (Table I, cases 1 and 2): pore-pore convective gas flow
// (paper eqs 4-6), pore-pore vapour diffusion (eq 7), pore-meniscus evaporation and condensation
// (eq 9, driven by the psychrometric law eq 8) and pore-meniscus dissolution of air (eqs 10-11).
// docs/theory/water_laws.md §§2-3. Pure functions, SI in and SI out.
//
// Every exchange has eq 3's form Delta M_ij / Delta t = K_ij (p_j - p_i): the rate at which a
// species ENTERS entity i FROM entity j, with K >= 0 symmetric in (i, j) and p the driving
// potential (gas pressure, vapour concentration, ...). What enters i leaves j, exactly: the caller
// adds the one number to i and subtracts it from j. The geometric inputs (free pore areas,
// centroid distances, the interface area A_LAT of the menisci bordering a pore) are the caller's
// business; these laws take them as numbers.
//
// Inadmissible arguments throw std::invalid_argument with a message naming the argument and its
// value (negative area, non-positive length or volume, non-finite pressure, ...).
#include "wetgrain/capillary/water_parameters.hpp"

namespace wetgrain::capillary {

// Eq 3: the rate into i from j, conductance x (potential_j - potential_i).
// conductance >= 0 [rate per unit potential]; potentials finite -> rate [conductance x potential].
double exchange_rate_into_i(double conductance, double potential_i, double potential_j);

// The conduit between two neighbouring pores (eqs 4-5 and the length rule after eq 5):
//   A_eq = (A_i + A_j) / 2   (eq 4; A = a pore's area less the menisci inside it),
//   R_eq = sqrt(A_eq / pi)   (eq 5),
//   l_eq = f x (distance between the pores' centroids), f = conduit_length_factor (0.5).
struct PoreConduit {
  double area = 0.0;               // A_eq [m^2]
  double equivalent_radius = 0.0;  // R_eq [m]
  double length = 0.0;             // l_eq [m]
};
// free_area_i, free_area_j [m^2], >= 0 (a flooded pore has none); centroid_distance [m], > 0.
PoreConduit pore_conduit(double free_area_i, double free_area_j, double centroid_distance,
                         const WaterTransferParameters& parameters = {});

// A pore-pore conductance and its sensitivities to the conduit's geometry.
struct PoreConductance {
  double conductance = 0.0;
  // d/dA_i, equal to d/dA_j (A_eq is the mean): [conductance units / m^2].
  double dconductance_dfree_area = 0.0;
  double dconductance_dcentroid_distance = 0.0;  // [conductance units / m]
};

// Eq 6, Poiseuille convective gas flow through the conduit:
//   dV_(1 atm)/dt = (pi/8) (Delta p_g / l_eq) R_eq^4 / eta_a = K (p_j - p_i),
//   K = pi R_eq^4 / (8 eta_a l_eq) = A_eq^2 / (8 pi eta_a l_eq),
// V_(1 atm) being gas volume normalised to 1 atm, as the paper states. p = the pores' gas
// pressures [Pa] (their difference drives the flow). -> K [m^3(1 atm)/(Pa s)].
PoreConductance convective_gas_volume_conductance(double free_area_i, double free_area_j,
                                                  double centroid_distance,
                                                  const WaterTransferParameters& parameters = {});

// Eq 6 as a dry-air mass flow: the normalised volume times the dry-air density at 1 atm and T
// (about 1.204 kg/m^3): dM_air/dt = K_m (p_j - p_i), K_m [kg/(Pa s)]. The vapour the gas carries
// (p_v0 / 1 atm ~ 2% of it) is left to diffusion, eq 7, as in the paper's Table I.
PoreConductance convective_dry_air_mass_conductance(double free_area_i, double free_area_j,
                                                    double centroid_distance,
                                                    const WaterTransferParameters& parameters = {});

// Eq 7, Fick diffusion of vapour through the conduit:
//   dM_vap/dt = -D_vap (Delta C_vap / l_eq) pi R_eq^2 = K (C_vap,j - C_vap,i),
//   K = D_vap A_eq / l_eq  [m^3/s],
// with D_vap = 2.39e-5 m^2/s (docs/theory/water_laws.md §5, corrections). C_vap from vapour_concentration()
// (psychrometry.hpp); to drive it by vapour pressure multiply K by M_w/(R T).
PoreConductance vapour_diffusion_conductance(double free_area_i, double free_area_j,
                                             double centroid_distance,
                                             const WaterTransferParameters& parameters = {});

// Eq 9, evaporation from (or condensation on) a meniscus into a pore:
//   dM_vap/dt = -K_vap (p_v - p_v,eq(s)) A_LAT  [kg/s], vapour INTO THE PORE,
// positive when the meniscus evaporates (p_v < p_v,eq), negative when vapour condenses. The
// meniscus loses it: its water volume changes by -vapour_flow_into_pore / rho_w. In eq 3's terms
// the pore is i, the meniscus j with potential p_v,eq(s) (eq 8), K = K_vap A_LAT.
// A_LAT is the interface area facing this pore (a decision, docs/theory/water_laws.md §3: half of each bordering meniscus's).
struct MeniscusEvaporation {
  double equilibrium_vapour_pressure = 0.0;  // p_v,eq(s) [Pa]
  double vapour_flow_into_pore = 0.0;        // [kg/s]
  double dflow_dvapour_pressure = 0.0;       // [kg/(s Pa)] = -K_vap A_LAT
  double dflow_dsuction = 0.0;               // [kg/(s Pa)] = K_vap A_LAT dp_v,eq/ds (< 0)
  double dflow_dinterface_area = 0.0;        // [kg/(s m^2)] = -K_vap (p_v - p_v,eq)
};
// pore_vapour_pressure p_v [Pa], >= 0; meniscus_suction s [Pa], finite;
// interface_area A_LAT [m^2], >= 0.
MeniscusEvaporation meniscus_evaporation(double pore_vapour_pressure, double meniscus_suction,
                                         double interface_area,
                                         const WaterTransferParameters& parameters = {});

// Eq 10 in rate form: dissolution of the pore's dry air into a meniscus's water,
//   dC/dt = beta_H (A_LAT / V_w) (C_eq - C),  C_eq from Henry's law (eq 11).
// concentration C, equilibrium_concentration C_eq [kg/m^3], >= 0; interface_area [m^2], >= 0;
// water_volume V_w [m^3], > 0 -> dC/dt [kg/(m^3 s)].
double dissolved_air_concentration_rate(double concentration, double equilibrium_concentration,
                                        double interface_area, double water_volume,
                                        const WaterTransferParameters& parameters = {});

// Eq 10's relaxation time, tau = V_w / (beta_H A_LAT) [s]; +infinity for A_LAT = 0.
double dissolved_air_relaxation_time(double interface_area, double water_volume,
                                     const WaterTransferParameters& parameters = {});

// Eq 10 in the paper's form, the exact solution of the rate ODE over a step dt at fixed C_eq,
// A_LAT and V_w:
//   (C(dt) - C_0) / (C_eq - C_0) = 1 - exp(-beta_H (A_LAT / V_w) dt),
// C_0 the concentration at the step's start. Unconditionally stable: C(dt) lies between C_0 and
// C_eq for every dt >= 0 and tends to C_eq as dt -> infinity. The air mass moved from the pore is
// V_w (C(dt) - C_0). time_step [s], >= 0 -> C(dt) [kg/m^3].
double dissolved_air_after_step(double concentration_start, double equilibrium_concentration,
                                double interface_area, double water_volume, double time_step,
                                const WaterTransferParameters& parameters = {});

// Eqs 10-11 as a mass exchange in eq 3's form, for the implicit integrator: air INTO THE
// MENISCUS from the pore,
//   dM_air/dt = V_w dC/dt = beta_H A_LAT (C_eq(p_a) - C)  [kg/s],
// which the pore's dry air loses. dry_air_pressure p_a [Pa], >= 0 (the pore's partial pressure);
// concentration C [kg/m^3], >= 0; interface_area [m^2], >= 0.
struct DissolvedAirExchange {
  double equilibrium_concentration = 0.0;  // C_air,eq(p_a), eq 11 [kg/m^3]
  double air_flow_into_meniscus = 0.0;     // [kg/s]
  double dflow_dconcentration = 0.0;       // [m^3/s] = -beta_H A_LAT
  double dflow_ddry_air_pressure = 0.0;    // [kg/(s Pa)] = beta_H A_LAT dC_eq/dp_a
  double dflow_dinterface_area = 0.0;      // [kg/(s m^2)] = beta_H (C_eq - C)
};
DissolvedAirExchange dissolved_air_exchange(double dry_air_pressure, double concentration,
                                            double interface_area,
                                            const WaterTransferParameters& parameters = {});

}  // namespace wetgrain::capillary
