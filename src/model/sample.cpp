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
#include "wetgrain/io/bounded_read.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/physics/units.hpp"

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

namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string word;
  while (in >> word) out.push_back(word);
  return out;
}

// A non-negative integer written as digits only ("3", not "3.0", "+3" or "3e0").
bool parse_index(const std::string& text, long& value) {
  if (text.empty() || text.size() > 12) return false;
  for (char ch : text) {
    if (ch < '0' || ch > '9') return false;
  }
  value = std::strtol(text.c_str(), nullptr, 10);
  return true;
}

std::string line_of(const std::string& name, int line) { return name + ":" + std::to_string(line); }

}  // namespace

SampleFile parse_sample(const std::string& text, const std::string& name, double density) {
  SampleFile s;
  if (const std::size_t at = io::find_control_character(text); at != std::string::npos) {
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    throw std::runtime_error(line_of(name, line) + ": " + io::describe_byte(static_cast<unsigned char>(text[at])) +
                             "; expected plain text");
  }
  std::istringstream in(text);
  std::string line;
  int number = 0;
  enum { magic, grains_count, grains, contacts_count, contacts, done } stage = magic;
  long expected = 0, seen = 0;
  std::vector<int> grain_line, contact_line;
  static const char* const grain_columns[] = {"id", "x", "y", "radius", "angle", "vx", "vy", "spin"};
  static const char* const contact_columns[] = {"i", "j", "tangential_displacement", "max_overlap", "has_meniscus"};
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line[line.find_first_not_of(" \t")] == '#') {
      if (stage == magic && line[0] == '#') s.header.push_back(line.size() > 2 ? line.substr(2) : "");
      continue;
    }
    const std::vector<std::string> fields = split_fields(line);
    switch (stage) {
      case magic:
        if (fields.size() != 2 || fields[0] != "wetgrain-sample" || fields[1] != "1") {
          malformed(name, number, "'wetgrain-sample 1' (is this a sample file?)");
        }
        stage = grains_count;
        break;
      case grains_count:
        if (fields.size() != 2 || fields[0] != "grains" || !parse_index(fields[1], expected) || expected < 2) {
          malformed(name, number, "'grains N' with an integer N >= 2 (a boundary needs at least two grains)");
        }
        stage = grains;
        seen = 0;
        break;
      case grains: {
        const std::string what = "grain " + std::to_string(seen) + ": 'id x y radius angle vx vy spin'";
        if (fields.size() != 8) {
          malformed(name, number, what + " (8 columns), found " + std::to_string(fields.size()));
        }
        long id = -1;
        if (!parse_index(fields[0], id) || id != seen) {
          malformed(name, number, what + " with id the integer " + std::to_string(seen) + ", found '" + fields[0] + "'");
        }
        double v[8];
        for (int k = 1; k < 8; ++k) {
          if (!units::parse_decimal(fields[k], v[k])) {
            malformed(name, number, what + ": " + grain_columns[k] + " a finite decimal number, found '" + fields[k] + "'");
          }
        }
        const double r = v[3];
        if (!(r >= min_sample_radius && r <= max_sample_radius)) {
          malformed(name, number, "grain " + std::to_string(seen) + ": a positive radius in [1e-9, 0.1] m, found " + fields[3]);
        }
        const int k = s.particles.add({v[1], v[2]}, r, density);
        s.particles.angle[k] = v[4];
        s.particles.velocity[k] = {v[5], v[6]};
        s.particles.spin[k] = v[7];
        grain_line.push_back(number);
        if (++seen == expected) stage = contacts_count;
        break;
      }
      case contacts_count:
        if (fields.size() != 2 || fields[0] != "contacts" || !parse_index(fields[1], expected)) {
          malformed(name, number, "'contacts M' with an integer M >= 0");
        }
        stage = expected ? contacts : done;
        seen = 0;
        break;
      case contacts: {
        const std::string what = "'i j tangential_displacement max_overlap has_meniscus'";
        if (fields.size() != 5) malformed(name, number, what + " (5 columns), found " + std::to_string(fields.size()));
        long i = -1, j = -1, meniscus = -1;
        if (!parse_index(fields[0], i) || !parse_index(fields[1], j) || !(i < j) || j >= s.particles.count()) {
          malformed(name, number, what + " with integers 0 <= i < j < " + std::to_string(s.particles.count()) +
                                      ", found '" + fields[0] + " " + fields[1] + "'");
        }
        Contact c;
        c.i = static_cast<int>(i);
        c.j = static_cast<int>(j);
        for (int k = 2; k < 4; ++k) {
          double value = 0.0;
          if (!units::parse_decimal(fields[k], value)) {
            malformed(name, number, std::string(contact_columns[k]) + " a finite decimal number, found '" + fields[k] + "'");
          }
          (k == 2 ? c.tangential_displacement : c.max_overlap) = value;
        }
        if (!parse_index(fields[4], meniscus) || meniscus > 1) {
          malformed(name, number, "has_meniscus 0 or 1, found '" + fields[4] + "'");
        }
        c.has_meniscus = meniscus == 1;
        if (!s.contacts.empty() && std::make_pair(s.contacts.back().i, s.contacts.back().j) >= std::make_pair(c.i, c.j)) {
          malformed(name, number, "contacts sorted by (i, j) without repeats");
        }
        s.contacts.push_back(c);
        contact_line.push_back(number);
        if (++seen == expected) stage = done;
        break;
      }
      case done:
        malformed(name, number, "the end of the file");
    }
  }
  if (stage != done) malformed(name, number, "more records (the file is truncated)");

  // The grains as a state: no two may coincide or overlap by as much as the smaller radius (the
  // contact law and the bridge geometry hold only for overlaps well below it). A sweep along x
  // over the grains sorted by x finds every pair within reach in O(N log N).
  const Particles& p = s.particles;
  double largest = 0.0;
  for (double r : p.radius) largest = std::max(largest, r);
  std::vector<int> order(p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&p](int a, int b) {
    return p.position[a].x < p.position[b].x || (p.position[a].x == p.position[b].x && a < b);
  });
  for (std::size_t a = 0; a < order.size(); ++a) {
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const int i = std::min(order[a], order[b]), j = std::max(order[a], order[b]);
      if (p.position[order[b]].x - p.position[order[a]].x > 2.0 * largest) break;
      const double d = norm(p.position[j] - p.position[i]);
      const double smaller = std::min(p.radius[i], p.radius[j]);
      const double overlap = p.radius[i] + p.radius[j] - d;
      if (!(overlap < smaller)) {
        std::ostringstream msg;
        msg.precision(6);
        msg << line_of(name, grain_line[j]) << ": grains " << i << " (line " << grain_line[i] << ") and " << j
            << (d == 0.0 ? " coincide (the same centre)" : " overlap by " + io::format_round_trip(overlap) + " m")
            << "; expected an overlap below the smaller radius " << io::format_round_trip(smaller) << " m";
        throw std::runtime_error(msg.str());
      }
    }
  }
  // Contact rows: a spring history (max_overlap > 0 or a tangential displacement) only where the
  // solids touch (within one step's motion: the file is written after the positions' last update),
  // a meniscus only within reach (a gap below the smaller radius), and admissible values.
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    const Contact& c = s.contacts[k];
    const double smaller = std::min(p.radius[c.i], p.radius[c.j]);
    const double gap = norm(p.position[c.j] - p.position[c.i]) - p.radius[c.i] - p.radius[c.j];
    const std::string where = line_of(name, contact_line[k]) + ": contact " + std::to_string(c.i) + "-" + std::to_string(c.j) + ": ";
    if (!(c.max_overlap >= 0.0 && c.max_overlap < smaller)) {
      throw std::runtime_error(where + "max_overlap = " + io::format_round_trip(c.max_overlap) +
                               " m; expected a value in [0, smaller radius " + io::format_round_trip(smaller) + " m)");
    }
    if (!(std::fabs(c.tangential_displacement) < smaller)) {
      throw std::runtime_error(where + "tangential_displacement = " + io::format_round_trip(c.tangential_displacement) +
                               " m; expected a magnitude below the smaller radius " + io::format_round_trip(smaller) + " m");
    }
    const bool history = c.max_overlap > 0.0 || c.tangential_displacement != 0.0;
    if ((history || !c.has_meniscus) && gap > 1e-3 * smaller) {
      throw std::runtime_error(where + "the grains do not touch (gap " + io::format_round_trip(gap) + " m)" +
                               (history ? " but the row carries a spring history" : " and the row has no meniscus") +
                               "; expected touching grains (gap <= 1e-3 of the smaller radius)");
    }
    if (c.has_meniscus && !(gap < smaller)) {
      throw std::runtime_error(where + "a meniscus across a gap of " + io::format_round_trip(gap) +
                               " m; expected a gap below the smaller radius " + io::format_round_trip(smaller) + " m");
    }
  }
  return s;
}

SampleFile read_sample(const std::string& path, double density) {
  return parse_sample(io::read_bounded_file(path, max_sample_bytes, "sample file"), path, density);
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
