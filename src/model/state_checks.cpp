#include "wetgrain/model/state_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "wetgrain/geometry/boundary.hpp"

namespace wetgrain {

std::string first_non_finite(const GranularModel& m) {
  const Particles& p = m.particles;
  std::ostringstream out;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const char* what = !std::isfinite(p.position[k].x) || !std::isfinite(p.position[k].y) ? "position"
                       : !std::isfinite(p.velocity[k].x) || !std::isfinite(p.velocity[k].y) ? "velocity"
                       : !std::isfinite(p.angle[k])                                          ? "angle"
                       : !std::isfinite(p.spin[k])                                           ? "spin"
                       : k < m.force.size() && !(std::isfinite(m.force[k].x) && std::isfinite(m.force[k].y)) ? "force"
                       : k < m.grain_water.size() && !std::isfinite(m.grain_water[k]) ? "film water"
                       : k < m.grain_air.size() && !std::isfinite(m.grain_air[k])     ? "film air"
                                                                                       : nullptr;
    if (what) {
      out << "the " << what << " of grain " << k << " is not finite";
      return out.str();
    }
  }
  for (const Contact& c : m.contacts) {
    const double values[] = {c.gap, c.tangential_displacement, c.max_overlap, c.spring_force, c.damping_force,
                             c.capillary_force, c.tangential_force, c.meniscus_volume, c.suction, c.dissolved_air};
    const char* names[] = {"gap", "tangential displacement", "max overlap", "spring force", "damping force",
                           "capillary force", "tangential force", "meniscus water", "meniscus suction", "dissolved air"};
    for (std::size_t v = 0; v < sizeof values / sizeof values[0]; ++v) {
      if (!std::isfinite(values[v])) {
        out << "the " << names[v] << " of contact " << c.i << "-" << c.j << " (grains " << c.i << " and " << c.j
            << ") is not finite";
        return out.str();
      }
    }
  }
  if (!std::isfinite(m.total_water())) return "the water content (menisci, films and pores) is not finite";
  if (!std::isfinite(m.total_air())) return "the air content (pore gas and dissolved air) is not finite";
  return "";
}

double kinetic_energy(const Particles& p) {
  double e = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    e += 0.5 * p.mass[k] * norm2(p.velocity[k]) + 0.5 * p.inertia[k] * p.spin[k] * p.spin[k];
  }
  return e;
}

namespace {

double elastic_bound(const GranularModel& m) {
  const ContactParameters& law = m.settings.law;
  double e = 0.0;
  for (const Contact& c : m.contacts) {
    if (!c.touching()) continue;
    e += c.spring_force * c.spring_force / (2.0 * law.normal_stiffness) +
         c.tangential_force * c.tangential_force / (2.0 * law.tangential_stiffness);
  }
  return e;
}

double meniscus_potential(const GranularModel& m) {
  const double k = m.settings.law.normal_stiffness;
  double e = 0.0;
  for (const Contact& c : m.contacts) {
    if (!c.has_meniscus || !(c.capillary_force > 0.0)) continue;
    e += c.capillary_force * (std::max(c.gap, 0.0) + c.capillary_force / k);
  }
  return e;
}

}  // namespace

std::vector<Vec2> EnergyAudit::tractions(const GranularModel& m) const {
  std::vector<Vec2> f(m.particles.size(), Vec2{});
  if (m.apply_boundary_stress && m.stress.p != 0.0) {
    add_boundary_tractions(m.boundary, m.particles.position, m.stress.sigma_horizontal(), m.stress.sigma_vertical(),
                           m.thickness, f);
  }
  return f;
}

EnergyAudit::EnergyAudit(const GranularModel& m) {
  initial_ = kinetic_energy(m.particles) + elastic_bound(m);
  last_position_ = m.particles.position;
  last_traction_ = tractions(m);
  const long long n = static_cast<long long>(m.particles.size());
  for (const Contact& c : m.contacts) {
    if (c.has_meniscus) last_gap_.push_back({c.i * n + c.j, c.gap, c.capillary_force});
  }
  kinetic_ = kinetic_energy(m.particles);
  potential_ = meniscus_potential(m);
  available_ = initial_ + potential_;
}

void EnergyAudit::update(const GranularModel& m) {
  const std::vector<Vec2> now = tractions(m);
  const std::size_t n = std::min(now.size(), last_position_.size());
  for (std::size_t k = 0; k < n; ++k) {
    boundary_work_ += dot(0.5 * (now[k] + last_traction_[k]), m.particles.position[k] - last_position_[k]);
  }
  // Capillary work where a meniscus that was there at the last audit has pulled its grains closer.
  const long long count = static_cast<long long>(m.particles.size());
  std::vector<Meniscus> gaps;
  for (const Contact& c : m.contacts) {
    if (!c.has_meniscus) continue;
    const long long key = c.i * count + c.j;
    gaps.push_back({key, c.gap, c.capillary_force});
    const auto before = std::lower_bound(last_gap_.begin(), last_gap_.end(), key,
                                         [](const Meniscus& a, long long k) { return a.key < k; });
    if (before != last_gap_.end() && before->key == key) {
      // Signed, trapezoidal in the force: an oscillation's approach and separation cancel.
      capillary_work_ += 0.5 * (c.capillary_force + before->force) * (before->gap - c.gap);
    }
  }
  std::sort(gaps.begin(), gaps.end(), [](const Meniscus& a, const Meniscus& b) { return a.key < b.key; });
  last_gap_ = std::move(gaps);
  last_position_ = m.particles.position;
  last_traction_ = now;
  kinetic_ = kinetic_energy(m.particles);
  potential_ = meniscus_potential(m);
  available_ = initial_ + std::max(boundary_work_, 0.0) + std::max(capillary_work_, 0.0) + potential_;
}

EnergyAudit::Saved EnergyAudit::save() const {
  Saved s;
  s.initial = initial_;
  s.boundary_work = boundary_work_;
  s.capillary_work = capillary_work_;
  s.last_position = last_position_;
  s.last_traction = last_traction_;
  for (const Meniscus& m : last_gap_) {
    s.keys.push_back(m.key);
    s.gaps.push_back(m.gap);
    s.forces.push_back(m.force);
  }
  return s;
}

void EnergyAudit::restore(const Saved& s) {
  initial_ = s.initial;
  boundary_work_ = s.boundary_work;
  capillary_work_ = s.capillary_work;
  last_position_ = s.last_position;
  last_traction_ = s.last_traction;
  last_gap_.clear();
  for (std::size_t k = 0; k < s.keys.size(); ++k) last_gap_.push_back({s.keys[k], s.gaps[k], s.forces[k]});
}

}  // namespace wetgrain
