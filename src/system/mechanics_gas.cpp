// The pores' gas and the menisci's dissolved air in the implicit system (water.mode = full): the
// explicit scheme's laws (eqs 4-11; water/pore_gas.hpp) as a continuous right-hand side, with
// the film parts (eq 14 and the air the film water carries) in mechanics_water.cpp.
//   per conduit between closed pores i and j (or i and the exterior):
//     dry air into i   F = K_a (p_g,j - p_g,i)       (eqs 4-6, p_g = p_v + p_a, ideal gas)
//     vapour into i    G = K_v (C_v,j - C_v,i)       (eq 7)
//   per meniscus q and each side P (half its interface area A_LAT each; all of it when both sides
//   are the same pore):
//     vapour into P    E = K_vap A (p_v,eq(s_q) - p_v,P)   (eqs 8-9), V_q loses E / rho_w
//     air into q       H = beta_H A (C_eq(p_a,P) - M_q / V_q) (eqs 10-11), P's dry air loses it.
// What enters from the exterior is added to the inflow entries (vapour as water volume in the
// water's), so sum V + sum M_v / rho_w - Q and sum M_air - Q_air are linear invariants.
// Modes (changed only at events and pore-geometry refreshes): the pore network, which pores are
// flooded, the gas volumes, free areas and centroids (hence the conductances K_a, K_v). The
// exterior's state follows the path's suction at t; it is flooded (no exchange) while that is at
// or below s_sat, as in the explicit scheme.
#include <algorithm>
#include <cmath>

#include "wetgrain/capillary/gas_exchange.hpp"
#include "wetgrain/capillary/gas_transfer.hpp"
#include "wetgrain/capillary/psychrometry.hpp"
#include "wetgrain/system/mechanics_system.hpp"

namespace wetgrain {

void MechanicsSystem::set_pore_refresh_distance(double metres) {
  if (!(metres > 0.0) || !std::isfinite(metres)) {
    throw std::invalid_argument("MechanicsSystem: the pore refresh distance must be > 0");
  }
  pore_refresh_distance_ = metres;
}

void MechanicsSystem::set_pore_refresh_water_fraction(double fraction) {
  if (!(fraction > 0.0) || !std::isfinite(fraction)) {
    throw std::invalid_argument("MechanicsSystem: the pore refresh water fraction must be > 0");
  }
  pore_refresh_water_fraction_ = fraction;
}

void MechanicsSystem::refresh_gas_topology() {
  const capillary::WaterTransferParameters& par = model_.settings.water_transfer;
  // (The exterior's flooding follows the path's suction at each t in the right-hand side.)
  const GranularModel::GasNetwork gas = model_.gas_network();
  gas_pore_of_slot_.clear();
  gas_volume_.clear();
  std::vector<int> slot(gas.pores.size(), kNoGas);
  for (std::size_t p = 0; p < gas.pores.size(); ++p) {
    const water::GasPore& g = gas.pores[p];
    if (g.open) {
      slot[p] = kExterior;
      continue;
    }
    if (model_.pore_field.content[p].flooded) continue;
    slot[p] = static_cast<int>(gas_pore_of_slot_.size());
    gas_pore_of_slot_.push_back(static_cast<int>(p));
    gas_volume_.push_back(g.volume);
  }
  conduits_.clear();
  for (const water::GasConduit& k : gas.conduits) {
    int i = k.pore_i, j = k.pore_j;
    if (slot[i] == kExterior) std::swap(i, j);
    if (slot[i] < 0 || slot[j] == kNoGas) continue;  // the exterior twice cannot be; a flooded side
    const water::ConduitGeometry geometry = water::conduit_geometry(gas.pores[i], gas.pores[j], k.bond_midpoint);
    if (!(geometry.centroid_distance > 0.0)) continue;
    GasConduit c;
    c.slot_i = slot[i];
    c.slot_j = slot[j];
    const double area_i = gas.pores[i].free_area;
    c.air_conductance = capillary::convective_dry_air_mass_conductance(area_i, geometry.far_free_area,
                                                                       geometry.centroid_distance, par)
                            .conductance;
    c.vapour_conductance =
        capillary::vapour_diffusion_conductance(area_i, geometry.far_free_area, geometry.centroid_distance, par)
            .conductance;
    conduits_.push_back(c);
  }
  meniscus_sides_.assign(model_.contacts.size(), {{kNoGas, kNoGas}});
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const std::array<int, 2> sides = gas.sides[q];
    if (sides[0] < 0) continue;  // not a bond
    meniscus_sides_[q] = {{slot[sides[0]], sides[0] == sides[1] ? kSamePore : slot[sides[1]]}};
  }
  pore_reference_ = model_.particles.position;
  pore_reference_volume_.assign(model_.contacts.size(), 0.0);
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const Contact& c = model_.contacts[q];
    pore_reference_volume_[q] = c.has_meniscus ? c.meniscus_volume : 0.0;
  }
}

void MechanicsSystem::read_gas_state(const double* y) {
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    Contact& k = model_.contacts[q];
    k.dissolved_air = k.has_meniscus ? y[air_index(q)] : 0.0;
  }
  for (std::size_t s = 0; s < gas_pore_of_slot_.size(); ++s) {
    water::PoreContent& c = model_.pore_field.content[gas_pore_of_slot_[s]];
    c.vapour_mass = y[gas_index(static_cast<int>(s), 0)];
    c.air_mass = y[gas_index(static_cast<int>(s), 1)];
  }
  model_.air_boundary_inflow = y[air_inflow_index_];
}

void MechanicsSystem::write_gas_state(double* y) const {
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    const Contact& k = model_.contacts[q];
    y[air_index(q)] = k.has_meniscus ? k.dissolved_air : 0.0;
  }
  for (std::size_t s = 0; s < gas_pore_of_slot_.size(); ++s) {
    const water::PoreContent& c = model_.pore_field.content[gas_pore_of_slot_[s]];
    y[gas_index(static_cast<int>(s), 0)] = c.vapour_mass;
    y[gas_index(static_cast<int>(s), 1)] = c.air_mass;
  }
  y[air_inflow_index_] = model_.air_boundary_inflow;
}

double MechanicsSystem::pore_refresh_root(const double* y) const {
  if (gas_pore_of_slot_.empty()) return 1.0;  // no closed pore holds gas: nothing to refresh
  double largest = 0.0;
  for (int g = 0; g < model_.particles.count(); ++g) {
    largest = std::max(largest, norm(position(y, g) - pore_reference_[g]));
  }
  double root = 1.0 - largest / pore_refresh_distance_;
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    if (!wet_[q]) continue;
    const double v0 = pore_reference_volume_[q];
    if (!(v0 > 0.0)) continue;
    root = std::min(root, 1.0 - std::fabs(y[volume_index(q)] - v0) / (pore_refresh_water_fraction_ * v0));
  }
  return root;
}

// Henry's law (eq 11) is linear, C_eq = slope p_a: written as such, so that a trial state with a
// slightly negative pore air (within its tolerance) is not an error.
void MechanicsSystem::gas_rhs(double t, const double* y, double* ydot) const {
  const capillary::WaterTransferParameters& par = model_.settings.water_transfer;
  const double s_b = boundary_suction(t);
  const bool exterior_open = s_b > model_.settings.saturation_suction;
  const capillary::GasLaw law = capillary::GasLaw::of(par);
  const double ext_pv = capillary::equilibrium_vapour_pressure(s_b, par);
  const double ext_pa = par.atmospheric_pressure;
  const double ext_cv = capillary::vapour_concentration(ext_pv, par);
  const double rho_w = law.water_density;
  auto mv = [&](int s) { return y[gas_index(s, 0)]; };
  auto ma = [&](int s) { return y[gas_index(s, 1)]; };
  for (const GasConduit& k : conduits_) {
    const int i = k.slot_i, j = k.slot_j;
    const double vi = gas_volume_[i];
    const double pg_i = law.gas_pressure(mv(i), ma(i), vi), cv_i = capillary::GasLaw::vapour_concentration(mv(i), vi);
    double pg_j, cv_j;
    if (j >= 0) {
      pg_j = law.gas_pressure(mv(j), ma(j), gas_volume_[j]);
      cv_j = capillary::GasLaw::vapour_concentration(mv(j), gas_volume_[j]);
    } else {
      if (!exterior_open) continue;
      pg_j = ext_pv + ext_pa;
      cv_j = ext_cv;
    }
    const double F = capillary::GasLaw::dry_air_flow(k.air_conductance, pg_i, pg_j);
    const double G = capillary::GasLaw::vapour_flow(k.vapour_conductance, cv_i, cv_j);
    ydot[gas_index(i, 1)] += F;
    ydot[gas_index(i, 0)] += G;
    if (j >= 0) {
      ydot[gas_index(j, 1)] -= F;
      ydot[gas_index(j, 0)] -= G;
    } else {
      ydot[air_inflow_index_] += F;
      ydot[inflow_index_] += G / rho_w;
    }
  }
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    if (!wet_[q]) continue;
    const std::array<int, 2>& sides = meniscus_sides_[q];
    const bool one_pore = sides[1] == kSamePore;
    const capillary::BridgeState& b = bridge_[q];
    const double volume = y[volume_index(q)], concentration = y[air_index(q)] / volume;
    const double peq = capillary::equilibrium_vapour_pressure(b.suction, par);
    for (int side = 0; side < (one_pore ? 1 : 2); ++side) {
      const int s = sides[side];
      if (s == kNoGas || (s == kExterior && !exterior_open)) continue;
      const double area = (one_pore ? 1.0 : 0.5) * b.interface_area;
      const double pv = s >= 0 ? law.vapour_pressure(mv(s), gas_volume_[s]) : ext_pv;
      const double pa = s >= 0 ? law.dry_air_pressure(ma(s), gas_volume_[s]) : ext_pa;
      const double E = law.evaporation_flow(area, peq, pv);
      const double H = law.dissolution_flow(area, pa, concentration);
      ydot[volume_index(q)] -= E / rho_w;
      ydot[air_index(q)] += H;
      if (s >= 0) {
        ydot[gas_index(s, 0)] += E;
        ydot[gas_index(s, 1)] -= H;
      } else {
        ydot[inflow_index_] -= E / rho_w;
        ydot[air_inflow_index_] += H;
      }
    }
  }
}

// Emits every entry that the topology allows, whatever its value (a flooded exterior gives zeros):
// build_pattern records the pattern from it.
void MechanicsSystem::gas_jacobian(double t, const double* y, const std::function<void(int, int, double)>& add) const {
  const capillary::WaterTransferParameters& par = model_.settings.water_transfer;
  const double s_b = boundary_suction(t);
  const double open = s_b > model_.settings.saturation_suction ? 1.0 : 0.0;  // the exterior's factor
  const capillary::GasLaw law = capillary::GasLaw::of(par);
  const double rho_w = law.water_density;
  const double ext_pv = capillary::equilibrium_vapour_pressure(s_b, par);
  auto mv = [&](int s) { return y[gas_index(s, 0)]; };
  auto ma = [&](int s) { return y[gas_index(s, 1)]; };
  for (int s = 0; s < static_cast<int>(gas_volume_.size()); ++s) {  // stored diagonals
    add(gas_index(s, 0), gas_index(s, 0), 0.0);
    add(gas_index(s, 1), gas_index(s, 1), 0.0);
  }
  add(air_inflow_index_, air_inflow_index_, 0.0);
  for (const GasConduit& k : conduits_) {
    const int i = k.slot_i, j = k.slot_j;
    const double f = j >= 0 ? 1.0 : open;
    const double Ka = f * k.air_conductance, Kv = f * k.vapour_conductance;
    const double vi = gas_volume_[i];
    // F = Ka (pg_j - pg_i), G = Kv (cv_j - cv_i).
    const int air_i = gas_index(i, 1), vap_i = gas_index(i, 0);
    const int air_row_j = j >= 0 ? gas_index(j, 1) : air_inflow_index_;
    const int vap_row_j = j >= 0 ? gas_index(j, 0) : inflow_index_;
    const double sign_j = j >= 0 ? -1.0 : 1.0;        // j's row gets -F (a pore) or +F (the inflow)
    const double scale_j = j >= 0 ? 1.0 : 1.0 / rho_w;  // vapour as water volume in the inflow
    using capillary::GasLaw;
    const double dF_dmai = -GasLaw::sensitivity(Ka, law.air, vi), dF_dmvi = -GasLaw::sensitivity(Ka, law.vapour, vi),
                 dG_dmvi = -GasLaw::sensitivity(Kv, 1.0, vi);
    add(air_i, air_i, dF_dmai);
    add(air_i, vap_i, dF_dmvi);
    add(vap_i, vap_i, dG_dmvi);
    add(air_row_j, air_i, sign_j * dF_dmai);
    add(air_row_j, vap_i, sign_j * dF_dmvi);
    add(vap_row_j, vap_i, sign_j * scale_j * dG_dmvi);
    if (j >= 0) {
      const double vj = gas_volume_[j];
      const int air_j = gas_index(j, 1), vap_j = gas_index(j, 0);
      const double dF_dmaj = GasLaw::sensitivity(Ka, law.air, vj), dF_dmvj = GasLaw::sensitivity(Ka, law.vapour, vj),
                   dG_dmvj = GasLaw::sensitivity(Kv, 1.0, vj);
      add(air_i, air_j, dF_dmaj);
      add(air_i, vap_j, dF_dmvj);
      add(vap_i, vap_j, dG_dmvj);
      add(air_j, air_j, -dF_dmaj);
      add(air_j, vap_j, -dF_dmvj);
      add(vap_j, vap_j, -dG_dmvj);
    }
  }
  for (std::size_t q = 0; q < model_.contacts.size(); ++q) {
    if (!wet_[q]) continue;
    const Contact& c = model_.contacts[q];
    const std::array<int, 2>& sides = meniscus_sides_[q];
    const bool one_pore = sides[1] == kSamePore;
    const capillary::BridgeState& b = bridge_[q];
    const capillary::BridgeDerivatives& d = bridge_d_[q];
    capillary::MeniscusSideInputs in = capillary::meniscus_inputs(b, d, par);
    in.water_volume = y[volume_index(q)];
    in.dissolved_air = y[air_index(q)];
    // The gap's gradient along x_i, y_i, x_j, y_j.
    const Vec2 l = position(y, c.j) - position(y, c.i);
    const Vec2 n = (1.0 / norm(l)) * l;
    const int position_columns[4] = {grains_.index(c.i), grains_.index(c.i, 1), grains_.index(c.j), grains_.index(c.j, 1)};
    const double dgap[4] = {-n.x, -n.y, n.x, n.y};
    const int v_row = volume_index(q), a_row = air_index(q);
    for (int side = 0; side < (one_pore ? 1 : 2); ++side) {
      const int s = sides[side];
      if (s == kNoGas) continue;
      in.factor = (s == kExterior ? open : 1.0);
      in.share = (one_pore ? 1.0 : 0.5);
      in.vapour_pressure = s >= 0 ? law.vapour_pressure(mv(s), gas_volume_[s]) : ext_pv;
      in.dry_air_pressure = s >= 0 ? law.dry_air_pressure(ma(s), gas_volume_[s]) : par.atmospheric_pressure;
      in.pore_volume = s >= 0 ? gas_volume_[s] : 0.0;
      const capillary::MeniscusSideRates r = capillary::meniscus_side_rates(law, in);
      const double dE_dV = r.dE_dV, dE_dgap = r.dE_dgap, dH_dV = r.dH_dV, dH_dgap = r.dH_dgap, dH_dair = r.dH_dair;
      const int vap_row = s >= 0 ? gas_index(s, 0) : inflow_index_;
      const int gas_air_row = s >= 0 ? gas_index(s, 1) : air_inflow_index_;
      const double vap_scale = s >= 0 ? 1.0 : -1.0 / rho_w;  // the pore gains E; the inflow loses E / rho_w
      const double air_scale = s >= 0 ? -1.0 : 1.0;          // the pore loses H; the inflow gains it
      // d/dV and d/d(air) of the meniscus.
      add(v_row, v_row, -dE_dV / rho_w);
      add(a_row, v_row, dH_dV);
      add(a_row, a_row, dH_dair);
      add(vap_row, v_row, vap_scale * dE_dV);
      add(gas_air_row, v_row, air_scale * dH_dV);
      add(gas_air_row, a_row, air_scale * dH_dair);
      for (int e = 0; e < 4; ++e) {
        add(v_row, position_columns[e], -dE_dgap * dgap[e] / rho_w);
        add(a_row, position_columns[e], dH_dgap * dgap[e]);
        add(vap_row, position_columns[e], vap_scale * dE_dgap * dgap[e]);
        add(gas_air_row, position_columns[e], air_scale * dH_dgap * dgap[e]);
      }
      if (s >= 0) {
        // d/d(pore vapour) and d/d(pore air).
        const double dE_dmv = r.dE_dvapour, dH_dma = r.dH_dpore_air;
        add(v_row, gas_index(s, 0), -dE_dmv / rho_w);
        add(gas_index(s, 0), gas_index(s, 0), dE_dmv);
        add(a_row, gas_index(s, 1), dH_dma);
        add(gas_index(s, 1), gas_index(s, 1), -dH_dma);
      }
    }
  }
}

}  // namespace wetgrain
