// The pores' gas and the menisci's dissolved air: see pore_gas.hpp.
#include "wetgrain/water/pore_gas.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "wetgrain/capillary/film.hpp"
#include "wetgrain/capillary/gas_exchange.hpp"
#include "wetgrain/capillary/gas_transfer.hpp"
#include "wetgrain/capillary/psychrometry.hpp"

namespace wetgrain::water {

using capillary::WaterTransferParameters;

ExteriorGas exterior_gas(double boundary_suction, const WaterTransferParameters& parameters) {
  return {capillary::equilibrium_vapour_pressure(boundary_suction, parameters), parameters.atmospheric_pressure};
}

double boundary_dissolved_air_concentration(const WaterTransferParameters& parameters) {
  return capillary::henry_equilibrium_concentration(parameters.atmospheric_pressure, parameters);
}

double pore_vapour_pressure(const GasPore& pore, const WaterTransferParameters& parameters) {
  return capillary::vapour_pressure_from_concentration(pore.vapour_mass / pore.volume, parameters);
}

double pore_dry_air_pressure(const GasPore& pore, const WaterTransferParameters& parameters) {
  return capillary::dry_air_pressure_from_density(pore.air_mass / pore.volume, parameters);
}

double two_reservoir_transfer(double conductance, double potential_i, double potential_j, double c_i, double c_j,
                              double dt) {
  const double difference = potential_j - potential_i;
  const double c = c_i + c_j;
  const double x = conductance * c * dt;
  if (!(c > 0.0) || x < 1e-300) return conductance * difference * dt;
  return difference / c * (-std::expm1(-x));
}

ConduitGeometry conduit_geometry(const GasPore& a, const GasPore& b, Vec2 bond_midpoint) {
  if (b.open) return {2.0 * norm(a.centroid - bond_midpoint), a.free_area};
  return {norm(a.centroid - b.centroid), b.free_area};
}

capillary::FilmAirDiffusion film_air_exchange(double radius, double angle, double psi_i, double psi_j,
                                              double suction_i, double suction_j, double concentration_i,
                                              double concentration_j, const WaterTransferParameters& parameters,
                                              double minimum_free_length_fraction) {
  const capillary::FilmGeometry geo =
      capillary::film_geometry(radius, angle, psi_i, psi_j, minimum_free_length_fraction * radius);
  return capillary::film_dissolved_air_diffusion(geo, suction_i, suction_j, concentration_i, concentration_j,
                                                 parameters);
}

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("pore_gas_step: " + what); }

// Moves `amount` into `into` from `from`, never more than `from` holds.
double move(double amount, double& into, double& from) {
  if (amount > from) amount = from;
  if (-amount > into) amount = -into;
  into += amount;
  from -= amount;
  return amount;
}

}  // namespace

GasStepResult pore_gas_step(std::vector<GasPore>& pores, const std::vector<GasConduit>& conduits,
                            std::vector<GasMeniscus>& menisci, const ExteriorGas& exterior, double dt,
                            const WaterTransferParameters& par) {
  if (!(dt >= 0.0) || !std::isfinite(dt)) fail("dt must be finite and >= 0");
  const int n = static_cast<int>(pores.size());
  for (int p = 0; p < n; ++p) {
    if (!pores[p].open && !pores[p].flooded && !(pores[p].volume > 0.0)) {
      std::ostringstream m;
      m << "closed pore " << p << " has gas volume " << pores[p].volume << " (must be > 0)";
      fail(m.str());
    }
  }
  auto check = [n](int p) {
    if (p < 0 || p >= n) {
      std::ostringstream m;
      m << "pore index " << p << " out of range [0, " << n << ")";
      fail(m.str());
    }
  };
  const capillary::GasLaw law = capillary::GasLaw::of(par);
  const double air_c = law.air;    // dp_a / d(M_a / V)
  const double vap_c = law.vapour;  // dp_v / d(M_v / V)
  const double henry_slope = law.henry_slope;
  const double exterior_vapour_concentration = capillary::vapour_concentration(exterior.vapour_pressure, par);
  const double exterior_gas_pressure = exterior.vapour_pressure + exterior.dry_air_pressure;
  GasStepResult result;
  double exterior_vapour = 0.0, exterior_air = 0.0;  // what the exterior gains (its own tally)

  // 1. Pore <-> pore.
  for (const GasConduit& k : conduits) {
    check(k.pore_i);
    check(k.pore_j);
    int i = k.pore_i, j = k.pore_j;
    if (i == j) continue;
    if (pores[i].open) std::swap(i, j);  // i is closed
    GasPore& a = pores[i];
    if (a.open || a.flooded || pores[j].flooded) continue;
    const bool reservoir = pores[j].open;
    const ConduitGeometry geometry = conduit_geometry(a, pores[j], k.bond_midpoint);
    const double distance = geometry.centroid_distance, area_j = geometry.far_free_area;
    if (!(distance > 0.0)) continue;
    double& vap_j = reservoir ? exterior_vapour : pores[j].vapour_mass;
    double& air_j = reservoir ? exterior_air : pores[j].air_mass;
    ++result.exchanges;
    // Eqs 4-6: dry air, driven by the total gas pressure.
    {
      const double K = capillary::convective_dry_air_mass_conductance(a.free_area, area_j, distance, par).conductance;
      const double pa = law.gas_pressure(a.vapour_mass, a.air_mass, a.volume);
      const double pb = reservoir ? exterior_gas_pressure
                                  : law.gas_pressure(pores[j].vapour_mass, pores[j].air_mass, pores[j].volume);
      const double cb = reservoir ? 0.0 : air_c / pores[j].volume;
      double amount = two_reservoir_transfer(K, pa, pb, air_c / a.volume, cb, dt);
      if (reservoir) {
        if (amount < -a.air_mass) amount = -a.air_mass;
        a.air_mass += amount;
        air_j -= amount;
      } else {
        amount = move(amount, a.air_mass, air_j);
      }
    }
    // Eq 7: vapour, driven by its concentration.
    {
      const double K = capillary::vapour_diffusion_conductance(a.free_area, area_j, distance, par).conductance;
      const double ca = capillary::GasLaw::vapour_concentration(a.vapour_mass, a.volume);
      const double cb = reservoir ? exterior_vapour_concentration
                                  : capillary::GasLaw::vapour_concentration(pores[j].vapour_mass, pores[j].volume);
      double amount = two_reservoir_transfer(K, ca, cb, 1.0 / a.volume, reservoir ? 0.0 : 1.0 / pores[j].volume, dt);
      if (reservoir) {
        if (amount < -a.vapour_mass) amount = -a.vapour_mass;
        a.vapour_mass += amount;
        vap_j -= amount;
      } else {
        move(amount, a.vapour_mass, vap_j);
      }
    }
  }

  // 2. Pore <-> meniscus.
  for (GasMeniscus& m : menisci) {
    if (!m.active || !(m.water_volume > 0.0)) continue;
    check(m.pores[0]);
    check(m.pores[1]);
    const bool one_pore = m.pores[0] == m.pores[1];
    for (int side = 0; side < (one_pore ? 1 : 2); ++side) {
      GasPore& pore = pores[m.pores[side]];
      if (pore.flooded) continue;
      const double area = (one_pore ? 1.0 : 0.5) * m.interface_area;
      if (!(area > 0.0)) continue;
      const bool reservoir = pore.open;
      ++result.exchanges;
      // Eqs 8-9: vapour into the pore from the meniscus; the meniscus's p_v,eq is linearised in
      // its water: receiving dM raises s by ds/dV dM / rho_w, hence p_v,eq by c_men dM.
      {
        const double s = m.suction;
        const double peq = capillary::equilibrium_vapour_pressure(s, par);
        const double c_men = capillary::equilibrium_vapour_pressure_derivative(s, par) * m.dsuction_dvolume /
                             par.water_density;
        const double pv = reservoir ? exterior.vapour_pressure : law.vapour_pressure(pore.vapour_mass, pore.volume);
        const double K = law.evaporation_conductance(area);
        double amount = two_reservoir_transfer(K, pv, peq, reservoir ? 0.0 : vap_c / pore.volume,
                                               std::max(c_men, 0.0), dt);
        // The meniscus gives at most half its water; the pore at most all its vapour.
        const double water_mass = m.water_volume * par.water_density;
        amount = std::min(amount, 0.5 * water_mass);
        if (!reservoir) amount = std::max(amount, -pore.vapour_mass);
        m.water_volume -= amount / par.water_density;
        if (reservoir) {
          exterior_vapour += amount;
        } else {
          pore.vapour_mass += amount;
          result.evaporated += amount;
        }
      }
      // Eqs 10-11: air into the meniscus from the pore, towards Henry's C_eq(p_a).
      {
        const double pa = reservoir ? exterior.dry_air_pressure : law.dry_air_pressure(pore.air_mass, pore.volume);
        const double ceq = law.henry_concentration(pa);
        const double c = m.dissolved_air / m.water_volume;
        const double K = law.dissolution_conductance(area);
        double amount = two_reservoir_transfer(K, c, ceq, 1.0 / m.water_volume,
                                               reservoir ? 0.0 : henry_slope * air_c / pore.volume, dt);
        amount = std::max(amount, -m.dissolved_air);
        if (!reservoir) amount = std::min(amount, pore.air_mass);
        m.dissolved_air += amount;
        if (reservoir) {
          exterior_air -= amount;
        } else {
          pore.air_mass -= amount;
        }
      }
    }
  }
  result.vapour_inflow = -exterior_vapour;
  result.air_inflow = -exterior_air;
  return result;
}

void carry_dissolved_air(const std::vector<FilmTransfer>& transfers, std::vector<double>& volumes,
                         std::vector<double>& air, double boundary_concentration, double& air_inflow) {
  for (const FilmTransfer& t : transfers) {
    const int i = t.i, j = t.j;
    if (j < 0) {
      if (t.volume > 0.0) {
        const double m = boundary_concentration * t.volume;
        air[i] += m;
        air_inflow += m;
      } else if (volumes[i] > 0.0) {
        const double m = std::min(air[i], air[i] / volumes[i] * (-t.volume));
        air[i] -= m;
        air_inflow -= m;
      }
      volumes[i] += t.volume;
      continue;
    }
    // Upwind: the donor's concentration, never more than the donor holds.
    if (t.volume > 0.0 && volumes[j] > 0.0) {
      move(std::min(air[j], air[j] / volumes[j] * t.volume), air[i], air[j]);
    } else if (t.volume < 0.0 && volumes[i] > 0.0) {
      move(std::min(air[i], air[i] / volumes[i] * (-t.volume)), air[j], air[i]);
    }
    volumes[i] += t.volume;
    volumes[j] -= t.volume;
  }
}

void film_air_diffusion_step(const std::vector<FilmGrain>& grains, const std::vector<FilmMeniscus>& menisci,
                             const std::vector<capillary::BridgeState>& bridges, const std::vector<char>& inactive,
                             std::vector<double>& air, double dt, const WaterTransferParameters& parameters,
                             double minimum_free_length_fraction) {
  std::vector<std::vector<int>> on_grain(grains.size());
  for (std::size_t m = 0; m < menisci.size(); ++m) {
    if (inactive[m] || !(menisci[m].volume > 0.0)) continue;
    on_grain[menisci[m].grain_a].push_back(static_cast<int>(m));
    on_grain[menisci[m].grain_b].push_back(static_cast<int>(m));
  }
  auto psi_on = [&](int m, int g) { return menisci[m].grain_a == g ? bridges[m].psi1 : bridges[m].psi2; };
  auto direction = [&](int m, int g) {
    const int other = menisci[m].grain_a == g ? menisci[m].grain_b : menisci[m].grain_a;
    return grains[other].centre - grains[g].centre;
  };
  for (std::size_t g = 0; g < grains.size(); ++g) {
    const std::vector<int>& list = on_grain[g];
    const int gi = static_cast<int>(g);
    for (std::size_t a = 0; a < list.size(); ++a) {
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        const int i = list[a], j = list[b];
        const Vec2 di = direction(i, gi), dj = direction(j, gi);
        const double angle = std::atan2(std::fabs(cross(di, dj)), dot(di, dj));
        const double vi = menisci[i].volume, vj = menisci[j].volume;
        const capillary::FilmAirDiffusion d =
            film_air_exchange(grains[g].radius, angle, psi_on(i, gi), psi_on(j, gi), bridges[i].suction,
                              bridges[j].suction, air[i] / vi, air[j] / vj, parameters, minimum_free_length_fraction);
        const double amount = two_reservoir_transfer(d.conductance, air[i] / vi, air[j] / vj, 1.0 / vi, 1.0 / vj, dt);
        move(amount, air[i], air[j]);
      }
    }
  }
}

// --- PoreField ---------------------------------------------------------------------------------

namespace {

bool inside_walk(const std::vector<int>& walk, const std::vector<Vec2>& centres, Vec2 point) {
  bool inside = false;
  const std::size_t n = walk.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = centres[walk[k]], b = centres[walk[(k + 1) % n]];
    if ((a.y > point.y) != (b.y > point.y)) {
      const double x = a.x + (point.y - a.y) / (b.y - a.y) * (b.x - a.x);
      if (point.x < x) inside = !inside;
    }
  }
  return inside;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

long long bond_key(const std::pair<int, int>& b) {
  const int i = std::min(b.first, b.second), j = std::max(b.first, b.second);
  return (static_cast<long long>(i) << 32) | static_cast<long long>(j);
}

}  // namespace

int pore_containing(const PoreNetwork& network, const std::vector<Vec2>& centres, Vec2 point) {
  int best = network.exterior;
  double best_area = 0.0;
  for (const Pore& p : network.pores) {
    if (p.open || p.walk.size() < 3) continue;
    if (!inside_walk(p.walk, centres, point)) continue;
    if (best == network.exterior || p.polygon_area < best_area) {
      best = p.id;
      best_area = p.polygon_area;
    }
  }
  return best;
}

void PoreField::build(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                      const std::vector<std::pair<int, int>>& new_bonds, const std::vector<double>& meniscus_area,
                      double thickness) {
  network = build_pore_network(centres, radii, new_bonds, meniscus_area);
  bonds = new_bonds;
  const std::size_t n = network.pores.size();
  gas_volume.assign(n, 0.0);
  free_area.assign(n, 0.0);
  for (const Pore& p : network.pores) {
    if (p.open) continue;
    free_area[p.id] = std::max(p.free_area, volume_floor_fraction * std::fabs(p.polygon_area));
    gas_volume[p.id] = free_area[p.id] * thickness;
  }
}

void PoreField::initialise(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                           const std::vector<std::pair<int, int>>& new_bonds, const std::vector<double>& meniscus_area,
                           double thickness, const ExteriorGas* gas, const WaterTransferParameters& par) {
  build(centres, radii, new_bonds, meniscus_area, thickness);
  content.assign(network.pores.size(), PoreContent{});
  if (gas) {
    const double cv = capillary::vapour_concentration(gas->vapour_pressure, par);
    const double ca = capillary::dry_air_density(gas->dry_air_pressure, par);
    for (const Pore& p : network.pores) {
      if (p.open) continue;
      content[p.id].vapour_mass = cv * gas_volume[p.id];
      content[p.id].air_mass = ca * gas_volume[p.id];
    }
  }
  built_ = true;
}

CarryResult PoreField::rebuild(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                               const std::vector<std::pair<int, int>>& new_bonds,
                               const std::vector<double>& meniscus_area, double thickness, const ExteriorGas* gas,
                               const WaterTransferParameters& par) {
  CarryResult result;
  if (!built_) {
    initialise(centres, radii, new_bonds, meniscus_area, thickness, gas, par);
    return result;
  }
  const PoreNetwork old_network = std::move(network);
  const std::vector<std::pair<int, int>> old_bonds = std::move(bonds);
  const std::vector<PoreContent> old_content = std::move(content);
  build(centres, radii, new_bonds, meniscus_area, thickness);
  const int n_old = static_cast<int>(old_network.pores.size());
  const int n_new = static_cast<int>(network.pores.size());
  UnionFind groups(n_old + n_new);
  std::vector<char> linked(static_cast<std::size_t>(n_old + n_new), 0);
  std::map<long long, int> old_index;
  for (std::size_t b = 0; b < old_bonds.size(); ++b) old_index[bond_key(old_bonds[b])] = static_cast<int>(b);
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const auto it = old_index.find(bond_key(bonds[b]));
    if (it == old_index.end()) continue;
    const int ob = it->second;
    // The same bond may be given the other way round: then its sides swap.
    const bool same_way = old_bonds[ob].first == bonds[b].first;
    for (int side = 0; side < 2; ++side) {
      const int o = old_network.bond_pores[ob][same_way ? side : 1 - side];
      const int nw = n_old + network.bond_pores[b][side];
      groups.unite(o, nw);
      linked[o] = linked[nw] = 1;
    }
  }
  // Pores with no bond in common: the group of the pore that holds their centroid.
  for (int o = 0; o < n_old; ++o) {
    if (linked[o] || old_network.pores[o].open) continue;
    groups.unite(o, n_old + pore_containing(network, centres, old_network.pores[o].centroid));
  }
  for (int p = 0; p < n_new; ++p) {
    if (linked[n_old + p] || network.pores[p].open) continue;
    groups.unite(n_old + p, pore_containing(old_network, centres, network.pores[p].centroid));
  }
  // The groups: sum the old, split over the new.
  std::map<int, std::vector<int>> old_of, new_of;
  for (int o = 0; o < n_old; ++o) old_of[groups.find(o)].push_back(o);
  for (int p = 0; p < n_new; ++p) new_of[groups.find(n_old + p)].push_back(p);
  content.assign(static_cast<std::size_t>(n_new), PoreContent{});
  for (auto& [root, olds] : old_of) {
    const std::vector<int>& news = new_of[root];
    PoreContent sum;
    bool all_flooded = true, exterior = false;
    for (int o : olds) {
      if (old_network.pores[o].open) {
        exterior = true;
        continue;
      }
      sum.vapour_mass += old_content[o].vapour_mass;
      sum.air_mass += old_content[o].air_mass;
      sum.water_volume += old_content[o].water_volume;
      all_flooded = all_flooded && old_content[o].flooded;
    }
    for (int p : news) exterior = exterior || network.pores[p].open;
    if (exterior) {
      if (olds.size() > 1) ++result.opened;
      if (news.size() > 1) ++result.closed;
    } else {
      if (news.size() > 1) ++result.splits;
      if (olds.size() > 1) ++result.merges;
    }
    if (exterior || news.empty()) {
      result.vapour_inflow -= sum.vapour_mass;
      result.air_inflow -= sum.air_mass;
      result.water_inflow -= sum.water_volume;
      if (gas) {
        const double cv = capillary::vapour_concentration(gas->vapour_pressure, par);
        const double ca = capillary::dry_air_density(gas->dry_air_pressure, par);
        for (int p : news) {
          if (network.pores[p].open) continue;
          content[p].vapour_mass = cv * gas_volume[p];
          content[p].air_mass = ca * gas_volume[p];
          result.vapour_inflow += content[p].vapour_mass;
          result.air_inflow += content[p].air_mass;
        }
      }
      continue;
    }
    double total_volume = 0.0;
    for (int p : news) total_volume += gas_volume[p];
    PoreContent given;
    for (std::size_t k = 0; k < news.size(); ++k) {
      PoreContent& c = content[news[k]];
      c.flooded = all_flooded;
      if (k + 1 == news.size()) {  // the rest, so that the sums are exact
        c.vapour_mass = sum.vapour_mass - given.vapour_mass;
        c.air_mass = sum.air_mass - given.air_mass;
        c.water_volume = sum.water_volume - given.water_volume;
        break;
      }
      const double f = total_volume > 0.0 ? gas_volume[news[k]] / total_volume : 1.0 / static_cast<double>(news.size());
      c.vapour_mass = f * sum.vapour_mass;
      c.air_mass = f * sum.air_mass;
      c.water_volume = f * sum.water_volume;
      given.vapour_mass += c.vapour_mass;
      given.air_mass += c.air_mass;
      given.water_volume += c.water_volume;
    }
  }
  // New pores in no group with an old pore (cannot happen: every new closed pore is linked or
  // placed in an old one; kept for safety): the exterior gas, counted as inflow.
  for (int p = 0; p < n_new; ++p) {
    if (network.pores[p].open || old_of.count(groups.find(n_old + p))) continue;
    if (gas) {
      content[p].vapour_mass = capillary::vapour_concentration(gas->vapour_pressure, par) * gas_volume[p];
      content[p].air_mass = capillary::dry_air_density(gas->dry_air_pressure, par) * gas_volume[p];
      result.vapour_inflow += content[p].vapour_mass;
      result.air_inflow += content[p].air_mass;
    }
  }
  return result;
}

double PoreField::vapour_total() const {
  double s = 0.0;
  for (const PoreContent& c : content) s += c.vapour_mass;
  return s;
}
double PoreField::air_total() const {
  double s = 0.0;
  for (const PoreContent& c : content) s += c.air_mass;
  return s;
}
double PoreField::water_total() const {
  double s = 0.0;
  for (const PoreContent& c : content) s += c.water_volume;
  return s;
}

}  // namespace wetgrain::water
