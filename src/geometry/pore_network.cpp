#include "wetgrain/geometry/pore_network.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "wetgrain/physics/constants.hpp"

namespace wetgrain {

namespace {

constexpr double two_pi = 2.0 * constants::pi;

// Angle of direction d in [0, 2 pi).
double direction_angle(const Vec2& d) {
  const double a = std::atan2(d.y, d.x);
  return a < 0.0 ? a + two_pi : a;
}

// Counter-clockwise rotation from angle `from` to angle `to`, in [0, 2 pi).
double ccw_rotation(double from, double to) {
  double d = to - from;
  while (d < 0.0) d += two_pi;
  while (d >= two_pi) d -= two_pi;
  return d;
}

// The lens where two discs overlap: its half-width (the radius of the solids' contact disc) and
// the half-angles it subtends at each centre. The overlap depth r1 + r2 - d enters as it is and
// the angles come from atan2, not acos: at a barely touching pair acos(1 - 1e-16) is off by 1e-8
// and would leave a phantom lens of 1e-8 r^2 in every pore.
struct Lens {
  double half_width = 0.0, angle1 = 0.0, angle2 = 0.0, area = 0.0;
};

Lens overlap_lens(double r1, double r2, double d) {
  Lens lens;
  if (!(d < r1 + r2)) return lens;
  if (d <= std::abs(r1 - r2)) {  // one disc inside the other
    lens.area = constants::pi * std::min(r1, r2) * std::min(r1, r2);
    lens.angle1 = r1 < r2 ? constants::pi : 0.0;
    lens.angle2 = r2 < r1 ? constants::pi : 0.0;
    return lens;
  }
  const double product = (r1 + r2 - d) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
  lens.half_width = std::sqrt(std::max(0.0, product)) / (2.0 * d);
  const double to_chord1 = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);  // O1 to the chord, signed
  const double to_chord2 = d - to_chord1;
  lens.angle1 = std::atan2(lens.half_width, to_chord1);
  lens.angle2 = std::atan2(lens.half_width, to_chord2);
  // Two circular segments, each r^2 alpha - (half width)(distance to the chord).
  // (Rounding can leave a barely touching pair's lens a hair below zero.)
  lens.area = std::max(0.0, r1 * r1 * lens.angle1 - lens.half_width * to_chord1 + r2 * r2 * lens.angle2 -
                                lens.half_width * to_chord2);
  return lens;
}

std::string bond_name(std::size_t b, const std::pair<int, int>& bond) {
  std::ostringstream s;
  s << "bond " << b << " (" << bond.first << ", " << bond.second << ")";
  return s.str();
}

// Half-edges: bond b gives 2b (i -> j) and 2b + 1 (j -> i); h ^ 1 is the twin of h. The face on
// the left of a half-edge is the one it bounds.
struct HalfEdges {
  std::vector<int> origin;    // grain the half-edge leaves
  std::vector<double> angle;  // its direction, [0, 2 pi)
  std::vector<int> next;      // the next half-edge of the same face (face on the left)
  SparseRows rotation;        // grain -> outgoing half-edges, counter-clockwise by angle
};

HalfEdges make_half_edges(const std::vector<Vec2>& centres, const std::vector<std::pair<int, int>>& bonds) {
  const int n = static_cast<int>(centres.size());
  const int half_edge_count = 2 * static_cast<int>(bonds.size());
  HalfEdges e;
  e.origin.resize(half_edge_count);
  e.angle.resize(half_edge_count);
  e.next.resize(half_edge_count);
  std::vector<int> degree(n, 0);
  for (int h = 0; h < half_edge_count; ++h) {
    const auto& bond = bonds[h / 2];
    const int from = h % 2 == 0 ? bond.first : bond.second;
    const int to = h % 2 == 0 ? bond.second : bond.first;
    e.origin[h] = from;
    e.angle[h] = direction_angle(centres[to] - centres[from]);
    ++degree[from];
  }
  e.rotation.offsets.assign(n + 1, 0);
  for (int v = 0; v < n; ++v) e.rotation.offsets[v + 1] = e.rotation.offsets[v] + degree[v];
  e.rotation.entries.resize(half_edge_count);
  std::vector<int> fill(e.rotation.offsets.begin(), e.rotation.offsets.end() - 1);
  for (int h = 0; h < half_edge_count; ++h) e.rotation.entries[fill[e.origin[h]]++] = h;
  std::vector<int> slot(half_edge_count);
  for (int v = 0; v < n; ++v) {
    const auto first = e.rotation.entries.begin() + e.rotation.offsets[v];
    const auto last = e.rotation.entries.begin() + e.rotation.offsets[v + 1];
    // Ties in angle (collinear bonds, only in non-planar input) broken by index for determinism.
    std::sort(first, last,
              [&](int a, int b) { return e.angle[a] < e.angle[b] || (e.angle[a] == e.angle[b] && a < b); });
    for (int k = e.rotation.offsets[v]; k < e.rotation.offsets[v + 1]; ++k) slot[e.rotation.entries[k]] = k;
  }
  // Arriving at v along u -> v, the face on the left continues along the bond next clockwise
  // from the direction back to u: in the counter-clockwise rotation, the one before the twin.
  for (int h = 0; h < half_edge_count; ++h) {
    const int twin = h ^ 1;
    const int v = e.origin[twin];
    const int begin = e.rotation.offsets[v], degree_v = e.rotation.offsets[v + 1] - begin;
    const int k = slot[twin] - begin;
    e.next[h] = e.rotation.entries[begin + (k + degree_v - 1) % degree_v];
  }
  return e;
}

// The face's wedge at the grain where half-edge `incoming` ends: the counter-clockwise turn from
// the bond leaving it to the bond back to where it came from (the full turn at a chain's tip).
double wedge_angle(const HalfEdges& e, int incoming) {
  const int outgoing = e.next[incoming];
  const int back = incoming ^ 1;
  if (outgoing == back) return two_pi;
  return ccw_rotation(e.angle[outgoing], e.angle[back]);
}

// One closed walk of half-edges (the boundary of one face of one bonded cluster).
struct Walk {
  std::vector<int> half_edges;
  int cluster = -1;
  double signed_area = 0.0;  // shoelace, relative to the walk's first grain
  Vec2 lower, upper;         // bounding box of its grains
};

// Even-odd rule; out-and-back segments cross a ray twice and cancel.
bool walk_contains(const Walk& w, const HalfEdges& e, const std::vector<Vec2>& centres, const Vec2& q) {
  if (q.x < w.lower.x || q.x > w.upper.x || q.y < w.lower.y || q.y > w.upper.y) return false;
  bool inside = false;
  for (int h : w.half_edges) {
    const Vec2 a = centres[e.origin[h]], c = centres[e.origin[h ^ 1]];
    if ((a.y > q.y) != (c.y > q.y) && q.x < (c.x - a.x) * (q.y - a.y) / (c.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

void validate_input(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                    const std::vector<std::pair<int, int>>& bonds, const std::vector<double>& meniscus_area) {
  const int n = static_cast<int>(centres.size());
  if (radii.size() != centres.size()) {
    throw std::invalid_argument("build_pore_network: " + std::to_string(radii.size()) + " radii for " +
                                std::to_string(n) + " centres");
  }
  if (!meniscus_area.empty() && meniscus_area.size() != bonds.size()) {
    throw std::invalid_argument("build_pore_network: " + std::to_string(meniscus_area.size()) +
                                " meniscus areas for " + std::to_string(bonds.size()) + " bonds");
  }
  std::vector<std::pair<int, int>> sorted;
  sorted.reserve(bonds.size());
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const auto& [i, j] = bonds[b];
    if (i < 0 || j < 0 || i >= n || j >= n) {
      throw std::invalid_argument("build_pore_network: " + bond_name(b, bonds[b]) +
                                  " names a grain out of range");
    }
    if (i == j)
      throw std::invalid_argument("build_pore_network: " + bond_name(b, bonds[b]) +
                                  " bonds a grain to itself");
    if (centres[i].x == centres[j].x && centres[i].y == centres[j].y) {
      throw std::invalid_argument("build_pore_network: " + bond_name(b, bonds[b]) +
                                  " joins two grains at the same centre");
    }
    sorted.emplace_back(std::min(i, j), std::max(i, j));
  }
  std::sort(sorted.begin(), sorted.end());
  const auto repeated = std::adjacent_find(sorted.begin(), sorted.end());
  if (repeated != sorted.end()) {
    throw std::invalid_argument("build_pore_network: grains " + std::to_string(repeated->first) + " and " +
                                std::to_string(repeated->second) + " are bonded twice");
  }
}

SparseRows rows_from_lists(const std::vector<std::vector<int>>& lists) {
  SparseRows rows;
  rows.offsets.reserve(lists.size() + 1);
  for (const auto& list : lists) {
    rows.entries.insert(rows.entries.end(), list.begin(), list.end());
    rows.offsets.push_back(static_cast<int>(rows.entries.size()));
  }
  return rows;
}

}  // namespace

bool IndexRange::contains(int value) const { return std::find(first, last, value) != last; }

double disc_overlap_area(double r1, double r2, double d) { return overlap_lens(r1, r2, d).area; }

double meniscus_cross_section_area(double r1, double r2, double gap, double psi1, double psi2,
                                   double meridian_radius) {
  const double d = r1 + r2 + gap;
  if (!(r1 > 0.0) || !(r2 > 0.0) || !(d > 0.0) || !(meridian_radius > 0.0) || !(psi1 >= 0.0) ||
      !(psi2 >= 0.0) || psi1 > 0.5 * constants::pi || psi2 > 0.5 * constants::pi) {
    throw std::invalid_argument(
        "meniscus_cross_section_area: needs r1, r2, r1 + r2 + gap, meridian radius > 0 "
        "and filling angles in [0, pi/2]");
  }
  // One half (above the line of centres, sphere 1 at O1 = 0, sphere 2 at O2 = (d, 0)): the
  // quadrilateral O1 O2 P2 P1 through the contact points, less the two disc sectors it holds
  // (which overlap in half the solids' lens when they interpenetrate), less the circular segment
  // between the chord P1 P2 and the meridian arc, which bows towards the axis.
  const Vec2 p1{r1 * std::cos(psi1), r1 * std::sin(psi1)};
  const Vec2 p2{d - r2 * std::cos(psi2), r2 * std::sin(psi2)};
  const Lens lens = overlap_lens(r1, r2, d);
  if (psi1 < lens.angle1 || psi2 < lens.angle2) {
    throw std::invalid_argument("meniscus_cross_section_area: a contact line lies inside the other sphere");
  }
  const double half_lens = 0.5 * lens.area;
  const double quadrilateral = 0.5 * (d * p2.y + cross(p2, p1));
  const double sectors = 0.5 * (r1 * r1 * psi1 + r2 * r2 * psi2);
  const double half_chord = 0.5 * norm(p2 - p1);
  if (half_chord > meridian_radius * (1.0 + 1e-9)) {
    throw std::invalid_argument(
        "meniscus_cross_section_area: the meridian radius is shorter than half the "
        "distance between the contact lines");
  }
  const double arc_angle = 2.0 * std::asin(std::min(1.0, half_chord / meridian_radius));
  const double segment = 0.5 * meridian_radius * meridian_radius * (arc_angle - std::sin(arc_angle));
  return 2.0 * (quadrilateral - sectors + half_lens - segment);
}

PoreNetwork build_pore_network(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                               const std::vector<std::pair<int, int>>& bonds,
                               const std::vector<double>& meniscus_area_per_bond) {
  validate_input(centres, radii, bonds, meniscus_area_per_bond);
  const int n = static_cast<int>(centres.size());
  const int half_edge_count = 2 * static_cast<int>(bonds.size());
  const HalfEdges e = make_half_edges(centres, bonds);

  // Bonded clusters (connected components of the bond graph); -1 for a rattler.
  std::vector<int> cluster(n, -1);
  std::vector<int> cluster_lowest;  // the lowest (then leftmost) grain of each cluster
  std::vector<int> cluster_size, cluster_bonds;
  for (int s = 0; s < n; ++s) {
    if (cluster[s] >= 0 || e.rotation.offsets[s + 1] == e.rotation.offsets[s]) continue;
    const int c = static_cast<int>(cluster_lowest.size());
    std::vector<int> members{s};
    cluster[s] = c;
    int lowest = s;
    for (std::size_t k = 0; k < members.size(); ++k) {
      const int v = members[k];
      const Vec2 p = centres[v], q = centres[lowest];
      if (p.y < q.y || (p.y == q.y && p.x < q.x)) lowest = v;
      for (int h : e.rotation.row(v)) {
        const int w = e.origin[h ^ 1];
        if (cluster[w] < 0) {
          cluster[w] = c;
          members.push_back(w);
        }
      }
    }
    cluster_lowest.push_back(lowest);
    cluster_size.push_back(static_cast<int>(members.size()));
    cluster_bonds.push_back(0);
  }
  for (const auto& bond : bonds) ++cluster_bonds[cluster[bond.first]];
  const int cluster_count = static_cast<int>(cluster_lowest.size());

  // Faces: the cycles of `next`. Each half-edge lies on exactly one.
  std::vector<Walk> walks;
  std::vector<int> walk_of(half_edge_count, -1);
  for (int start = 0; start < half_edge_count; ++start) {
    if (walk_of[start] >= 0) continue;
    Walk w;
    const int index = static_cast<int>(walks.size());
    const Vec2 reference = centres[e.origin[start]];
    w.lower = w.upper = reference;
    w.cluster = cluster[e.origin[start]];
    for (int h = start; walk_of[h] < 0; h = e.next[h]) {
      walk_of[h] = index;
      w.half_edges.push_back(h);
      const Vec2 a = centres[e.origin[h]] - reference, b = centres[e.origin[h ^ 1]] - reference;
      w.signed_area += 0.5 * cross(a, b);
      const Vec2 p = centres[e.origin[h]];
      w.lower = {std::min(w.lower.x, p.x), std::min(w.lower.y, p.y)};
      w.upper = {std::max(w.upper.x, p.x), std::max(w.upper.y, p.y)};
    }
    walks.push_back(std::move(w));
  }

  // Each cluster's outer walk: from its lowest grain, straight down lies in the unbounded face
  // of that cluster, i.e. in the wedge on the left of the first bond clockwise from "down".
  std::vector<int> outer_walk(cluster_count, -1);
  std::vector<char> is_outer(walks.size(), 0);
  for (int c = 0; c < cluster_count; ++c) {
    int best = -1;
    double best_turn = std::numeric_limits<double>::infinity();
    for (int h : e.rotation.row(cluster_lowest[c])) {
      const double turn = ccw_rotation(e.angle[h], 1.5 * constants::pi);
      if (turn < best_turn) {
        best_turn = turn;
        best = h;
      }
    }
    outer_walk[c] = walk_of[best];
    is_outer[walk_of[best]] = 1;
  }

  PoreNetwork net;
  // Every other walk bounds a closed pore. Pore 0 is the exterior.
  std::vector<int> walk_pore(walks.size(), -1);
  std::vector<int> contour_walk{-1};  // pore -> its contour walk
  net.pores.emplace_back();
  net.pores[0].open = true;
  for (std::size_t w = 0; w < walks.size(); ++w) {
    if (is_outer[w]) continue;
    walk_pore[w] = static_cast<int>(net.pores.size());
    contour_walk.push_back(static_cast<int>(w));
    net.pores.emplace_back();
    if (!(walks[w].signed_area > 0.0)) net.planar = false;
  }
  const int pore_count = static_cast<int>(net.pores.size());

  // The innermost closed pore contour around a point: the smallest contour that holds it
  // (contours of different clusters nest or are disjoint, as bonds do not cross).
  auto innermost_pore_around = [&](const Vec2& q, int own_cluster) {
    int best = net.exterior;
    double best_area = std::numeric_limits<double>::infinity();
    for (int p = 1; p < pore_count; ++p) {
      const Walk& w = walks[contour_walk[p]];
      if (w.cluster == own_cluster || w.signed_area >= best_area) continue;
      if (walk_contains(w, e, centres, q)) {
        best = p;
        best_area = w.signed_area;
      }
    }
    return best;
  };
  // A cluster's outer walk is an island of the pore that holds the cluster (all its grains lie
  // in one face of any other cluster, so its lowest grain decides).
  for (int c = 0; c < cluster_count; ++c) {
    walk_pore[outer_walk[c]] = innermost_pore_around(centres[cluster_lowest[c]], c);
  }
  std::vector<int> rattler_pore(n, -1);
  for (int g = 0; g < n; ++g) {
    if (cluster[g] < 0) rattler_pore[g] = innermost_pore_around(centres[g], -1);
  }

  // Euler's formula per cluster: a plane embedding of a connected graph has V - E + F = 2.
  std::vector<int> cluster_faces(cluster_count, 0);
  for (const Walk& w : walks) ++cluster_faces[w.cluster];
  for (int c = 0; c < cluster_count; ++c) {
    if (cluster_size[c] - cluster_bonds[c] + cluster_faces[c] != 2) net.planar = false;
  }

  // Areas, moments, grain lists and connectivity, walk by walk. Moments are taken relative to a
  // grain of the pore's contour, so that small pores far from the origin keep their digits.
  std::vector<Vec2> reference(pore_count);
  for (int p = 1; p < pore_count; ++p)
    reference[p] = centres[e.origin[walks[contour_walk[p]].half_edges.front()]];
  std::vector<Vec2> first_moment(pore_count);
  std::vector<std::vector<int>> bonds_of_pore(pore_count);
  net.bond_pores.assign(bonds.size(), {-1, -1});
  for (std::size_t wi = 0; wi < walks.size(); ++wi) {
    const Walk& w = walks[wi];
    const int p = walk_pore[wi];
    Pore& pore = net.pores[p];
    std::vector<int> grains;
    grains.reserve(w.half_edges.size());
    for (int h : w.half_edges) {
      const int from = e.origin[h], to = e.origin[h ^ 1];
      const int b = h / 2;
      grains.push_back(from);
      bonds_of_pore[p].push_back(b);
      net.bond_pores[b][h % 2] = p;  // 2b runs i -> j: its left face is the pore on the left of i -> j
      // The grain at the end of h shows the pore the sector of its wedge there.
      pore.solid_area += 0.5 * radii[to] * radii[to] * wedge_angle(e, h);
      // The lens of two interpenetrating discs lies half on each side of their bond, and the
      // sectors of both discs counted it.
      pore.solid_area -= 0.5 * disc_overlap_area(radii[from], radii[to], norm(centres[to] - centres[from]));
      if (!meniscus_area_per_bond.empty()) pore.meniscus_area += 0.5 * meniscus_area_per_bond[b];
      if (p != net.exterior) {
        const Vec2 a = centres[from] - reference[p], c = centres[to] - reference[p];
        const double twice_triangle = cross(a, c);
        pore.polygon_area += 0.5 * twice_triangle;
        first_moment[p] += (twice_triangle / 6.0) * (a + c);
      }
    }
    if (p != net.exterior && static_cast<int>(wi) == contour_walk[p]) {
      pore.walk = std::move(grains);
    } else {
      pore.island_walks.push_back(std::move(grains));
    }
  }
  for (int g = 0; g < n; ++g) {
    if (rattler_pore[g] < 0) continue;
    Pore& pore = net.pores[rattler_pore[g]];
    pore.rattlers.push_back(g);
    pore.solid_area += constants::pi * radii[g] * radii[g];
  }
  for (int p = 0; p < pore_count; ++p) {
    Pore& pore = net.pores[p];
    pore.id = p;
    std::sort(bonds_of_pore[p].begin(), bonds_of_pore[p].end());
    bonds_of_pore[p].erase(std::unique(bonds_of_pore[p].begin(), bonds_of_pore[p].end()),
                           bonds_of_pore[p].end());
    if (p == net.exterior) continue;
    pore.free_area = pore.polygon_area - pore.solid_area - pore.meniscus_area;
    pore.centroid =
        pore.polygon_area > 0.0 ? reference[p] + (1.0 / pore.polygon_area) * first_moment[p] : reference[p];
    pore.equivalent_diameter = std::sqrt(4.0 * std::max(pore.free_area, 0.0) / constants::pi);
  }
  net.pore_bonds = rows_from_lists(bonds_of_pore);

  std::vector<std::vector<int>> bonds_of_particle(n);
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    bonds_of_particle[bonds[b].first].push_back(static_cast<int>(b));
    bonds_of_particle[bonds[b].second].push_back(static_cast<int>(b));
  }
  net.particle_bonds = rows_from_lists(bonds_of_particle);
  return net;
}

std::vector<double> closed_pore_diameters(const PoreNetwork& network) {
  std::vector<double> diameters;
  for (const Pore& pore : network.pores) {
    if (!pore.open) diameters.push_back(pore.equivalent_diameter);
  }
  return diameters;
}

PoreSizeHistogram pore_size_histogram(const std::vector<double>& diameters, double bin_width) {
  if (!(bin_width > 0.0)) throw std::invalid_argument("pore_size_histogram: the bin width must be positive");
  PoreSizeHistogram histogram;
  histogram.bin_width = bin_width;
  for (double diameter : diameters) {
    if (!(diameter >= 0.0) || !std::isfinite(diameter)) {
      throw std::invalid_argument("pore_size_histogram: diameters must be finite and non-negative");
    }
    const auto bin = static_cast<std::size_t>(std::floor(diameter / bin_width));
    if (bin >= histogram.counts.size()) histogram.counts.resize(bin + 1, 0);
    ++histogram.counts[bin];
  }
  histogram.fractions.resize(histogram.counts.size(), 0.0);
  for (std::size_t k = 0; k < histogram.counts.size(); ++k) {
    histogram.fractions[k] = static_cast<double>(histogram.counts[k]) / static_cast<double>(diameters.size());
  }
  return histogram;
}

void write_pore_sizes_csv(std::ostream& out, const PoreNetwork& network,
                          const std::vector<std::string>& comments) {
  const std::ios_base::fmtflags flags = out.flags();
  const std::streamsize precision = out.precision();
  for (const std::string& comment : comments) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  }
  out << "pore,equivalent_diameter,free_area,polygon_area,centroid_x,centroid_y,bounding_grains\n";
  // 17 significant digits read back to the same double.
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const Pore& pore : network.pores) {
    if (pore.open) continue;
    std::vector<int> grains = pore.walk;
    std::sort(grains.begin(), grains.end());
    const auto distinct = std::unique(grains.begin(), grains.end()) - grains.begin();
    out << pore.id << ',' << pore.equivalent_diameter << ',' << pore.free_area << ',' << pore.polygon_area
        << ',' << pore.centroid.x << ',' << pore.centroid.y << ',' << distinct << '\n';
  }
  out.flags(flags);
  out.precision(precision);
}

}  // namespace wetgrain
