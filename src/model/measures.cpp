#include "wetgrain/model/measures.hpp"

#include <algorithm>
#include <cmath>

namespace wetgrain {

std::vector<std::pair<int, int>> bond_pairs(const std::vector<Contact>& contacts) {
  std::vector<std::pair<int, int>> bonds;
  for (const Contact& c : contacts) {
    if (c.touching() || c.has_meniscus) bonds.emplace_back(c.i, c.j);
  }
  return bonds;
}

std::vector<std::pair<int, int>> overlapping_pairs(const Particles& p, const std::vector<Contact>& contacts) {
  std::vector<std::pair<int, int>> pairs;
  for (const Contact& c : contacts) {
    if (norm(p.position[c.j] - p.position[c.i]) < p.radius[c.i] + p.radius[c.j]) pairs.emplace_back(c.i, c.j);
  }
  return pairs;
}

SampleMeasures measure_sample(const Particles& p, const std::vector<Contact>& contacts,
                              const Boundary& boundary, double thickness, double drawn_fraction) {
  SampleMeasures m;
  m.boundary = measure_boundary(boundary, p.position, p.radius, overlapping_pairs(p, contacts));
  for (std::size_t k = 0; k < p.size(); ++k) {
    m.kinetic_energy += 0.5 * p.mass[k] * norm2(p.velocity[k]) + 0.5 * p.inertia[k] * p.spin[k] * p.spin[k];
  }
  double sxx = 0.0, syy = 0.0, sxy = 0.0, force_sum = 0.0;
  int negative = 0;
  for (const Contact& c : contacts) {
    if (c.has_meniscus) {
      ++m.menisci;
      m.water_volume += c.meniscus_volume;
    }
    if (c.touching()) {
      ++m.solid_contacts;
      force_sum += std::fabs(c.total_normal());
      if (c.total_normal() < 0.0) ++negative;
    }
    // Force of i on j: repulsive normal along +n, tangential: -T t (T acts on i along +t).
    const Vec2 t = perp(c.normal);
    const Vec2 f = c.total_normal() * c.normal - c.tangential_force * t;
    const Vec2 l = p.position[c.j] - p.position[c.i];
    sxx += f.x * l.x;
    syy += f.y * l.y;
    sxy += 0.5 * (f.x * l.y + f.y * l.x);
  }
  double largest = 0.0;
  for (const Contact& c : contacts) {
    if (c.touching()) largest = std::max(largest, std::hypot(c.total_normal(), c.tangential_force));
  }
  int drawn = 0, drawn_negative = 0;
  for (const Contact& c : contacts) {
    if (c.touching() && std::hypot(c.total_normal(), c.tangential_force) > drawn_fraction * largest) {
      ++drawn;
      if (c.total_normal() < 0.0) ++drawn_negative;
    }
  }
  m.negative_drawn_fraction = drawn ? static_cast<double>(drawn_negative) / drawn : 0.0;
  m.coordination = p.size() ? 2.0 * m.solid_contacts / static_cast<double>(p.size()) : 0.0;
  m.negative_normal_fraction = m.solid_contacts ? static_cast<double>(negative) / m.solid_contacts : 0.0;
  m.mean_contact_force = m.solid_contacts ? force_sum / m.solid_contacts : 0.0;
  const double volume = m.boundary.area * thickness;
  if (volume > 0.0) {
    m.love_weber_xx = sxx / volume;
    m.love_weber_yy = syy / volume;
    m.love_weber_xy = sxy / volume;
    m.love_weber_p = 0.5 * (m.love_weber_xx + m.love_weber_yy);
  }
  return m;
}

}  // namespace wetgrain
