#include "wetgrain/model/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wetgrain/capillary/toroidal_bridge.hpp"

namespace wetgrain {

WaterMode water_mode_by_name(const std::string& name) {
  if (name == "dry") return WaterMode::dry;
  if (name == "uniform") return WaterMode::uniform;
  if (name == "liquid") return WaterMode::liquid;
  if (name == "full") return WaterMode::full;
  throw std::invalid_argument("water mode '" + name + "': expected dry, uniform, liquid or full");
}

const char* water_mode_name(WaterMode mode) {
  switch (mode) {
    case WaterMode::dry: return "dry";
    case WaterMode::uniform: return "uniform";
    case WaterMode::liquid: return "liquid";
    case WaterMode::full: return "full";
  }
  return "?";
}

double meniscus_reach(const ForceSettings& settings, double max_radius) {
  if (settings.water_mode == WaterMode::dry || settings.suction <= settings.saturation_suction) {
    return 0.0;
  }
  // The largest bridge at this suction sits between the two largest grains in contact.
  capillary::PairGeometry g;
  g.r1 = g.r2 = max_radius;
  g.gap = 0.0;
  g.contact_angle = settings.contact_angle;
  g.surface_tension = settings.surface_tension;
  const capillary::BridgeState b = capillary::toroidal_from_suction(g, settings.suction);
  return capillary::lian_rupture_distance(b.volume, settings.contact_angle);
}

void refresh_contacts(std::vector<Contact>& contacts, const NeighbourList& list) {
  std::vector<Contact> merged;
  merged.reserve(list.pairs().size());
  std::size_t k = 0;
  for (const auto& [i, j] : list.pairs()) {
    while (k < contacts.size() && std::make_pair(contacts[k].i, contacts[k].j) < std::make_pair(i, j)) {
      ++k;  // a pair that left the list: it no longer interacts (beyond reach + skin)
    }
    if (k < contacts.size() && contacts[k].i == i && contacts[k].j == j) {
      merged.push_back(contacts[k]);
    } else {
      Contact c;
      c.i = i;
      c.j = j;
      merged.push_back(c);
    }
  }
  contacts.swap(merged);
}

void explicit_contact_forces(const Particles& p, std::vector<Contact>& contacts,
                             const ForceSettings& s, double dt, std::vector<Vec2>& force,
                             std::vector<double>& torque, ContactEvents& events) {
  const int n = p.count();
  force.assign(n, Vec2{});
  torque.assign(n, 0.0);
  const ContactParameters& law = s.law;
  // In the liquid mode the water is a state of each meniscus: its suction is its own, whatever the
  // boundary's (menisci keep their water when the boundary floods).
  const bool liquid = s.water_mode == WaterMode::liquid || s.water_mode == WaterMode::full;
  const bool capillarity = liquid || (s.water_mode != WaterMode::dry && s.suction > s.saturation_suction);
  for (Contact& c : contacts) {
    const int i = c.i, j = c.j;
    const contact_law::PairKinematics kin =
        contact_law::pair_kinematics(p.position[j] - p.position[i], p.velocity[j] - p.velocity[i], p.spin[i],
                                     p.spin[j], p.radius[i], p.radius[j]);
    if (!(kin.distance > 0.0)) throw std::runtime_error("two grain centres coincide");
    const double gap = kin.gap;
    const double overlap = -gap;
    const bool was_touching = c.gap < 0.0 && c.max_overlap > 0.0;
    c.normal = kin.normal;
    c.gap = gap;
    const double v_n = kin.normal_velocity;   // > 0: separating
    const double v_t = kin.sliding_velocity;  // j's contact point relative to i's

    c.spring_force = c.damping_force = c.tangential_force = 0.0;
    const bool was_sliding = c.sliding;
    c.sliding = false;
    if (overlap > 0.0) {
      if (!was_touching) ++events.contacts_made;
      c.max_overlap = std::max(c.max_overlap, overlap);
      c.spring_force = contact_law::hysteretic_spring(law, overlap, c.max_overlap);
      c.damping_force = contact_law::normal_dashpot(law, v_n);
      // The tangential element (spring and dashpot) bounded by the Coulomb limit on the mechanical
      // (spring) normal force: eq 15 on eq 17's T (contact_law::tangential_step).
      c.tangential_force = contact_law::tangential_step(law, s.friction, c.spring_force, v_t, dt,
                                                        c.tangential_displacement, c.sliding);
      if (c.sliding && !was_sliding) ++events.slips;
    } else {
      if (was_touching) ++events.contacts_lost;
      // Separated solids: no spring memory survives (the paper leaves it open; docs/theory/mechanics.md).
      c.max_overlap = 0.0;
      c.tangential_displacement = 0.0;
    }

    c.capillary_force = 0.0;
    if (!capillarity) {
      if (c.has_meniscus) ++events.menisci_ruptured;
      c.has_meniscus = false;
      c.meniscus_volume = 0.0;
      c.suction = 0.0;
    } else {
      if (overlap < 0.0) c.submerged = false;  // separated: a new contact may form a meniscus again
      if (!c.has_meniscus && overlap >= 0.0 && !c.submerged) {  // a meniscus forms when the solids touch
        c.has_meniscus = true;
        ++events.menisci_formed;
        // Liquid mode: it forms empty ("pending"); the next flow step gives it water from the
        // menisci of its two grains (GranularModel::water_flow_step), so water is conserved.
        if (liquid) c.meniscus_volume = 0.0;
      }
      const bool pending = liquid && c.has_meniscus && !(c.meniscus_volume > 0.0);
      if (c.has_meniscus && !pending) {
        capillary::PairGeometry g;
        g.r1 = p.radius[i];
        g.r2 = p.radius[j];
        g.gap = gap;
        g.contact_angle = s.contact_angle;
        g.surface_tension = s.surface_tension;
        bool ruptured = false;
        try {
          const capillary::BridgeState b =
              liquid ? capillary::toroidal_from_volume(g, c.meniscus_volume, nullptr, c.psi_hint)
                     : capillary::toroidal_from_suction(g, s.suction, nullptr, c.psi_hint);
          c.psi_hint = b.psi1;
          if (gap > capillary::lian_rupture_distance(b.volume, s.contact_angle)) {
            ruptured = true;
          } else {
            c.capillary_force = b.force;
            if (!liquid) c.meniscus_volume = b.volume;  // liquid: the volume is the state, untouched
            c.suction = b.suction;
          }
        } catch (const capillary::NoBridge&) {
          ruptured = true;  // the gap can no longer hold a bridge (at this suction or volume)
        }
        if (ruptured) {
          // Liquid mode: the water goes to the film of the two grains, half each, and from there
          // to their remaining menisci at the next flow step.
          release_meniscus(c, liquid ? s.grain_water : nullptr, liquid ? s.grain_air : nullptr);
          ++events.menisci_ruptured;
        }
      }
    }

    const contact_law::PairForce<double> f =
        contact_law::pair_force(kin.normal.x, kin.normal.y, c.mechanical_normal(), c.capillary_force,
                                c.tangential_force, p.radius[i], p.radius[j]);
    const Vec2 f_i{f.fx_i, f.fy_i};
    force[i] += f_i;
    force[j] -= f_i;
    torque[i] += f.torque_i;
    torque[j] += f.torque_j;
  }
}

void release_meniscus(Contact& c, std::vector<double>* grain_water, std::vector<double>* grain_air) {
  auto share = [&](std::vector<double>* to, double amount) {
    if (to == nullptr) return;
    const double half = 0.5 * amount;
    (*to)[c.i] += half;
    (*to)[c.j] += amount - half;
  };
  share(grain_water, c.meniscus_volume);
  share(grain_air, c.dissolved_air);
  c.dissolved_air = 0.0;
  c.has_meniscus = false;
  c.psi_hint = 0.0;
  c.meniscus_volume = 0.0;
  c.suction = 0.0;
}

}  // namespace wetgrain
