#pragma once
// The gas of the pores and the dissolved air of the menisci (water.mode = full), and the pores'
// contents carried across the rebuilds of the pore network (docs/theory/pores.md;
// docs/theory/water_laws.md section 9).
//
// State: each closed pore holds a vapour mass and a dry-air mass (its pressures follow from the
// ideal-gas law at its gas volume, the free area times the out-of-plane thickness); each meniscus
// holds its dissolved-air mass (its concentration is that over its water volume). The exterior
// (pores[0] of the network, the single open region) is a reservoir of the exterior gas: dry air
// at 1 atm and vapour at p_v,eq(s_boundary) (docs/theory/water_laws.md section 9).
//
// The paper's explicit relaxation "point" scheme, as for the films (film_network.hpp): one step
// visits every exchange pair once, in a fixed order, each pair independent of the others; the
// pair's linear two-reservoir problem is solved exactly over dt (exponential formulation: a
// gas conduit equalises two pores in ~1e-8 s, far below the 5e-7 s flow step) and both sides are
// updated at once (immediate mass updating). The same double leaves one entity and enters the
// other; what crosses into or out of the exterior is counted.
//   1. every conduit (a bond between two different pores, neither flooded): dry air by
//      Poiseuille convection driven by the total gas pressure (eqs 4-6), then vapour by Fick
//      diffusion driven by the vapour concentration (eq 7);
//   2. every meniscus, on each of its sides (half its interface area each, all of it when both
//      sides are the same pore): evaporation or condensation driven by p_v - p_v,eq(s) (eqs 8-9),
//      then air dissolving or leaving by Henry (eqs 10-11).
#include <array>
#include <utility>
#include <vector>

#include "wetgrain/capillary/bridge.hpp"
#include "wetgrain/capillary/film.hpp"
#include "wetgrain/capillary/water_parameters.hpp"
#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/water/film_network.hpp"

namespace wetgrain::water {

// The exterior gas: dry air at 1 atm, vapour at the psychrometric pressure of the boundary suction.
struct ExteriorGas {
  double vapour_pressure = 0.0;   // [Pa]
  double dry_air_pressure = 0.0;  // [Pa]
};
ExteriorGas exterior_gas(double boundary_suction, const capillary::WaterTransferParameters& parameters = {});
// The dissolved air of the boundary films' water: Henry's equilibrium at 1 atm (eq 11) [kg/m^3].
double boundary_dissolved_air_concentration(const capillary::WaterTransferParameters& parameters = {});

// One pore for the gas step. An open pore is the exterior reservoir; a flooded pore takes no part.
struct GasPore {
  bool open = false;
  bool flooded = false;
  double free_area = 0.0;  // A(P) of eq 4 [m^2] (floored, see PoreField)
  double volume = 0.0;     // gas volume [m^3], > 0 for a closed pore
  Vec2 centroid;
  double vapour_mass = 0.0;  // [kg], state
  double air_mass = 0.0;     // dry air [kg], state
};

// A conduit between pores i and j (eqs 4-5), through the bond whose midpoint is `bond_midpoint`.
// DECISION: the exterior has no centroid or area; a conduit to it is taken as one to the mirror
// image of the closed pore across the bond: A_eq = A_i, l_eq = f x 2 |c_i - m_bond|.
struct GasConduit {
  int pore_i = 0;
  int pore_j = 0;
  Vec2 bond_midpoint;
};

// The conduit's length (the centroid distance of eq 5's rule, or the mirror-image one to the
// exterior) and the far side's free area, for eqs 4-7. Both integrators use it. `a` is closed;
// `b` closed or open. distance <= 0: no conduit.
struct ConduitGeometry {
  double centroid_distance = 0.0;  // [m]
  double far_free_area = 0.0;      // A_j [m^2] (A_i for the exterior's mirror image)
};
ConduitGeometry conduit_geometry(const GasPore& a, const GasPore& b, Vec2 bond_midpoint);

// One meniscus for the gas step.
struct GasMeniscus {
  std::array<int, 2> pores{{0, 0}};  // the pores on its two sides (equal: one pore on both)
  bool active = true;                // false: pending or without a bridge (no exchange)
  double interface_area = 0.0;       // its whole A_LAT [m^2]
  double suction = 0.0;              // s at the step's start [Pa]
  double dsuction_dvolume = 0.0;     // ds/dV (< 0) [Pa/m^3], linearises p_v,eq over the step
  double water_volume = 0.0;         // [m^3], state (evaporation changes it)
  double dissolved_air = 0.0;        // [kg], state
};

struct GasStepResult {
  double vapour_inflow = 0.0;  // [kg] of water into the sample (pores, menisci) from the exterior
  double air_inflow = 0.0;     // [kg] of dry air into the sample from the exterior
  double evaporated = 0.0;     // [kg] net liquid -> vapour inside the sample (diagnostic)
  int exchanges = 0;
};

// One explicit relaxation step of length dt [s] >= 0 (see the file comment). Throws
// std::invalid_argument on a pore index out of range or a closed, unflooded pore without volume.
GasStepResult pore_gas_step(std::vector<GasPore>& pores, const std::vector<GasConduit>& conduits,
                            std::vector<GasMeniscus>& menisci, const ExteriorGas& exterior, double dt,
                            const capillary::WaterTransferParameters& parameters = {});

// Pressures of a pore's gas (ideal gas at its volume) [Pa].
double pore_vapour_pressure(const GasPore& pore, const capillary::WaterTransferParameters& parameters = {});
double pore_dry_air_pressure(const GasPore& pore, const capillary::WaterTransferParameters& parameters = {});

// The exact two-reservoir transfer of eq 3 over dt: the amount into i when the potentials are
// p_i, p_j, each side's potential rises by c_i, c_j per unit received (c = 0: a reservoir), and
// the conductance is K: (p_j - p_i)/(c_i + c_j) (1 - exp(-K (c_i + c_j) dt)), or K (p_j - p_i) dt
// between two reservoirs.
double two_reservoir_transfer(double conductance, double potential_i, double potential_j, double c_i, double c_j,
                              double dt);

// --- dissolved air along the films (eq 14) and carried by the film water -------------------------

// Replays the film step's transfers (FilmStepOptions::record) in order, upwind: water entering
// meniscus i from j brings j's concentration, water leaving takes i's; water from the boundary
// film (j = -1) brings boundary_concentration (counted in air_inflow), water to it takes i's.
// volumes: the menisci's volumes before the film step (updated to after); air [kg] updated.
void carry_dissolved_air(const std::vector<FilmTransfer>& transfers, std::vector<double>& volumes,
                         std::vector<double>& air, double boundary_concentration, double& air_inflow);

// Eq 14 between the menisci of each grain (pairs in film_relaxation_step's order), exponential pair
// update with c = 1/V_w. bridges[k]: the solved state of menisci[k] (psi1 on grain_a, psi2 on
// grain_b, suction); inactive[k] = true skips meniscus k. air [kg] updated; conserved exactly.
void film_air_diffusion_step(const std::vector<FilmGrain>& grains, const std::vector<FilmMeniscus>& menisci,
                             const std::vector<capillary::BridgeState>& bridges, const std::vector<char>& inactive,
                             std::vector<double>& air, double dt,
                             const capillary::WaterTransferParameters& parameters = {},
                             double minimum_free_length_fraction = 0.01);

// Eq 14 on one grain of radius R between menisci i and j (film_air_diffusion_step's law, with its
// floor on the free film length): `angle` between their directions at the grain's centre, their
// filling angles on this grain, suctions and concentrations. Both integrators use it.
capillary::FilmAirDiffusion film_air_exchange(double radius, double angle, double psi_i, double psi_j,
                                              double suction_i, double suction_j, double concentration_i,
                                              double concentration_j,
                                              const capillary::WaterTransferParameters& parameters = {},
                                              double minimum_free_length_fraction = 0.01);

// --- the pores' contents across rebuilds of the network --------------------------------------------

struct PoreContent {
  double vapour_mass = 0.0;   // [kg]
  double air_mass = 0.0;      // [kg]
  double water_volume = 0.0;  // liquid water of a flooded pore [m^3]
  bool flooded = false;
};

struct CarryResult {
  double vapour_inflow = 0.0;  // [kg] into the sample from the exterior (negative: out)
  double air_inflow = 0.0;     // [kg]
  double water_inflow = 0.0;   // [m^3] (flooded water of pores that opened to the exterior: out)
  int splits = 0, merges = 0, opened = 0, closed = 0;  // components by kind (diagnostics)
};

// The pore network of the current bonds with each pore's contents. Each rebuild maps the old pores
// onto the new ones: two pores correspond when a bond that exists in both networks has them on
// the same side; the connected groups of this correspondence are carried as units. A group's old
// contents are summed and split over its new pores in proportion to their gas volumes (one pore
// to one: copied; a merge: summed; a split: in proportion). A group that holds the exterior, old
// or new, sends its old closed pores' contents out (outflow) and fills its new closed pores with
// the exterior gas (inflow). A pore without any common bond joins the group of the pore that
// contains its centroid. Sums are exact to rounding: the last new pore of a group gets the rest.
// A new pore is flooded when every old pore of its group was.
class PoreField {
 public:
  PoreNetwork network;
  std::vector<std::pair<int, int>> bonds;  // the network's bonds (i < j), as given
  std::vector<PoreContent> content;        // per pore; content[network.exterior] stays empty
  std::vector<double> gas_volume;          // per pore [m^3] (0 for the exterior)
  std::vector<double> free_area;           // per pore, floored [m^2] (0 for the exterior)
  // DECISION: a pore's gas volume is max(A_free, volume_floor_fraction x A_polygon) x thickness,
  // so that a pore whose menisci fill it (before it floods) keeps a finite volume.
  double volume_floor_fraction = 1e-3;

  bool built() const { return built_; }
  // For checkpoints: a field whose members were put back as they were saved.
  void mark_restored(bool built) { built_ = built; }
  // First build: closed pores hold the exterior gas when `gas` is given (else no gas at all).
  // `parameters`: the scene's transfer parameters (ForceSettings::water_transfer).
  void initialise(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                  const std::vector<std::pair<int, int>>& new_bonds, const std::vector<double>& meniscus_area,
                  double thickness, const ExteriorGas* gas,
                  const capillary::WaterTransferParameters& parameters = {});
  CarryResult rebuild(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                      const std::vector<std::pair<int, int>>& new_bonds, const std::vector<double>& meniscus_area,
                      double thickness, const ExteriorGas* gas,
                      const capillary::WaterTransferParameters& parameters = {});
  double vapour_total() const;  // [kg]
  double air_total() const;     // [kg]
  double water_total() const;   // flooded pore water [m^3]

 private:
  void build(const std::vector<Vec2>& centres, const std::vector<double>& radii,
             const std::vector<std::pair<int, int>>& new_bonds, const std::vector<double>& meniscus_area,
             double thickness);
  bool built_ = false;
};

// The closed pore whose outer contour contains `point` (the smallest by area), or the exterior.
int pore_containing(const PoreNetwork& network, const std::vector<Vec2>& centres, Vec2 point);

}  // namespace wetgrain::water
