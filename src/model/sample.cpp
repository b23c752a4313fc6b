#include "wetgrain/model/sample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/model/deposition.hpp"
#include "wetgrain/model/state_checks.hpp"
#include "wetgrain/physics/constants.hpp"
#include "wetgrain/io/bounded_read.hpp"
#include "wetgrain/physics/units.hpp"
#include "wetgrain/quasistatic/quasistatic_solver.hpp"

namespace wetgrain {

namespace {


[[noreturn]] void malformed(const std::string& name, int line, const std::string& expected) {
  throw std::runtime_error(name + ":" + std::to_string(line) + ": expected " + expected);
}

double p_diameter(const Particles& p, const Contact& c) { return p.radius[c.i] + p.radius[c.j]; }

// The grains that are neither in the largest bonded cluster nor inside its outer face (a rattler
// inside is enclosed); all of them when there is no cluster yet.
std::vector<int> grains_outside(const GranularModel& m) {
  const Boundary b = outer_boundary(m.particles.position, bond_pairs(m.contacts));
  std::vector<int> out;
  std::vector<char> in(m.particles.size(), 0);
  for (int g : b.component) in[g] = 1;
  for (std::size_t g = 0; g < m.particles.size(); ++g) {
    if (!in[g] && !walk_contains(b, m.particles.position, m.particles.position[g])) out.push_back(static_cast<int>(g));
  }
  return out;
}

// The convex hull of the points, counter-clockwise (Andrew's monotone chain), collinear points left out.
std::vector<int> convex_hull(const std::vector<Vec2>& x) {
  std::vector<int> order(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return x[a].x < x[b].x || (x[a].x == x[b].x && x[a].y < x[b].y); });
  std::vector<int> hull(2 * order.size());
  std::size_t k = 0;
  auto turn = [&](int o, int a, int b) { return cross(x[a] - x[o], x[b] - x[o]); };
  for (int i : order) {  // lower hull
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], i) <= 0.0) --k;
    hull[k++] = i;
  }
  for (std::size_t j = order.size() - 1, lower = k + 1; j-- > 0;) {  // upper hull
    const int i = order[j];
    while (k >= lower && turn(hull[k - 2], hull[k - 1], i) <= 0.0) --k;
    hull[k++] = i;
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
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

PointAReport describe_point_a(const GranularModel& m) {
  PointAReport r;
  const SampleMeasures s = m.measure();
  r.porosity = s.boundary.porosity;
  r.coordination = s.coordination;
  r.diameter = std::sqrt(4.0 * s.boundary.area / constants::pi);
  r.grains = static_cast<int>(m.particles.size());
  r.cluster = static_cast<int>(m.boundary.component.size());
  for (const Contact& c : m.contacts) {
    if (!c.touching()) continue;
    ++r.solid_contacts;
    if (-c.gap >= 0.99 * c.max_overlap) ++r.virgin_contacts;
    r.largest_overlap = std::max(r.largest_overlap, c.max_overlap / (p_diameter(m.particles, c)));
  }
  // Pore sizes: equivalent diameters of the closed faces of the bond graph, net of the grains
  // (menisci not subtracted: their cross-sections are ~1 % of a pore's area at 90 kPa).
  const PoreNetwork net = build_pore_network(m.particles.position, m.particles.radius, bond_pairs(m.contacts), {});
  std::vector<double> sizes;
  for (const Pore& pore : net.pores) {
    if (!pore.open) sizes.push_back(pore.equivalent_diameter);
  }
  std::sort(sizes.begin(), sizes.end());
  r.closed_pores = static_cast<int>(sizes.size());
  if (!sizes.empty()) {
    r.pore_median = sizes[sizes.size() / 2];
    r.pore_p90 = sizes[(9 * sizes.size()) / 10];
    r.pore_largest = sizes.back();
  }
  return r;
}

std::string format_point_a_report(const PointAReport& r) {
  std::ostringstream h;
  h.precision(4);
  h << "at A: porosity " << r.porosity << ", coordination " << r.coordination << ", " << r.virgin_contacts << " of "
    << r.solid_contacts << " solid contacts on the virgin branch (overlap within 1 % of its largest: "
    << (r.solid_contacts ? 100.0 * r.virgin_contacts / r.solid_contacts : 0.0) << " %), largest overlap "
    << 100.0 * r.largest_overlap << " % of the pair's mean diameter, sample diameter " << r.diameter * 1e3
    << " mm (the paper's: 0.93 mm), " << r.closed_pores << " closed pores of equivalent diameter median "
    << r.pore_median * 1e3 << " mm, 90th percentile " << r.pore_p90 * 1e3 << " mm, largest " << r.pore_largest * 1e3
    << " mm (the paper's Fig 12: 0.025-0.12 mm)";
  return h.str();
}

namespace {

// The membrane's load at stress p, added into `force`: the tractions on the convex hull of all the
// centres, and a pull towards the centre on each grain outside the cluster (at first every grain:
// a weak gathering, a quarter of a boundary grain's load) so that it joins the cluster; once the
// stress is at p (`ramping` false), where the global damping would make that a crawl (stiff grains:
// 4 um per ms), by what moves it at straggler_speed against that damping.
void add_membrane_load(const GranularModel& m, double p, bool ramping, const GeneratorSettings& g,
                       const ContactParameters& law, const std::vector<int>& stragglers, std::vector<Vec2>& force) {
  Boundary hull;
  hull.walk = convex_hull(m.particles.position);
  add_boundary_tractions(hull, m.particles.position, p, p, m.thickness, force);
  Vec2 centre;
  for (const Vec2& x : m.particles.position) centre += x;
  centre *= 1.0 / static_cast<double>(m.particles.size());
  const double quarter_load = 0.25 * p * m.thickness * m.particles.mean_diameter();
  const double pull = ramping ? quarter_load : std::max(quarter_load, law.global_damping * g.straggler_speed);
  for (int k : stragglers) {
    const Vec2 in = centre - m.particles.position[static_cast<std::size_t>(k)];
    const double d = norm(in);
    if (d > 0.0) force[static_cast<std::size_t>(k)] += (pull / d) * in;
  }
}

// The generator's creep test: the porosity has changed by less than porosity_rate x the time since
// the last row at least creep_window before t (rows (t, porosity), oldest first).
bool creep_below_rate(const std::vector<std::pair<double, double>>& rows, double t, const GeneratorSettings& g) {
  std::size_t k = rows.size();
  while (k > 0 && rows[k - 1].first > t - g.creep_window) --k;
  return k > 0 && std::fabs(rows.back().second - rows[k - 1].second) < g.porosity_rate * (t - rows[k - 1].first);
}

// Where a preparation of point A ended, and how, for the sample header: `how` goes before the
// "at rest at t = ..." part, `stepping` in the brackets after it.
struct Preparation {
  bool at_rest = false;
  double t = 0.0, t_membrane_released = 0.0;
  std::string how, stepping;
};

// Follows the model with the quasi-static integrator under `controls` from t, in chunks of
// rest_chunk x the creep window, until at rest: the kinetic energy (of du / h) and the unbalanced force (the
// drag) below the thresholds and the porosity creep test met over the last window, at least one
// window after t and not before `not_before`. Returns the time reached, and whether at rest.
std::pair<double, bool> quasistatic_rest(quasistatic::QuasiStaticSolver& solver, GranularModel& m,
                                         const GeneratorSettings& g, double t,
                                         const std::function<Controls(double)>& controls, double not_before,
                                         const std::function<void(double, const char*, double)>& progress,
                                         const char* phase) {
  const double start = t, chunk = g.rest_chunk * g.creep_window;
  std::vector<std::pair<double, double>> rows{{t, m.measure().boundary.porosity}};
  while (t < start + g.max_quasistatic_time) {
    const quasistatic::AdvanceResult r = solver.advance(t + chunk, controls);
    if (r.status != quasistatic::AdvanceResult::Status::reached) {
      throw std::runtime_error("generate_sample: the quasi-static preparation lost equilibrium at t = " +
                               std::to_string(r.t) + " s (" + r.reason + "); try --integrator explicit");
    }
    t = r.t;
    const SampleMeasures s = m.measure();
    rows.emplace_back(t, s.boundary.porosity);
    if (progress) progress(t, phase, s.kinetic_energy);
    if (t < not_before || t - start < g.creep_window) continue;
    if (s.kinetic_energy >= g.kinetic_energy_threshold || m.unbalanced_force_ratio() >= g.unbalanced_threshold) continue;
    if (creep_below_rate(rows, t, g)) return {t, true};
  }
  return {t, false};
}

// The membrane protocol with the quasi-static integrator with drag (overdamped increments, no
// inertia): the tractions rise to preload_fraction x p on the convex hull of the centres, the
// grains outside the cluster drawn in, until one bonded cluster; then on its outer face, to rest;
// then the tractions rise to p over ramp_time, and the sample goes to rest again. With no inertia
// no grain arrives at a contact faster than the load drives it, so no contact is loaded beyond
// what (p, s) holds: the explicit preparation's impacts overload the stiff contacts (their
// largest overlap a median 1.18 times the final one).
Preparation prepare_quasistatically(GranularModel& m, const GeneratorSettings& g, const ContactParameters& law,
                                    const std::function<void(double, const char*, double)>& progress) {
  Preparation out;
  quasistatic::QuasiStaticStats counts;  // of every solver of the preparation
  const double p0 = g.preload_fraction * g.p;
  double ramp_start = 1e300;  // of the final rise to p: set when the preload is at rest
  const auto controls = [&](double time) {
    Controls c;
    c.p = time <= ramp_start ? p0 * std::min(1.0, time / g.ramp_time)
                             : p0 + (g.p - p0) * std::min(1.0, (time - ramp_start) / g.ramp_time);
    c.suction = g.suction;
    c.friction = law.friction;
    return c;
  };
  // The membrane: loads computed from the committed positions at each increment's start.
  std::vector<int> stragglers = grains_outside(m);
  quasistatic::QuasiStaticOptions membrane;
  membrane.drag = true;
  // With drag every increment is well posed (D du / h), and a creeping mechanism is what the
  // preparation follows: Hill's test of the static tangent does not apply.
  membrane.definiteness_max_unknowns = 0;
  membrane.max_displacement = g.path_tolerance * m.skin;
  membrane.ordering = g.ordering;
  membrane.linear_solver = g.linear_solver;
  membrane.force_scale = g.p * m.thickness * m.particles.mean_diameter();  // the traction on one mean segment at p
  membrane.external_load = [&](double time, std::vector<Vec2>& force) {
    add_membrane_load(m, controls(time).p, time < g.ramp_time, g, law, stragglers, force);
  };
  m.apply_boundary_stress = false;
  m.external_force.clear();
  double t = 0.0;
  {
    quasistatic::QuasiStaticSolver solver(m, membrane, t);
    const double chunk = 0.02 * g.creep_window;
    // A dense placement (--dilation 1: the deposited grains touch) is one bonded cluster once its
    // menisci have formed, in the first chunk: it needs no membrane, and its outer face carries the
    // tractions from then on (the membrane on the convex hull would load the hull's grains alone).
    for (bool first = true;; first = false) {
      if (t > g.ramp_time + g.max_compaction_time) {
        throw std::runtime_error("generate_sample: the grains did not form one bonded cluster within " +
                                 std::to_string(g.max_compaction_time) + " s at p; raise max_compaction_time");
      }
      const quasistatic::AdvanceResult r = solver.advance(t + chunk, controls);
      if (r.status != quasistatic::AdvanceResult::Status::reached) {
        throw std::runtime_error("generate_sample: the quasi-static membrane lost equilibrium at t = " +
                                 std::to_string(r.t) + " s (" + r.reason + "); try --integrator explicit");
      }
      t = r.t;
      stragglers = grains_outside(m);
      if (progress) progress(t, "membrane", kinetic_energy(m.particles));
      if ((t >= g.ramp_time || first) && stragglers.empty()) break;
    }
    counts += solver.stats();
  }
  out.t_membrane_released = t;
  m.apply_boundary_stress = true;  // one cluster: from now on its outer face carries the stress
  m.update_boundary();
  quasistatic::QuasiStaticOptions o = membrane;  // the same solver, with the outer face's tractions alone
  o.external_load = {};
  quasistatic::QuasiStaticSolver solver(m, o, t);
  const auto [t_pre, rest_pre] = quasistatic_rest(solver, m, g, t, controls, g.ramp_time, progress, "preload");
  if (!rest_pre) {
    throw std::runtime_error("generate_sample: not at rest at the preload after " + std::to_string(g.max_quasistatic_time) +
                             " s of quasi-static creep");
  }
  ramp_start = t_pre;
  solver.new_segment();
  const auto [t_end, rest_end] = quasistatic_rest(solver, m, g, t_pre, controls, t_pre + g.ramp_time, progress, "to p");
  out.t = t_end;
  out.at_rest = rest_end;
  counts += solver.stats();
  std::ostringstream how;
  how << ", stress ramped 0 -> " << g.preload_fraction << " p in " << g.ramp_time
      << " s by the quasi-static integrator with drag (" << counts.increments << " increments, " << counts.rejected
      << " rejected, " << counts.newton_iterations << " Newton iterations, " << counts.linear_setups
      << " factorisations by " << (quasistatic::uses_umfpack(g.linear_solver, g.grains) ? "UMFPACK" : "KLU") << "), at rest at that stress at t = "
      << t_pre << " s, raised to p in " << g.ramp_time << " s, ";
  out.how = how.str();
  out.stepping = "quasi-static";
  return out;
}

// The membrane protocol (or the deposition protocol) with the explicit scheme, as in sessions 4-9:
// the stress rises to p, the sample is held until at rest or for at most max_settle_time.
Preparation explicit_preparation(GranularModel& m, const GeneratorSettings& g, const ContactParameters& law, double dt,
                                 const std::function<void(double, const char*, double)>& progress) {
  ExplicitScheme scheme(m, dt);
  // The menisci at s form wherever grains touch. The stress rises from 0 to p over ramp_time and is
  // then held until at rest (kinetic energy, unbalanced force and creep). Nothing ever loads the
  // grains beyond (p, s): point A is normally consolidated.
  //  - membrane: until the grains form one bonded cluster, the tractions act on the convex hull of
  //    all the centres (a membrane round a loose placement), then on the cluster's outer face;
  //  - deposition: on the outer face from the start.
  m.apply_boundary_stress = g.protocol == GeneratorSettings::Protocol::deposition;
  m.stress.p = 0.0;
  m.update_boundary();
  bool membrane = !m.apply_boundary_stress;
  std::vector<int> stragglers;
  double t_membrane_released = membrane ? -1.0 : 0.0;
  double t = 0.0;
  long step = 0;
  std::vector<std::pair<double, double>> porosity_rows;
  // At most max_compaction_time to one cluster (membrane), then at most max_settle_time at p.
  double settle_from = g.ramp_time;
  bool at_rest = false;
  for (; t < (membrane ? g.ramp_time + g.max_compaction_time : settle_from + g.max_settle_time); t += dt, ++step) {
    m.stress.p = g.p * std::min(1.0, t / g.ramp_time);
    if (membrane) {
      if (step % 500 == 0) stragglers = grains_outside(m);
      if (step % 500 == 0 && t >= g.ramp_time && stragglers.empty()) {
        membrane = false;  // one cluster: from now on its outer face carries the stress
        m.external_force.clear();
        m.apply_boundary_stress = true;
        m.update_boundary();
        t_membrane_released = t;
        settle_from = t;
        porosity_rows.clear();
      } else if (step % 10 == 0) {
        m.external_force.assign(m.particles.size(), Vec2{});
        add_membrane_load(m, m.stress.p, t < g.ramp_time, g, law, stragglers, m.external_force);
      }
    }
    scheme.step(t);
    if (step % 200 == 0) {
      const SampleMeasures s = m.measure();
      if (!membrane && t >= settle_from) porosity_rows.emplace_back(t, s.boundary.porosity);
      if (progress && step % 2000 == 0) progress(t, membrane ? "membrane" : t < g.ramp_time ? "loading" : "settling", s.kinetic_energy);
      if (!membrane && t - settle_from > g.creep_window && s.kinetic_energy < g.kinetic_energy_threshold &&
          m.unbalanced_force_ratio() < g.unbalanced_threshold) {
        // The creep test: the porosity over the last creep window.
        if (creep_below_rate(porosity_rows, t, g)) {
          at_rest = true;
          break;
        }
      }
    }
  }
  if (membrane) {
    throw std::runtime_error("generate_sample: the grains did not form one bonded cluster within " +
                             std::to_string(g.max_compaction_time) + " s at p; raise max_compaction_time");
  }
  Preparation out;
  out.at_rest = at_rest;
  out.t = t;
  out.t_membrane_released = t_membrane_released;
  std::ostringstream how, stepping;
  how << ", stress ramped 0 -> p in " << g.ramp_time << " s, ";
  stepping << "dt = " << dt << " s";
  out.how = how.str();
  out.stepping = stepping.str();
  return out;
}

}  // namespace

SampleFile generate_sample(const GeneratorSettings& g, const ContactParameters& law,
                           const std::function<void(double, const char*, double)>& progress) {
  if (g.grains < 3) throw std::invalid_argument("generate_sample: at least 3 grains");
  if (!(g.path_tolerance > 0.0 && g.path_tolerance <= 0.45) || !(g.rest_chunk > 0.0 && g.rest_chunk <= 1.0))
    throw std::invalid_argument("generate_sample: path_tolerance must be in (0, 0.45] and rest_chunk in (0, 1]");
  if (!(g.skin > 0.0 && g.skin <= 0.5)) throw std::invalid_argument("generate_sample: skin must be in (0, 0.5] of the mean diameter");
  std::mt19937_64 rng(g.seed);
  // Equal numbers of each diameter, in random order.
  std::vector<double> radii;
  for (int k = 0; k < g.grains; ++k) radii.push_back(0.5 * g.diameters[k % g.diameters.size()]);
  std::shuffle(radii.begin(), radii.end(), rng);
  GranularModel m;
  int one_support = 0;
  const bool deposition = g.protocol == GeneratorSettings::Protocol::deposition;
  if (deposition || g.dilation > 0.0) {
    // Geometry only: the grains, in random order and from random directions, fall towards the
    // centre and roll on the cluster to a place where two grains hold them (deposition.hpp). No
    // force acts, so no contact is loaded: every contact starts at zero overlap. The membrane
    // protocol moves them apart from the centre by the factor `dilation`, a loose placement in
    // which every grain has neighbours at gaps of a few per cent of a diameter.
    const DepositionResult placed = deposit_towards_centre(radii, rng);
    one_support = placed.unstable;
    const double scale = deposition ? 1.0 : g.dilation;
    for (std::size_t k = 0; k < radii.size(); ++k) m.particles.add(scale * placed.centres[k], radii[k], law.density);
  } else {
    // A loose random placement: uniform in a circle, rejected on overlap (random sequential
    // addition at the solid fraction placement_fraction, gaps of at least 2 % of a radius).
    double solid = 0.0;
    for (double r : radii) solid += constants::pi * r * r;
    const double circle = std::sqrt(solid / g.placement_fraction / constants::pi);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (double r : radii) {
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
  }
  m.settings.law = law;
  m.settings.water_mode = WaterMode::uniform;
  m.settings.suction = g.suction;
  m.settings.friction = law.friction;
  m.thickness = m.particles.mean_diameter();
  m.skin = g.skin * m.particles.mean_diameter();
  m.update_neighbours(true);
  const bool quasistatic_preparation = g.integrator == GeneratorSettings::Integrator::quasistatic;
  if (quasistatic_preparation && deposition) {
    throw std::invalid_argument("generate_sample: the quasi-static preparation is for the membrane protocol");
  }
  const Preparation prep = quasistatic_preparation
                               ? prepare_quasistatically(m, g, law, progress)
                               : explicit_preparation(m, g, law, g.time_step > 0.0 ? g.time_step : law.explicit_time_step, progress);
  m.stress.p = g.p;
  SampleFile out;
  out.particles = m.particles;
  for (auto& v : out.particles.velocity) v = {};  // the state is an equilibrium: rest
  for (auto& w : out.particles.spin) w = 0.0;
  out.contacts = m.contacts;
  const SampleMeasures s = m.measure();
  std::ostringstream h;
  h << "point A: " << g.grains << " grains (" << m.boundary.component.size()
    << " in the bonded cluster), seed " << g.seed << ", material " << law.name << ", p = " << g.p
    << " Pa, s = " << g.suction << " Pa; "
    << (g.protocol == GeneratorSettings::Protocol::deposition
            ? "deposited towards the centre (" + std::to_string(one_support) + " grains left on one support)"
            : (g.dilation > 0.0 ? "deposited towards the centre and moved apart by the factor " + io::format_round_trip(g.dilation)
                                : "placed at random at solid fraction " + io::format_round_trip(g.placement_fraction)) +
                  ", pressed by a membrane on the convex hull until one bonded cluster (at t = " +
                  io::format_round_trip(prep.t_membrane_released) + " s)")
    << prep.how << (prep.at_rest ? "at rest at t = " : "held at p to the settling limit (not at rest) at t = ") << prep.t
    << " s (" << prep.stepping << "), kinetic energy " << s.kinetic_energy << " J, unbalanced force ratio "
    << m.unbalanced_force_ratio();
  out.header.push_back("wetgrain sample: point A, normally consolidated (docs/theory/mechanics.md, \"Point A\")");
  out.header.push_back(h.str());
  out.header.push_back(format_point_a_report(describe_point_a(m)));
  return out;
}

}  // namespace wetgrain
