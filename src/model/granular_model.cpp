#include "wetgrain/model/granular_model.hpp"

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/water/film_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace wetgrain {

void GranularModel::apply_controls(const Controls& c) {
  settings.suction = c.suction;
  settings.friction = c.friction;
  stress.p = c.p;
  stress.phi_mob = c.phi_mob;
}

GranularModel::SaturationChanges GranularModel::apply_saturation_rule(bool capillarity) {
  SaturationChanges changes;
  for (Contact& c : contacts) {
    if (!capillarity && c.has_meniscus) {
      c.has_meniscus = false;
      c.psi_hint = 0.0;
      c.meniscus_volume = c.suction = c.capillary_force = 0.0;
      ++changes.submerged;
    } else if (capillarity && c.contact_mode && !c.has_meniscus) {
      c.has_meniscus = true;
      ++changes.formed;
    }
  }
  if (changes.submerged + changes.formed > 0) update_boundary();  // the bonds (contacts or menisci) changed
  return changes;
}

void GranularModel::update_neighbours(bool force_rebuild) {
  if (!force_rebuild && neighbours.builds() > 0 && !neighbours.expired(particles.position)) return;
  if (skin <= 0.0) skin = 0.05 * particles.mean_diameter();
  const double reach = meniscus_reach(settings, particles.max_radius());
  neighbours.build(particles.position, particles.radius, reach, skin);
  // A meniscus whose pair leaves the list (liquid water can make a bridge outreach the list's
  // reach, which is sized at the scene's suction) ruptures: its water goes to its grains' films.
  std::vector<Contact> wet;
  const bool water_state = settings.water_mode == WaterMode::liquid || settings.water_mode == WaterMode::full;
  for (const Contact& c : contacts) {
    if (water_state && c.has_meniscus && c.meniscus_volume > 0.0) wet.push_back(c);
  }
  refresh_contacts(contacts, neighbours);
  std::size_t k = 0;
  for (Contact& c : wet) {
    while (k < contacts.size() && std::make_pair(contacts[k].i, contacts[k].j) < std::make_pair(c.i, c.j)) ++k;
    if (k < contacts.size() && contacts[k].i == c.i && contacts[k].j == c.j) continue;
    if (grain_water.size() != particles.size()) grain_water.assign(particles.size(), 0.0);
    if (grain_air.size() != particles.size()) grain_air.assign(particles.size(), 0.0);
    release_meniscus(c, &grain_water, &grain_air);
    ++events.menisci_ruptured;
  }
}

void GranularModel::update_boundary() { boundary = outer_boundary(particles.position, bond_pairs(contacts)); }

void GranularModel::evaluate_explicit_forces(double dt) {
  if (grain_water.size() != particles.size()) grain_water.assign(particles.size(), 0.0);
  settings.grain_water = &grain_water;
  if (grain_air.size() != particles.size()) grain_air.assign(particles.size(), 0.0);
  settings.grain_air = &grain_air;
  explicit_contact_forces(particles, contacts, settings, dt, force, torque, events);
  if (apply_boundary_stress && stress.p != 0.0) {
    add_boundary_tractions(boundary, particles.position, stress.sigma_horizontal(),
                           stress.sigma_vertical(), thickness, force);
  }
  for (std::size_t k = 0; k < external_force.size() && k < force.size(); ++k) force[k] += external_force[k];
}

double GranularModel::unbalanced_force_ratio() const {
  double largest = 0.0, sum = 0.0;
  int n = 0;
  for (const Contact& c : contacts) {
    if (c.touching()) {
      sum += std::fabs(c.mechanical_normal()) + c.capillary_force;
      ++n;
    }
  }
  // Damping forces vanish at rest; what is left of `force` is the unbalanced part.
  for (std::size_t k = 0; k < force.size(); ++k) largest = std::max(largest, norm(force[k]));
  const double mean = n ? sum / n : 0.0;
  return mean > 0.0 ? largest / mean : (largest > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
}

}  // namespace wetgrain

namespace wetgrain {

double GranularModel::total_water() const {
  double total = 0.0;
  for (const Contact& c : contacts) total += c.has_meniscus ? c.meniscus_volume : 0.0;
  for (double w : grain_water) total += w;
  return total + pore_water();
}

void GranularModel::initialise_liquid(double suction) {
  grain_water.assign(particles.size(), 0.0);
  for (Contact& c : contacts) {
    if (!c.has_meniscus) continue;
    capillary::PairGeometry g{particles.radius[c.i], particles.radius[c.j], c.gap, settings.contact_angle,
                              settings.surface_tension};
    try {
      const capillary::BridgeState b = capillary::toroidal_from_suction(g, suction);
      c.meniscus_volume = b.volume;
      c.suction = suction;
      c.psi_hint = b.psi1;
    } catch (const capillary::NoBridge&) {
      c.has_meniscus = false;
      c.meniscus_volume = 0.0;
    }
  }
  boundary_inflow = 0.0;
  initial_water = total_water();
}

double GranularModel::water_balance_error() const {
  return initial_water > 0.0 ? (total_water() - initial_water - boundary_inflow) / initial_water : 0.0;
}

double GranularModel::suction_spread(double boundary_suction) const {
  const double scale = std::max(boundary_suction, settings.saturation_suction);
  double spread = 0.0;
  if (!(scale > 0.0)) return spread;
  for (const Contact& c : contacts) {
    if (c.has_meniscus && c.meniscus_volume > 0.0 && !c.submerged) {
      spread = std::max(spread, std::fabs(c.suction - boundary_suction) / scale);
    }
  }
  return spread;
}

double GranularModel::mean_suction() const {
  double weighted = 0.0, volume = 0.0;
  for (const Contact& c : contacts) {
    if (c.has_meniscus && c.meniscus_volume > 0.0) {
      weighted += c.suction * c.meniscus_volume;
      volume += c.meniscus_volume;
    }
  }
  return volume > 0.0 ? weighted / volume : 0.0;
}

void GranularModel::settle_water(double boundary_suction) {
  const int n = particles.count();
  if (grain_water.size() != particles.size()) grain_water.assign(particles.size(), 0.0);
  const bool full = settings.water_mode == WaterMode::full;
  const double boundary_air = full ? water::boundary_dissolved_air_concentration(settings.water_transfer) : 0.0;
  std::vector<std::vector<int>> menisci_of(n);  // contacts holding water, by grain
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Contact& c = contacts[k];
    if (c.has_meniscus && c.meniscus_volume > 0.0) {
      menisci_of[c.i].push_back(static_cast<int>(k));
      menisci_of[c.j].push_back(static_cast<int>(k));
    }
  }
  std::vector<char> on_boundary(particles.size(), 0);
  if (boundary_films) {
    for (int g : boundary.walk) on_boundary[g] = 1;
  }
  // 0. A pending meniscus on a grain whose film holds water (from a ruptured meniscus) takes that
  //    film water first: it is the water nearest to it.
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    Contact& c = contacts[k];
    if (!c.has_meniscus || c.meniscus_volume > 0.0) continue;
    const double film = grain_water[c.i] + grain_water[c.j];
    if (!(film > 0.0)) continue;
    c.meniscus_volume = film;
    grain_water[c.i] = grain_water[c.j] = 0.0;
    if (full && grain_air.size() == particles.size()) {  // the film's dissolved air comes along
      c.dissolved_air += grain_air[c.i] + grain_air[c.j];
      grain_air[c.i] = grain_air[c.j] = 0.0;
    }
    menisci_of[c.i].push_back(static_cast<int>(k));
    menisci_of[c.j].push_back(static_cast<int>(k));
  }
  // 1. Pending menisci (formed empty at contact) take the volume of their bridge at the mean
  //    suction of their grains' menisci, from those menisci in proportion to their water; with
  //    none, a boundary grain's film supplies it at the boundary suction (counted as inflow).
  for (Contact& c : contacts) {
    if (!c.has_meniscus || c.meniscus_volume > 0.0) continue;
    std::vector<int> donors = menisci_of[c.i];
    donors.insert(donors.end(), menisci_of[c.j].begin(), menisci_of[c.j].end());
    std::sort(donors.begin(), donors.end());
    donors.erase(std::unique(donors.begin(), donors.end()), donors.end());
    double donor_water = 0.0, weighted = 0.0;
    for (int d : donors) {
      donor_water += contacts[d].meniscus_volume;
      weighted += contacts[d].suction * contacts[d].meniscus_volume;
    }
    const bool from_boundary = donors.empty() && (on_boundary[c.i] || on_boundary[c.j]);
    if (donors.empty() && !from_boundary) continue;  // stays pending: no water can reach it yet
    const double suction = from_boundary ? boundary_suction : weighted / donor_water;
    capillary::PairGeometry g{particles.radius[c.i], particles.radius[c.j], c.gap, settings.contact_angle,
                              settings.surface_tension};
    double wanted = 0.0;
    try {
      wanted = capillary::toroidal_from_suction(g, suction).volume;
    } catch (const capillary::NoBridge&) {
      continue;
    }
    if (from_boundary) {
      c.meniscus_volume = wanted;
      boundary_inflow += wanted;
      if (full) {  // boundary water brings the air of Henry's equilibrium at 1 atm
        c.dissolved_air = boundary_air * wanted;
        air_boundary_inflow += c.dissolved_air;
      }
    } else {
      const double taken = std::min(wanted, 0.5 * donor_water);  // never drain the donors
      const double fraction = taken / donor_water;
      double given = 0.0;
      for (int d : donors) {
        const double part = contacts[d].meniscus_volume * fraction;
        contacts[d].meniscus_volume -= part;
        given += part;
        if (full) {  // the air goes with the water, in the same proportion
          const double air = contacts[d].dissolved_air * fraction;
          contacts[d].dissolved_air -= air;
          c.dissolved_air += air;
        }
      }
      c.meniscus_volume = given;  // exactly what the donors lost
    }
    c.suction = suction;
    menisci_of[c.i].push_back(static_cast<int>(&c - contacts.data()));
    menisci_of[c.j].push_back(static_cast<int>(&c - contacts.data()));
  }
  // 2. Grain films go to the grain's menisci, equally.
  for (int g = 0; g < n; ++g) {
    if (grain_water[g] <= 0.0 || menisci_of[g].empty()) continue;
    const double share = grain_water[g] / static_cast<double>(menisci_of[g].size());
    double given = 0.0;
    for (std::size_t k = 0; k + 1 < menisci_of[g].size(); ++k) {
      contacts[menisci_of[g][k]].meniscus_volume += share;
      given += share;
    }
    contacts[menisci_of[g].back()].meniscus_volume += grain_water[g] - given;  // the rest, exactly
    grain_water[g] = 0.0;
    if (full && g < static_cast<int>(grain_air.size()) && grain_air[g] > 0.0) {
      const double air_share = grain_air[g] / static_cast<double>(menisci_of[g].size());
      double air_given = 0.0;
      for (std::size_t k = 0; k + 1 < menisci_of[g].size(); ++k) {
        contacts[menisci_of[g][k]].dissolved_air += air_share;
        air_given += air_share;
      }
      contacts[menisci_of[g].back()].dissolved_air += grain_air[g] - air_given;
      grain_air[g] = 0.0;
    }
  }
}

void GranularModel::explicit_water_step(double dt, double boundary_suction) {
  water_flow_step(dt, boundary_suction);
  pore_water_step(dt, boundary_suction);
}

void GranularModel::water_flow_step(double dt, double boundary_suction) {
  const int n = particles.count();
  const bool full = settings.water_mode == WaterMode::full;
  const double boundary_air = full ? water::boundary_dissolved_air_concentration(settings.water_transfer) : 0.0;
  settle_water(boundary_suction);
  std::vector<char> on_boundary(particles.size(), 0);
  if (boundary_films) {
    for (int g : boundary.walk) on_boundary[g] = 1;
  }
  // 3. Film flow (eq 13) by the paper's explicit pairwise relaxation.
  const Vec2 centre = walk_centre(boundary, particles.position);
  std::vector<water::FilmGrain> grains(particles.size());
  for (int g = 0; g < n; ++g) {
    grains[g].centre = particles.position[g];
    grains[g].radius = particles.radius[g];
    grains[g].on_boundary = on_boundary[g];
    const Vec2 out = particles.position[g] - centre;
    grains[g].outward = norm(out) > 0.0 ? out : Vec2{1.0, 0.0};
  }
  std::vector<water::FilmMeniscus> menisci;
  std::vector<int> contact_of;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Contact& c = contacts[k];
    if (!c.has_meniscus || !(c.meniscus_volume > 0.0)) continue;
    water::FilmMeniscus m;
    m.grain_a = c.i;
    m.grain_b = c.j;
    m.geometry = {particles.radius[c.i], particles.radius[c.j], c.gap, settings.contact_angle, settings.surface_tension};
    m.volume = c.meniscus_volume;
    m.psi_hint = c.psi_hint;
    menisci.push_back(m);
    contact_of.push_back(static_cast<int>(k));
  }
  water::FilmStepOptions film_options;
  std::vector<water::FilmTransfer> transfers;
  std::vector<double> volumes, air;
  if (full) {  // the film water carries its dissolved air (eq 14's companion, upwind)
    film_options.record = &transfers;
    for (std::size_t k = 0; k < menisci.size(); ++k) {
      volumes.push_back(menisci[k].volume);
      air.push_back(contacts[contact_of[k]].dissolved_air);
    }
  }
  const water::FilmStepResult r =
      water::film_relaxation_step(grains, menisci, boundary_suction, dt, settings.water_transfer, film_options);
  boundary_inflow += r.boundary_inflow;
  for (std::size_t k = 0; k < menisci.size(); ++k) contacts[contact_of[k]].meniscus_volume = menisci[k].volume;
  if (full) {
    water::carry_dissolved_air(transfers, volumes, air, boundary_air, air_boundary_inflow);
    for (std::size_t k = 0; k < menisci.size(); ++k) contacts[contact_of[k]].dissolved_air = air[k];
  }
}

}  // namespace wetgrain
