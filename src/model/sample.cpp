#include "wetgrain/model/sample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/io/csv_writer.hpp"

namespace wetgrain {

namespace {


[[noreturn]] void malformed(const std::string& name, int line, const std::string& expected) {
  throw std::runtime_error(name + ":" + std::to_string(line) + ": expected " + expected);
}

}  // namespace

std::string format_sample(const SampleFile& s) {
  std::ostringstream out;
  for (const std::string& h : s.header) out << "# " << h << "\n";
  out << "wetgrain-sample 1\n";
  const Particles& p = s.particles;
  out << "grains " << p.size() << "\n";
  out << "# id x y radius angle vx vy spin   [m, m, m, rad, m/s, m/s, rad/s]\n";
  for (std::size_t k = 0; k < p.size(); ++k) {
    out << k << ' ' << io::format_round_trip(p.position[k].x) << ' ' << io::format_round_trip(p.position[k].y) << ' ' << io::format_round_trip(p.radius[k])
        << ' ' << io::format_round_trip(p.angle[k]) << ' ' << io::format_round_trip(p.velocity[k].x) << ' ' << io::format_round_trip(p.velocity[k].y) << ' '
        << io::format_round_trip(p.spin[k]) << "\n";
  }
  std::vector<const Contact*> kept;
  for (const Contact& c : s.contacts) {
    if (c.max_overlap > 0.0 || c.has_meniscus || c.tangential_displacement != 0.0) kept.push_back(&c);
  }
  out << "contacts " << kept.size() << "\n";
  out << "# i j tangential_displacement max_overlap has_meniscus   [m, m, 0/1]\n";
  for (const Contact* c : kept) {
    out << c->i << ' ' << c->j << ' ' << io::format_round_trip(c->tangential_displacement) << ' ' << io::format_round_trip(c->max_overlap)
        << ' ' << (c->has_meniscus ? 1 : 0) << "\n";
  }
  return out.str();
}

SampleFile parse_sample(const std::string& text, const std::string& name, double density) {
  SampleFile s;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  enum { magic, grains_count, grains, contacts_count, contacts, done } stage = magic;
  long expected = 0, seen = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (stage == magic) s.header.push_back(line.size() > 2 ? line.substr(2) : "");
      continue;
    }
    std::istringstream fields(line);
    std::string word;
    switch (stage) {
      case magic: {
        int version = 0;
        if (!(fields >> word >> version) || word != "wetgrain-sample" || version != 1) {
          malformed(name, number, "'wetgrain-sample 1' (is this a sample file?)");
        }
        stage = grains_count;
        break;
      }
      case grains_count:
        if (!(fields >> word >> expected) || word != "grains" || expected < 1) malformed(name, number, "'grains N' with N >= 1");
        stage = grains;
        seen = 0;
        break;
      case grains: {
        long id = 0;
        double x, y, r, angle, vx, vy, spin;
        if (!(fields >> id >> x >> y >> r >> angle >> vx >> vy >> spin) || id != seen) {
          malformed(name, number, "grain " + std::to_string(seen) + ": 'id x y radius angle vx vy spin'");
        }
        if (!(r > 0.0) || !std::isfinite(x) || !std::isfinite(y)) malformed(name, number, "a positive radius and a finite centre");
        const int k = s.particles.add({x, y}, r, density);
        s.particles.angle[k] = angle;
        s.particles.velocity[k] = {vx, vy};
        s.particles.spin[k] = spin;
        if (++seen == expected) stage = contacts_count;
        break;
      }
      case contacts_count:
        if (!(fields >> word >> expected) || word != "contacts" || expected < 0) malformed(name, number, "'contacts M'");
        stage = expected ? contacts : done;
        seen = 0;
        break;
      case contacts: {
        Contact c;
        int meniscus = 0;
        if (!(fields >> c.i >> c.j >> c.tangential_displacement >> c.max_overlap >> meniscus) ||
            c.i < 0 || c.j <= c.i || c.j >= s.particles.count() || (meniscus != 0 && meniscus != 1)) {
          malformed(name, number, "'i j tangential_displacement max_overlap has_meniscus' with 0 <= i < j < grains");
        }
        c.has_meniscus = meniscus == 1;
        if (!s.contacts.empty() && std::make_pair(s.contacts.back().i, s.contacts.back().j) >= std::make_pair(c.i, c.j)) {
          malformed(name, number, "contacts sorted by (i, j) without repeats");
        }
        s.contacts.push_back(c);
        if (++seen == expected) stage = done;
        break;
      }
      case done:
        malformed(name, number, "the end of the file");
    }
  }
  if (stage != done) malformed(name, number, "more records (the file is truncated)");
  return s;
}

SampleFile read_sample(const std::string& path, double density) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open sample file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_sample(text.str(), path, density);
}

SampleFile generate_sample(const GeneratorSettings& g, const ContactParameters& law,
                           const std::function<void(double, const char*, double)>& progress) {
  if (g.grains < 3) throw std::invalid_argument("generate_sample: at least 3 grains");
  std::mt19937_64 rng(g.seed);
  // Equal numbers of each diameter, in random order.
  std::vector<double> radii;
  for (int k = 0; k < g.grains; ++k) radii.push_back(0.5 * g.diameters[k % g.diameters.size()]);
  std::shuffle(radii.begin(), radii.end(), rng);
  double solid = 0.0;
  for (double r : radii) solid += constants::pi * r * r;
  const double circle = std::sqrt(solid / g.placement_fraction / constants::pi);
  GranularModel m;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double r : radii) {
    // Random sequential addition: uniform in the circle, rejected on overlap.
    for (int attempt = 0;; ++attempt) {
      if (attempt > 200000) throw std::runtime_error("generate_sample: cannot place grains loosely; lower placement_fraction");
      const Vec2 c{unit(rng) * (circle - r), unit(rng) * (circle - r)};
      if (norm(c) > circle - r) continue;
      bool free = true;
      for (std::size_t k = 0; k < m.particles.size() && free; ++k) {
        free = norm(c - m.particles.position[k]) > r + m.particles.radius[k] + 0.02 * r;
      }
      if (free) {
        m.particles.add(c, r, law.density);
        break;
      }
    }
  }
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.suction = g.suction;
  m.settings.friction = law.friction;
  m.thickness = m.particles.mean_diameter();
  m.update_neighbours(true);
  const double dt = g.time_step > 0.0 ? g.time_step
                                      : 0.5 * critical_time_step(m.particles, m.contacts, law, 6);
  ExplicitScheme scheme(m, dt);
  double t = 0.0;
  // Phase 1: gather under a central field, without global damping (it would make the grains crawl
  // at F / eta_GL).
  // Preparation is not physics: the dashpots are cut tenfold while gathering (they, not the springs,
  // limit the explicit step: see critical_time_step), then restored for the compaction.
  ContactParameters gathering_law = law;
  gathering_law.global_damping = 0.0;
  gathering_law.normal_damping *= 0.1;
  gathering_law.tangential_damping *= 0.1;
  gathering_law.global_rotational_damping *= 0.1;
  ExplicitScheme gathering(m, 0.5 * critical_time_step(m.particles, m.contacts, gathering_law, 6));
  m.settings.law = gathering_law;
  m.apply_boundary_stress = false;
  m.external_force.assign(m.particles.size(), Vec2{});
  long step = 0;
  // Gather at least gathering_time, and on until every grain belongs to the one bonded cluster
  // (at most ten times as long): a grain left outside would be a rattler outside the sample.
  std::size_t gathered = 0;
  for (; t < 10.0 * g.gathering_time; t += gathering.time_step(), ++step) {
    if (step % 500 == 0) {
      gathered = outer_boundary(m.particles.position, bond_pairs(m.contacts)).component.size();
      if (t >= g.gathering_time && gathered == m.particles.size()) break;
    }
    for (std::size_t k = 0; k < m.particles.size(); ++k) {
      const Vec2 x = m.particles.position[k];
      const double d = norm(x);
      m.external_force[k] = d > 0.0 ? (-m.particles.mass[k] * g.gathering_acceleration / d) * x : Vec2{};
    }
    gathering.step(t);
    if (progress && step % 2000 == 0) progress(t, "gathering", static_cast<double>(gathered));
  }
  // Phase 2: isotropic compaction at (p, s) under boundary tractions, with the material's damping.
  m.external_force.clear();
  m.settings.law = law;
  m.apply_boundary_stress = true;
  m.stress.p = g.p;
  m.update_boundary();
  const double t_gathered = t;
  for (; t < t_gathered + g.max_settle_time; t += dt, ++step) {
    scheme.step(t);
    if (step % 500 == 0) {
      const SampleMeasures s = m.measure();
      if (progress && step % 2000 == 0) progress(t, "compaction", s.kinetic_energy);
      if (t - t_gathered > 2e-5 && s.kinetic_energy < g.kinetic_energy_threshold &&
          m.unbalanced_force_ratio() < g.unbalanced_threshold) {
        break;
      }
    }
  }
  SampleFile out;
  out.particles = m.particles;
  for (auto& v : out.particles.velocity) v = {};  // the state is an equilibrium: rest
  for (auto& w : out.particles.spin) w = 0.0;
  out.contacts = m.contacts;
  const SampleMeasures s = m.measure();
  std::ostringstream h;
  h << "point A: " << g.grains << " grains (" << outer_boundary(m.particles.position, bond_pairs(m.contacts)).component.size()
    << " in the bonded cluster), seed " << g.seed << ", material " << law.name << ", p = " << g.p
    << " Pa, s = " << g.suction << " Pa; equilibrated at t = " << t << " s (dt = " << dt << " s), kinetic energy "
    << s.kinetic_energy << " J, unbalanced force ratio " << m.unbalanced_force_ratio() << ", porosity " << s.boundary.porosity;
  out.header.push_back("wetgrain sample (MODEL.md section 2)");
  out.header.push_back(h.str());
  return out;
}

}  // namespace wetgrain
