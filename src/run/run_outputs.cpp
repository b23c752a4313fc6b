// The run's outputs of one state (run_outputs.hpp).
#include "run_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/physics/constants.hpp"

namespace wetgrain::run {

Snapshot make_snapshot(const GranularModel& m, double t, const std::string& label, const Controls& c) {
  Snapshot s;
  s.time = t;
  s.label = label;
  s.applied_p = c.p;
  s.suction = c.suction;
  const Particles& p = m.particles;
  std::vector<char> on_boundary(p.size(), 0);
  for (int g : m.boundary.walk) on_boundary[g] = 1;
  for (std::size_t k = 0; k < p.size(); ++k) {
    SnapshotGrain g;
    g.id = static_cast<int>(k);
    g.position = p.position[k];
    g.radius = p.radius[k];
    g.velocity = p.velocity[k];
    g.angle = p.angle[k];
    g.spin = p.spin[k];
    g.on_boundary = on_boundary[k];
    s.grains.push_back(g);
  }
  for (const Contact& c2 : m.contacts) {
    if (!c2.touching() && !c2.has_meniscus) continue;
    SnapshotContact sc;
    sc.i = c2.i;
    sc.j = c2.j;
    sc.normal = c2.normal;
    sc.gap = c2.gap;
    sc.mechanical_normal = c2.mechanical_normal();
    sc.capillary = c2.capillary_force;
    sc.total_normal = c2.total_normal();
    sc.tangential = -c2.tangential_force;  // on grain j
    sc.in_contact = c2.touching();
    sc.has_meniscus = c2.has_meniscus;
    sc.suction = c2.suction;
    sc.meniscus_volume = c2.meniscus_volume;
    sc.sliding = c2.sliding;
    s.contacts.push_back(sc);
  }
  s.boundary = m.boundary.walk;
  return s;
}

// The pore-size table of the current state: one row per closed pore (write_pore_sizes_csv).
std::string pore_table(const GranularModel& m, const std::string& label) {
  std::vector<std::pair<int, int>> bonds;
  std::vector<double> meniscus_area;
  for (const Contact& c : m.contacts) {
    if (!c.touching() && !c.has_meniscus) continue;
    bonds.emplace_back(c.i, c.j);
    double area = 0.0;
    if (c.has_meniscus && c.suction > 0.0) {
      capillary::PairGeometry g{m.particles.radius[c.i], m.particles.radius[c.j], c.gap,
                                m.settings.contact_angle, m.settings.surface_tension};
      try {
        const capillary::BridgeState b = capillary::toroidal_from_suction(g, c.suction);
        area = meniscus_cross_section_area(g.r1, g.r2, g.gap, b.psi1, b.psi2, b.meridian_radius);
      } catch (const capillary::NoBridge&) {
      }
    }
    meniscus_area.push_back(area);
  }
  const PoreNetwork network = build_pore_network(m.particles.position, m.particles.radius, bonds, meniscus_area);
  std::ostringstream out;
  write_pore_sizes_csv(out, network, {label, std::to_string(network.closed_pore_count()) + " closed pores"});
  return out.str();
}

// One row per meniscus: its distance from the centre of the boundary walk, suction and volume;
// the orientation of the line of its capillary force (the branch from grain i to grain j, an
// angle from the horizontal in [0, pi): the force is a pull along that line, so an angle and its
// opposite are one orientation; Figure 32), the capillary force, and the total normal force
// (mechanical minus capillary; negative where the meniscus wins, the dotted lines of Figure 31),
// and the gap between the solids (negative: touching).
std::string menisci_table(const GranularModel& m, double t, const std::string& label) {
  const Vec2 centre = walk_centre(m.boundary, m.particles.position);
  std::ostringstream out;
  out << "# " << label << "\n# t = " << io::format_round_trip(t) << " s; SI units\n"
      << "i,j,radius,suction,volume,orientation,capillary_force,total_normal,gap\n";
  for (const Contact& c : m.contacts) {
    if (!c.has_meniscus) continue;
    const Vec2 mid = 0.5 * (m.particles.position[c.i] + m.particles.position[c.j]);
    const Vec2 branch = m.particles.position[c.j] - m.particles.position[c.i];
    double orientation = std::atan2(branch.y, branch.x);
    if (orientation < 0.0) orientation += constants::pi;
    if (orientation >= constants::pi) orientation -= constants::pi;
    out << c.i << ',' << c.j << ',' << io::format_round_trip(norm(mid - centre)) << ','
        << io::format_round_trip(c.suction) << ',' << io::format_round_trip(c.meniscus_volume) << ','
        << io::format_round_trip(orientation) << ',' << io::format_round_trip(c.capillary_force) << ','
        << io::format_round_trip(c.total_normal()) << ',' << io::format_round_trip(c.gap) << "\n";
  }
  return out.str();
}



// The creep test of a hold's equilibrium: the porosity has changed by less than rate x window
// over the last `window` of the hold (rows are (t, porosity) at output times, oldest first). False
// while the hold is younger than the window: creep cannot be ruled out yet.
bool creeping_slower_than(const std::vector<std::pair<double, double>>& rows, double t, double window, double rate) {
  if (rows.empty() || rows.front().first > t - window * (1.0 - 1e-9)) return false;
  // The last row at least `window` before t.
  auto before = std::upper_bound(rows.begin(), rows.end(), t - window * (1.0 - 1e-9),
                                 [](double time, const std::pair<double, double>& row) { return time < row.first; });
  --before;
  const double change = std::fabs(rows.back().second - before->second);
  return change < rate * (t - before->first);
}

}  // namespace wetgrain::run
