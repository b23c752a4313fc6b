// The pores of the water modes: the network rebuilt with its contents carried over, flooding at
// s_sat and draining (liquid and full modes), and the gas exchanges of the full mode
// (docs/theory/water_laws.md sections 9 and 10; water/pore_gas.hpp).
#include <algorithm>
#include <cmath>

#include "wetgrain/capillary/psychrometry.hpp"
#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/model/granular_model.hpp"

namespace wetgrain {

namespace {

// The solved bridges of the menisci holding water, by contact index (ok = false: none).
struct MeniscusBridge {
  bool ok = false;
  capillary::BridgeState bridge;
  double dsuction_dvolume = 0.0;
};

std::vector<MeniscusBridge> solve_menisci(const GranularModel& m) {
  std::vector<MeniscusBridge> out(m.contacts.size());
  for (std::size_t k = 0; k < m.contacts.size(); ++k) {
    const Contact& c = m.contacts[k];
    if (!c.has_meniscus || !(c.meniscus_volume > 0.0)) continue;
    const capillary::PairGeometry g{m.particles.radius[c.i], m.particles.radius[c.j], c.gap,
                                    m.settings.contact_angle, m.settings.surface_tension};
    try {
      capillary::BridgeDerivatives d;
      out[k].bridge = capillary::toroidal_from_volume(g, c.meniscus_volume, &d, c.psi_hint);
      out[k].dsuction_dvolume = d.dsuction_dvolume;
      out[k].ok = true;
    } catch (const capillary::NoBridge&) {
    }
  }
  return out;
}

// The wetted perimeter of a closed pore: the arcs of its grains that face it, sum of r_v w_v over
// the visits of its contour (w_v the wedge of pores.md), for the air-entry suction.
double wetted_perimeter(const Pore& pore, const Particles& p) {
  const std::size_t n = pore.walk.size();
  double length = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const int u = pore.walk[(k + n - 1) % n], v = pore.walk[k], w = pore.walk[(k + 1) % n];
    const Vec2 to_next = p.position[w] - p.position[v], to_prev = p.position[u] - p.position[v];
    double wedge = std::atan2(cross(to_next, to_prev), dot(to_next, to_prev));
    if (u == w) wedge = 2.0 * constants::pi;
    if (wedge < 0.0) wedge += 2.0 * constants::pi;
    length += p.radius[v] * wedge;
  }
  return length;
}

// Gives `water` [m^3] to the films of the pore's contour grains, equally (the last gets the rest).
void release_to_films(const Pore& pore, double water, std::vector<double>& grain_water) {
  std::vector<int> grains = pore.walk;
  std::sort(grains.begin(), grains.end());
  grains.erase(std::unique(grains.begin(), grains.end()), grains.end());
  if (grains.empty() || !(water > 0.0)) return;
  const double share = water / static_cast<double>(grains.size());
  double given = 0.0;
  for (std::size_t k = 0; k + 1 < grains.size(); ++k) {
    grain_water[grains[k]] += share;
    given += share;
  }
  grain_water[grains.back()] += water - given;
}

}  // namespace

double GranularModel::pore_water() const {
  return pore_field.water_total() + pore_field.vapour_total() / settings.water_transfer.water_density;
}

int GranularModel::flooded_pore_count() const {
  int n = 0;
  for (const water::PoreContent& c : pore_field.content) n += c.flooded ? 1 : 0;
  return n;
}

double GranularModel::total_air() const {
  double total = pore_field.air_total();
  for (const Contact& c : contacts) total += c.has_meniscus ? c.dissolved_air : 0.0;
  for (double a : grain_air) total += a;
  return total;
}

double GranularModel::air_balance_error() const {
  return initial_air > 0.0 ? (total_air() - initial_air - air_boundary_inflow) / initial_air : 0.0;
}

GranularModel::GasNetwork GranularModel::gas_network() const {
  GasNetwork gas;
  const PoreNetwork& net = pore_field.network;
  gas.pores.resize(net.pores.size());
  for (const Pore& pore : net.pores) {
    water::GasPore& g = gas.pores[pore.id];
    g.open = pore.open;
    g.flooded = !pore.open && pore_field.content[pore.id].flooded;
    g.free_area = pore_field.free_area[pore.id];
    g.volume = pore_field.gas_volume[pore.id];
    g.centroid = pore.centroid;
    g.vapour_mass = pore_field.content[pore.id].vapour_mass;
    g.air_mass = pore_field.content[pore.id].air_mass;
  }
  gas.sides.assign(contacts.size(), {{-1, -1}});
  for (std::size_t b = 0; b < pore_field.bonds.size(); ++b) {
    const int i = std::min(pore_field.bonds[b].first, pore_field.bonds[b].second);
    const int j = std::max(pore_field.bonds[b].first, pore_field.bonds[b].second);
    const auto at = std::lower_bound(contacts.begin(), contacts.end(), std::make_pair(i, j),
                                     [](const Contact& c, const std::pair<int, int>& key) {
                                       return std::make_pair(c.i, c.j) < key;
                                     });
    if (at == contacts.end() || at->i != i || at->j != j) continue;  // left the neighbour list
    const std::array<int, 2> sides = net.bond_pores[b];
    gas.sides[static_cast<std::size_t>(at - contacts.begin())] = sides;
    if (sides[0] != sides[1]) {
      gas.conduits.push_back({sides[0], sides[1], 0.5 * (particles.position[i] + particles.position[j])});
    }
  }
  return gas;
}

void GranularModel::initialise_pores(double boundary_suction) {
  const bool full = settings.water_mode == WaterMode::full;
  grain_air.assign(particles.size(), 0.0);
  if (full) {
    const double c = water::boundary_dissolved_air_concentration(settings.water_transfer);
    for (Contact& k : contacts) k.dissolved_air = k.has_meniscus ? c * k.meniscus_volume : 0.0;
  }
  pore_field = water::PoreField{};
  pore_events = PoreEvents{};
  air_boundary_inflow = 0.0;
  pore_water_step(0.0, boundary_suction);  // builds the network: no exchange at dt = 0
  initial_water = total_water();
  initial_air = total_air();
}

namespace {

// The bonds of the current state (solid contacts and menisci), as the pore network sees them.
struct PoreBonds {
  std::vector<std::pair<int, int>> bonds;
  std::vector<int> contact_of_bond;
};

// 1. The network of the current bonds, its contents carried over from the last one.
PoreBonds rebuild_pore_network(GranularModel& m, const std::vector<MeniscusBridge>& bridges,
                               const water::ExteriorGas& exterior, double rho_w) {
  const bool full = m.settings.water_mode == WaterMode::full;
  const Particles& particles = m.particles;
  PoreBonds out;
  std::vector<double> areas;
  for (std::size_t k = 0; k < m.contacts.size(); ++k) {
    const Contact& c = m.contacts[k];
    if (!c.touching() && !c.has_meniscus) continue;
    out.bonds.emplace_back(c.i, c.j);
    double area = 0.0;
    if (bridges[k].ok) {
      const capillary::BridgeState& b = bridges[k].bridge;
      try {
        area = meniscus_cross_section_area(particles.radius[c.i], particles.radius[c.j], c.gap, b.psi1, b.psi2,
                                           b.meridian_radius);
      } catch (const std::invalid_argument&) {
        area = 0.0;
      }
    }
    areas.push_back(area);
    out.contact_of_bond.push_back(static_cast<int>(k));
  }
  const double t = m.thickness > 0.0 ? m.thickness : particles.mean_diameter();
  const water::CarryResult carried =
      m.pore_field.rebuild(particles.position, particles.radius, out.bonds, areas, t, full ? &exterior : nullptr,
                           m.settings.water_transfer);
  ++m.pore_events.rebuilds;
  m.boundary_inflow += carried.water_inflow + carried.vapour_inflow / rho_w;
  m.air_boundary_inflow += carried.air_inflow;
  return out;
}

// 2. Flooding (docs/theory/water_laws.md section 10): a closed pore whose menisci are all at or
// below s_sat (or with no free area left) fills.
void flood_pores(GranularModel& m, const PoreBonds& pb) {
  const PoreNetwork& net = m.pore_field.network;
  std::vector<water::PoreContent>& content = m.pore_field.content;
  for (const Pore& pore : net.pores) {
    if (pore.open || content[pore.id].flooded) continue;
    double largest = -INFINITY;
    int menisci = 0;
    for (int b : net.bonds_of_pore(pore.id)) {
      const Contact& c = m.contacts[pb.contact_of_bond[b]];
      if (!c.has_meniscus || !(c.meniscus_volume > 0.0)) continue;
      ++menisci;
      largest = std::max(largest, c.suction);
    }
    if (menisci > 0 && (largest <= m.settings.saturation_suction || pore.free_area <= 0.0)) {
      content[pore.id].flooded = true;
      ++m.pore_events.floods;
    }
  }
}

bool is_flooded(const GranularModel& m, int p, bool exterior_flooded) {
  return m.pore_field.network.pores[p].open ? exterior_flooded : m.pore_field.content[p].flooded;
}

// A meniscus between two flooded pores is submerged: its water and air join the pores' (half
// each; all to the closed one when the other side is the exterior; out when both are).
void submerge_menisci(GranularModel& m, const PoreBonds& pb, bool exterior_flooded) {
  const PoreNetwork& net = m.pore_field.network;
  std::vector<water::PoreContent>& content = m.pore_field.content;
  for (std::size_t b = 0; b < pb.bonds.size(); ++b) {
    Contact& c = m.contacts[pb.contact_of_bond[b]];
    int left = net.bond_pores[b][0], right = net.bond_pores[b][1];
    if (!is_flooded(m, left, exterior_flooded) || !is_flooded(m, right, exterior_flooded)) {
      c.submerged = false;  // air on one side again: a meniscus forms there (pending, then filled)
      continue;
    }
    if (!c.has_meniscus) continue;
    if (net.pores[left].open) left = right;
    if (net.pores[right].open) right = left;
    if (net.pores[left].open) {
      m.boundary_inflow -= c.meniscus_volume;
      m.air_boundary_inflow -= c.dissolved_air;
    } else {
      const double half = 0.5 * c.meniscus_volume, half_air = 0.5 * c.dissolved_air;
      content[left].water_volume += half;
      content[right].water_volume += c.meniscus_volume - half;
      content[left].air_mass += half_air;
      content[right].air_mass += c.dissolved_air - half_air;
    }
    c.has_meniscus = false;
    c.submerged = true;
    c.meniscus_volume = c.dissolved_air = 0.0;
    c.capillary_force = 0.0;
    c.suction = 0.0;
    ++m.pore_events.submerged;
  }
}

// Draining: a flooded pore next to an air-filled one empties when the suction at its air-facing
// menisci (or at the boundary) exceeds its air-entry value sigma L / A (and s_sat); its water
// goes to its grains' films, from where the next flow step gives it to their menisci.
void drain_pores(GranularModel& m, const PoreBonds& pb, double boundary_suction, bool exterior_flooded) {
  const PoreNetwork& net = m.pore_field.network;
  std::vector<water::PoreContent>& content = m.pore_field.content;
  for (const Pore& pore : net.pores) {
    if (pore.open) continue;
    water::PoreContent& pc = content[pore.id];
    if (!pc.flooded) {
      if (pc.water_volume > 0.0) {  // a flooded pore merged with an air-filled one
        release_to_films(pore, pc.water_volume, m.grain_water);
        pc.water_volume = 0.0;
      }
      continue;
    }
    bool air_neighbour = false;
    double suction = -INFINITY;
    for (int b : net.bonds_of_pore(pore.id)) {
      const int other = net.bond_pores[b][0] == pore.id ? net.bond_pores[b][1] : net.bond_pores[b][0];
      if (other == pore.id || is_flooded(m, other, exterior_flooded)) continue;
      air_neighbour = true;
      if (net.pores[other].open) suction = std::max(suction, boundary_suction);
      const Contact& c = m.contacts[pb.contact_of_bond[b]];
      if (c.has_meniscus && c.meniscus_volume > 0.0) suction = std::max(suction, c.suction);
    }
    if (!air_neighbour || !(pore.free_area > 0.0)) continue;
    const double air_entry = m.settings.surface_tension * wetted_perimeter(pore, m.particles) / pore.free_area;
    if (!(suction > std::max(air_entry, m.settings.saturation_suction))) continue;
    pc.flooded = false;
    release_to_films(pore, pc.water_volume, m.grain_water);
    pc.water_volume = 0.0;
    ++m.pore_events.drains;
    for (int b : net.bonds_of_pore(pore.id)) m.contacts[pb.contact_of_bond[b]].submerged = false;
  }
}

// Eq 14: dissolved air diffusing along the films between the menisci of each grain (contacts
// `meniscus_contact`, whose bridges are solved).
void diffuse_film_air(GranularModel& m, const std::vector<MeniscusBridge>& bridges,
                      const std::vector<int>& meniscus_contact, double dt) {
  std::vector<water::FilmGrain> grains(m.particles.size());
  for (std::size_t g = 0; g < m.particles.size(); ++g) {
    grains[g].centre = m.particles.position[g];
    grains[g].radius = m.particles.radius[g];
  }
  std::vector<water::FilmMeniscus> film;
  std::vector<capillary::BridgeState> states;
  std::vector<double> air;
  for (int k : meniscus_contact) {
    const Contact& c = m.contacts[k];
    water::FilmMeniscus fm;
    fm.grain_a = c.i;
    fm.grain_b = c.j;
    fm.volume = c.meniscus_volume;
    film.push_back(fm);
    states.push_back(bridges[k].bridge);
    air.push_back(c.dissolved_air);
  }
  water::film_air_diffusion_step(grains, film, states, std::vector<char>(film.size(), 0), air, dt,
                                 m.settings.water_transfer);
  for (std::size_t k = 0; k < meniscus_contact.size(); ++k) m.contacts[meniscus_contact[k]].dissolved_air = air[k];
}

// 3. Full mode: the gas exchanges (eqs 4-11), one explicit relaxation step, then eq 14.
void exchange_pore_gas(GranularModel& m, const std::vector<MeniscusBridge>& bridges, const PoreBonds& pb,
                       const water::ExteriorGas& exterior, bool exterior_flooded, double dt, double rho_w) {
  const PoreNetwork& net = m.pore_field.network;
  std::vector<water::PoreContent>& content = m.pore_field.content;
  GranularModel::GasNetwork gas = m.gas_network();
  std::vector<water::GasPore>& pores = gas.pores;
  pores[net.exterior].flooded = exterior_flooded;
  std::vector<water::GasMeniscus> menisci;
  std::vector<int> meniscus_contact;
  for (std::size_t b = 0; b < pb.bonds.size(); ++b) {
    const Contact& c = m.contacts[pb.contact_of_bond[b]];
    const MeniscusBridge& mb = bridges[pb.contact_of_bond[b]];
    if (!c.has_meniscus || !mb.ok) continue;
    water::GasMeniscus g;
    g.pores = gas.sides[pb.contact_of_bond[b]];
    g.interface_area = mb.bridge.interface_area;
    g.suction = mb.bridge.suction;
    g.dsuction_dvolume = mb.dsuction_dvolume;
    g.water_volume = c.meniscus_volume;
    g.dissolved_air = c.dissolved_air;
    menisci.push_back(g);
    meniscus_contact.push_back(pb.contact_of_bond[b]);
  }
  const water::GasStepResult r = water::pore_gas_step(pores, gas.conduits, menisci, exterior, dt, m.settings.water_transfer);
  m.boundary_inflow += r.vapour_inflow / rho_w;
  m.air_boundary_inflow += r.air_inflow;
  for (const Pore& pore : net.pores) {
    content[pore.id].vapour_mass = pores[pore.id].vapour_mass;
    content[pore.id].air_mass = pores[pore.id].air_mass;
  }
  for (std::size_t k = 0; k < menisci.size(); ++k) {
    Contact& c = m.contacts[meniscus_contact[k]];
    c.meniscus_volume = menisci[k].water_volume;
    c.dissolved_air = menisci[k].dissolved_air;
  }
  diffuse_film_air(m, bridges, meniscus_contact, dt);
}

}  // namespace

void GranularModel::pore_water_step(double dt, double boundary_suction) {
  const bool full = settings.water_mode == WaterMode::full;
  const double rho_w = settings.water_transfer.water_density;
  if (grain_water.size() != particles.size()) grain_water.assign(particles.size(), 0.0);
  if (grain_air.size() != particles.size()) grain_air.assign(particles.size(), 0.0);
  const std::vector<MeniscusBridge> bridges = solve_menisci(*this);
  const water::ExteriorGas exterior = water::exterior_gas(boundary_suction, settings.water_transfer);
  const PoreBonds pb = rebuild_pore_network(*this, bridges, exterior, rho_w);
  flood_pores(*this, pb);
  // DECISION: the exterior counts as flooded while the boundary suction is at or below s_sat (the
  // sample stands in free water).
  const bool exterior_flooded = boundary_suction <= settings.saturation_suction;
  submerge_menisci(*this, pb, exterior_flooded);
  drain_pores(*this, pb, boundary_suction, exterior_flooded);
  if (full && dt != 0.0) exchange_pore_gas(*this, bridges, pb, exterior, exterior_flooded, dt, rho_w);
}

}  // namespace wetgrain
