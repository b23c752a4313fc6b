// The pore network (faces of the bond graph) on hand-built configurations with exact areas, and
// its conservation laws on a seeded irregular packing. Tolerances: 1e-12 relative for areas that
// are sums of a few closed-form terms, 1e-10 for sums over a whole packing, 1e-3 for the grid
// integration of a meniscus cross-section.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/geometry/boundary.hpp"
#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/physics/constants.hpp"

using namespace wetgrain;
using wetgrain::constants::pi;

namespace {

constexpr double R = 20e-6;  // a 40 um grain

struct Packing {
  std::vector<Vec2> centres;
  std::vector<double> radii;
  std::vector<std::pair<int, int>> bonds;
  std::vector<double> meniscus_area;  // one per bond

  int add_grain(Vec2 centre, double radius = R) {
    centres.push_back(centre);
    radii.push_back(radius);
    return static_cast<int>(centres.size()) - 1;
  }
  void add_bond(int i, int j, double meniscus = 0.0) {
    bonds.emplace_back(i, j);
    meniscus_area.push_back(meniscus);
  }
  // n touching grains of radius R on a circle around `centre`, counter-clockwise from angle 0,
  // each bonded to the next. Returns the first grain's id.
  int add_ring(int n, Vec2 centre, double meniscus = 0.0) {
    const double ring_radius = R / std::sin(pi / n);
    const int first = static_cast<int>(centres.size());
    for (int k = 0; k < n; ++k) {
      const double a = 2 * pi * k / n;
      add_grain(centre + ring_radius * Vec2{std::cos(a), std::sin(a)});
    }
    for (int k = 0; k < n; ++k) add_bond(first + k, first + (k + 1) % n, meniscus);
    return first;
  }
  PoreNetwork build() const { return build_pore_network(centres, radii, bonds, meniscus_area); }
};

double regular_polygon_area(int n, double circumradius) {
  return 0.5 * n * circumradius * circumradius * std::sin(2 * pi / n);
}

double disc(double r) { return pi * r * r; }

// True when b is a cyclic rotation of a.
bool same_cycle(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return false;
  if (a.empty()) return true;
  for (std::size_t shift = 0; shift < b.size(); ++shift) {
    bool equal = true;
    for (std::size_t k = 0; k < a.size() && equal; ++k) equal = a[k] == b[(k + shift) % b.size()];
    if (equal) return true;
  }
  return false;
}

double shoelace(const std::vector<int>& walk, const std::vector<Vec2>& x) {
  double twice = 0.0;
  for (std::size_t k = 0; k < walk.size(); ++k) twice += cross(x[walk[k]], x[walk[(k + 1) % walk.size()]]);
  return 0.5 * twice;
}

// The laws every network must obey, checked from the outside:
// - each bond has a pore on each side, and both pores list it;
// - Euler's formula V - E + F = 2 for each bonded cluster, F counting the walks of that cluster
//   over all pores (clusters found here independently, by union-find);
// - closed contours run counter-clockwise, islands clockwise (or enclose nothing);
// - the solid of all pores together is every disc less the overlap lenses (each wedge at each
//   grain counted once, the wedges at a grain filling the full turn), and the meniscus
//   cross-sections add up to the bonds' total;
// - free area and equivalent diameter agree with their definitions.
void check_invariants(const Packing& s, const PoreNetwork& net) {
  const int n = static_cast<int>(s.centres.size());
  const int pores = static_cast<int>(net.pores.size());
  REQUIRE(net.exterior == 0);
  REQUIRE(net.pores[0].open);
  CHECK(net.planar);
  REQUIRE(net.bond_pores.size() == s.bonds.size());
  for (std::size_t b = 0; b < s.bonds.size(); ++b) {
    for (int side : net.bond_pores[b]) {
      REQUIRE(side >= 0);
      REQUIRE(side < pores);
      CHECK(net.bonds_of_pore(side).contains(static_cast<int>(b)));
    }
    CHECK(net.bonds_of_particle(s.bonds[b].first).contains(static_cast<int>(b)));
    CHECK(net.bonds_of_particle(s.bonds[b].second).contains(static_cast<int>(b)));
  }
  int listed = 0;
  for (int p = 0; p < pores; ++p) listed += net.bonds_of_pore(p).size();
  int expected_listed = 0;
  for (const auto& sides : net.bond_pores) expected_listed += sides[0] == sides[1] ? 1 : 2;
  CHECK(listed == expected_listed);

  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  for (const auto& [i, j] : s.bonds) root[find(i)] = find(j);
  std::vector<int> vertices(n, 0), edges(n, 0), faces(n, 0);
  std::vector<char> bonded(n, 0);
  for (const auto& [i, j] : s.bonds) {
    ++edges[find(i)];
    bonded[i] = bonded[j] = 1;
  }
  for (int g = 0; g < n; ++g) {
    if (bonded[g]) ++vertices[find(g)];
  }
  double solid = 0.0, meniscus = 0.0;
  for (const Pore& pore : net.pores) {
    CHECK(pore.open == (pore.id == net.exterior));
    if (!pore.open) {
      REQUIRE(pore.walk.size() >= 3);
      CHECK(shoelace(pore.walk, s.centres) > 0.0);
      ++faces[find(pore.walk.front())];
      CHECK(pore.free_area ==
            Approx(pore.polygon_area - pore.solid_area - pore.meniscus_area).epsilon(1e-12));
      CHECK(pore.equivalent_diameter ==
            Approx(std::sqrt(4 * std::max(0.0, pore.free_area) / pi)).epsilon(1e-12));
    } else {
      CHECK(pore.walk.empty());
    }
    for (const auto& island : pore.island_walks) {
      REQUIRE(island.size() >= 2);
      CHECK(shoelace(island, s.centres) <= 1e-12 * R * R);
      ++faces[find(island.front())];
    }
    solid += pore.solid_area;
    meniscus += pore.meniscus_area;
  }
  for (int c = 0; c < n; ++c) {
    if (vertices[c] > 0) CHECK(vertices[c] - edges[c] + faces[c] == 2);
  }
  double all_discs = 0.0, all_menisci = 0.0;
  for (double r : s.radii) all_discs += disc(r);
  for (std::size_t b = 0; b < s.bonds.size(); ++b) {
    const auto& [i, j] = s.bonds[b];
    all_discs -= disc_overlap_area(s.radii[i], s.radii[j], norm(s.centres[j] - s.centres[i]));
    all_menisci += s.meniscus_area[b];
  }
  CHECK(solid == Approx(all_discs).epsilon(1e-12));
  CHECK(meniscus == Approx(all_menisci).epsilon(1e-12).margin(1e-30));
}

}  // namespace

TEST_CASE("pores: a ring of six grains in contact is one closed pore", "[pores]") {
  Packing s;
  s.add_ring(6, {0, 0});
  for (std::size_t b = 0; b < s.bonds.size(); ++b)
    s.meniscus_area[b] = 1e-3 * static_cast<double>(b + 1) * R * R;
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  REQUIRE(net.closed_pore_count() == 1);
  const Pore& pore = net.pores[1];
  CHECK_FALSE(pore.open);
  CHECK(same_cycle(pore.walk, {0, 1, 2, 3, 4, 5}));  // counter-clockwise
  CHECK(pore.island_walks.empty());
  CHECK(pore.rattlers.empty());
  // hexagon of side 2R; six 120 degree sectors are two discs; half of each meniscus (sum 21e-3 R^2)
  const double hexagon = 6 * std::sqrt(3.0) * R * R;
  const double menisci = 0.5 * 21e-3 * R * R;
  CHECK(pore.polygon_area == Approx(hexagon).epsilon(1e-12));
  CHECK(pore.solid_area == Approx(2 * disc(R)).epsilon(1e-12));
  CHECK(pore.meniscus_area == Approx(menisci).epsilon(1e-12));
  const double free_area = hexagon - 2 * disc(R) - menisci;
  CHECK(pore.free_area == Approx(free_area).epsilon(1e-12));
  CHECK(pore.equivalent_diameter == Approx(std::sqrt(4 * free_area / pi)).epsilon(1e-12));
  CHECK(std::fabs(pore.centroid.x) < 1e-12 * R);
  CHECK(std::fabs(pore.centroid.y) < 1e-12 * R);
  // the exterior: one island, the ring walked clockwise; it sees six 240 degree sectors
  const Pore& outside = net.pores[net.exterior];
  REQUIRE(outside.island_walks.size() == 1);
  CHECK(same_cycle(outside.island_walks[0], {5, 4, 3, 2, 1, 0}));
  CHECK(outside.solid_area == Approx(4 * disc(R)).epsilon(1e-12));
  CHECK(outside.meniscus_area == Approx(menisci).epsilon(1e-12));
  // bond (k, k+1) runs counter-clockwise: the pore on its left, the exterior on its right
  for (const auto& sides : net.bond_pores) {
    CHECK(sides[0] == 1);
    CHECK(sides[1] == net.exterior);
  }
  CHECK(net.bonds_of_pore(1).size() == 6);
  CHECK(net.bonds_of_pore(net.exterior).size() == 6);
  for (int g = 0; g < 6; ++g) CHECK(net.bonds_of_particle(g).size() == 2);
}

TEST_CASE("pores: opening one contact of the ring merges its pore with the exterior", "[pores]") {
  Packing s;
  s.add_ring(6, {0, 0}, 2e-3 * R * R);
  s.bonds.pop_back();  // (5, 0)
  s.meniscus_area.pop_back();
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  CHECK(net.closed_pore_count() == 0);
  const Pore& outside = net.pores[net.exterior];
  REQUIRE(outside.island_walks.size() == 1);
  CHECK(outside.island_walks[0].size() == 10);  // the chain out and back
  CHECK(outside.solid_area == Approx(6 * disc(R)).epsilon(1e-12));
  CHECK(outside.meniscus_area == Approx(5 * 2e-3 * R * R).epsilon(1e-12));
  for (const auto& sides : net.bond_pores) CHECK((sides[0] == 0 && sides[1] == 0));
  CHECK(closed_pore_diameters(net).empty());
}

TEST_CASE("pores: a ring of six around a bonded seventh grain is six triangles", "[pores]") {
  Packing s;
  const double meniscus = 4e-3 * R * R;
  s.add_ring(6, {0, 0}, meniscus);
  const int middle = s.add_grain({0, 0});
  for (int k = 0; k < 6; ++k) s.add_bond(middle, k, meniscus);
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  REQUIRE(net.closed_pore_count() == 6);
  std::vector<char> centroid_found(6, 0);
  for (int p = 1; p <= 6; ++p) {
    const Pore& pore = net.pores[p];
    CHECK(pore.walk.size() == 3);
    CHECK(std::count(pore.walk.begin(), pore.walk.end(), middle) == 1);
    // equilateral triangle of side 2R, three 60 degree sectors (half a disc), three menisci halves
    CHECK(pore.polygon_area == Approx(std::sqrt(3.0) * R * R).epsilon(1e-12));
    CHECK(pore.solid_area == Approx(0.5 * disc(R)).epsilon(1e-12));
    CHECK(pore.free_area == Approx(std::sqrt(3.0) * R * R - 0.5 * disc(R) - 1.5 * meniscus).epsilon(1e-12));
    CHECK(net.bonds_of_pore(p).size() == 3);
    for (int k = 0; k < 6; ++k) {
      const double a = pi / 6 + pi * k / 3;  // the triangle's centroid is 2R / sqrt(3) out
      const Vec2 expected = (2 * R / std::sqrt(3.0)) * Vec2{std::cos(a), std::sin(a)};
      if (norm(pore.centroid - expected) < 1e-12 * R) centroid_found[k] = 1;
    }
  }
  CHECK(std::count(centroid_found.begin(), centroid_found.end(), 1) == 6);
  CHECK(net.bonds_of_particle(middle).size() == 6);
  const Pore& outside = net.pores[net.exterior];
  REQUIRE(outside.island_walks.size() == 1);
  CHECK(same_cycle(outside.island_walks[0], {5, 4, 3, 2, 1, 0}));
}

TEST_CASE("pores: a 3x3 square lattice has four square pores", "[pores]") {
  Packing s;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) s.add_grain({2 * R * b, 2 * R * a});
  }
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (b + 1 < 3) s.add_bond(3 * a + b, 3 * a + b + 1);
      if (a + 1 < 3) s.add_bond(3 * a + b, 3 * a + b + 3);
    }
  }
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  REQUIRE(net.closed_pore_count() == 4);
  std::vector<Vec2> centres;
  for (int p = 1; p <= 4; ++p) {
    const Pore& pore = net.pores[p];
    CHECK(pore.walk.size() == 4);
    CHECK(pore.polygon_area == Approx(4 * R * R).epsilon(1e-12));
    CHECK(pore.free_area == Approx(4 * R * R - disc(R)).epsilon(1e-12));  // four quarter discs
    CHECK(pore.equivalent_diameter == Approx(std::sqrt(4 * (4 - pi) / pi) * R).epsilon(1e-12));
    centres.push_back(pore.centroid);
  }
  for (Vec2 expected : {Vec2{R, R}, Vec2{3 * R, R}, Vec2{R, 3 * R}, Vec2{3 * R, 3 * R}}) {
    CHECK(std::count_if(centres.begin(), centres.end(),
                        [&](const Vec2& c) { return norm(c - expected) < 1e-12 * R; }) == 1);
  }
  CHECK(net.pores[net.exterior].island_walks.at(0).size() == 8);
}

TEST_CASE("pores: a dangling chain, an island and rattlers inside a pore", "[pores]") {
  // A square ring of 16 touching grains (a 5x5 lattice's perimeter, side 8R between centres).
  Packing s;
  std::vector<int> ring;
  auto at = [&](int a, int b) { return s.add_grain({2 * R * a, 2 * R * b}); };
  for (int a = 0; a < 4; ++a) ring.push_back(at(a, 0));
  for (int b = 0; b < 4; ++b) ring.push_back(at(4, b));
  for (int a = 4; a > 0; --a) ring.push_back(at(a, 4));
  for (int b = 4; b > 0; --b) ring.push_back(at(0, b));
  const double ring_meniscus = 1e-3 * R * R, chain_meniscus = 5e-3 * R * R, island_meniscus = 7e-3 * R * R;
  for (std::size_t k = 0; k < ring.size(); ++k)
    s.add_bond(ring[k], ring[(k + 1) % ring.size()], ring_meniscus);
  const int left_middle = ring[14];  // (0, 4R)
  REQUIRE(norm(s.centres[left_middle] - Vec2{0, 4 * R}) < 1e-20);
  // a chain of two grains dangling inwards from the left side
  const int chain1 = s.add_grain({2 * R, 4 * R}), chain2 = s.add_grain({4 * R, 4 * R});
  s.add_bond(left_middle, chain1, chain_meniscus);
  s.add_bond(chain1, chain2, chain_meniscus);
  // a free pair of interpenetrating grains (centres 1.8R apart): an island of two
  const int island1 = s.add_grain({3 * R, 2 * R}), island2 = s.add_grain({4.8 * R, 2 * R});
  s.add_bond(island1, island2, island_meniscus);
  // a rattler inside the pore and one outside everything
  const int inside = s.add_grain({5.5 * R, 5.8 * R}, 0.8 * R);
  const int outside_grain = s.add_grain({20 * R, 0});
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  REQUIRE(net.closed_pore_count() == 1);
  const Pore& pore = net.pores[1];
  CHECK(pore.walk.size() == 16 + 4);  // the chain is walked out and back
  CHECK(std::count(pore.walk.begin(), pore.walk.end(), left_middle) == 2);
  REQUIRE(pore.island_walks.size() == 1);
  CHECK(same_cycle(pore.island_walks[0], {island1, island2}));
  CHECK(pore.rattlers == std::vector<int>{inside});
  CHECK(net.pores[net.exterior].rattlers == std::vector<int>{outside_grain});
  CHECK(pore.polygon_area == Approx(64 * R * R).epsilon(1e-12));  // chain and island enclose nothing
  // ring: 4 corners x 90 + 12 sides x 180 degrees = 7 discs; chain and island grains whole,
  // less the island's lens; the rattler whole
  const double lens = 2 * R * R * std::acos(0.9) - 0.9 * R * std::sqrt(4 * R * R - 1.8 * 1.8 * R * R);
  CHECK(disc_overlap_area(R, R, 1.8 * R) == Approx(lens).epsilon(1e-12));
  // a pair touching to rounding has no lens worth the name (an acos formula leaves 1e-8 R^2)
  CHECK(disc_overlap_area(R, R, 2 * R * (1 - 4e-16)) < 1e-20 * R * R);
  CHECK(disc_overlap_area(R, 0.5 * R, 0.2 * R) == Approx(disc(0.5 * R)).epsilon(1e-15));  // inside
  const double solid = 7 * disc(R) + 2 * disc(R) + 2 * disc(R) - lens + disc(0.8 * R);
  CHECK(pore.solid_area == Approx(solid).epsilon(1e-12));
  // ring menisci half inside; chain and island menisci wholly inside (the pore on both sides)
  const double menisci = 8 * ring_meniscus + 2 * chain_meniscus + island_meniscus;
  CHECK(pore.meniscus_area == Approx(menisci).epsilon(1e-12));
  CHECK(pore.free_area == Approx(64 * R * R - solid - menisci).epsilon(1e-12));
  for (int b = 16; b < 19; ++b) {
    CHECK(net.bond_pores[b][0] == 1);
    CHECK(net.bond_pores[b][1] == 1);
  }
  CHECK(net.bonds_of_pore(1).size() == 19);
  CHECK(net.bonds_of_pore(net.exterior).size() == 16);
  CHECK(net.bonds_of_particle(inside).size() == 0);
}

TEST_CASE("pores: two clusters side by side share one open region", "[pores]") {
  Packing s;
  const int left = s.add_ring(6, {-10 * R, 0});
  const int right = s.add_ring(6, {10 * R, 0});
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  REQUIRE(net.closed_pore_count() == 2);
  const Pore& outside = net.pores[net.exterior];
  REQUIRE(outside.island_walks.size() == 2);
  for (const Pore& pore : net.pores) {
    if (pore.open) continue;
    CHECK(pore.polygon_area == Approx(6 * std::sqrt(3.0) * R * R).epsilon(1e-12));
    const int first = pore.walk.front() < right ? left : right;
    const double centre_x = first == left ? -10 * R : 10 * R;
    CHECK(pore.centroid.x == Approx(centre_x).epsilon(1e-12));
  }
  for (const auto& sides : net.bond_pores) CHECK(sides[1] == net.exterior);
  CHECK(outside.solid_area == Approx(8 * disc(R)).epsilon(1e-12));
}

TEST_CASE("pores: a small ring nested in a big ring's pore is a hole of that pore", "[pores]") {
  // 18 touching grains around a hexagon of six, a rattler in the hexagon and one between the
  // rings; the same answer whichever cluster comes first in the grain numbering.
  for (bool big_first : {true, false}) {
    Packing s;
    int big = 0, small = 0;
    if (big_first) {
      big = s.add_ring(18, {0, 0});
      small = s.add_ring(6, {0, 0});
    } else {
      small = s.add_ring(6, {0, 0});
      big = s.add_ring(18, {0, 0});
    }
    const int central = s.add_grain({0, 0}, 0.5 * R);
    const int between = s.add_grain({3.9 * R, 0}, 0.5 * R);
    const PoreNetwork net = s.build();
    check_invariants(s, net);
    REQUIRE(net.closed_pore_count() == 2);
    const Pore* big_pore = nullptr;
    const Pore* small_pore = nullptr;
    for (const Pore& pore : net.pores) {
      if (pore.open) continue;
      (pore.walk.size() == 18 ? big_pore : small_pore) = &pore;
    }
    REQUIRE(big_pore != nullptr);
    REQUIRE(small_pore != nullptr);
    CHECK(big_pore->walk.front() >= big);
    CHECK(big_pore->walk.front() < big + 18);
    const double hexagon = 6 * std::sqrt(3.0) * R * R;
    const double big_polygon = regular_polygon_area(18, R / std::sin(pi / 18));
    CHECK(small_pore->polygon_area == Approx(hexagon).epsilon(1e-12));
    CHECK(small_pore->solid_area == Approx(2 * disc(R) + disc(0.5 * R)).epsilon(1e-12));
    CHECK(small_pore->rattlers == std::vector<int>{central});
    REQUIRE(big_pore->island_walks.size() == 1);
    CHECK(same_cycle(big_pore->island_walks[0],
                     {small + 5, small + 4, small + 3, small + 2, small + 1, small}));
    CHECK(big_pore->rattlers == std::vector<int>{between});
    CHECK(big_pore->polygon_area == Approx(big_polygon - hexagon).epsilon(1e-12));
    // 18 interior angles of 160 degrees = 8 discs; the hexagon shows 6 x 240 degrees = 4 discs
    CHECK(big_pore->solid_area == Approx(8 * disc(R) + 4 * disc(R) + disc(0.5 * R)).epsilon(1e-12));
    CHECK(norm(big_pore->centroid) < 1e-12 * R);
    CHECK(net.pores[net.exterior].island_walks.size() == 1);
    CHECK(net.pores[net.exterior].rattlers.empty());
    // the hexagon's bonds separate its own pore from the big pore, not from the exterior
    const int big_id = big_pore->id, small_id = small_pore->id;
    for (int b = 0; b < 6; ++b) {
      const auto& sides = net.bond_pores[(small == 0 ? 0 : 18) + b];
      CHECK(sides[0] == small_id);
      CHECK(sides[1] == big_id);
    }
  }
}

TEST_CASE("pores: on an irregular packing the pores tile the sample and conserve solid and water",
          "[pores]") {
  // A jittered triangular lattice (radii 0.8-1 R, centre spacing 2.2 R, jitter +-0.05 R: no two
  // discs overlap, no two bonds cross), all neighbour pairs bonded, then 35% of the bonds not on
  // the perimeter removed: pores merge, grains rattle, clusters come loose inside pores.
  std::mt19937 random(20020215u);
  auto uniform = [&]() { return static_cast<double>(random()) / 4294967296.0; };  // portable, [0, 1)
  const int rows = 12, columns = 14;
  Packing s;
  for (int a = 0; a < rows; ++a) {
    for (int b = 0; b < columns; ++b) {
      const Vec2 site{2.2 * R * (b + 0.5 * (a % 2)), 2.2 * R * std::sqrt(0.75) * a};
      const Vec2 jitter{0.1 * R * (uniform() - 0.5), 0.1 * R * (uniform() - 0.5)};
      s.add_grain(site + jitter, R * (0.8 + 0.2 * uniform()));
    }
  }
  auto id = [&](int a, int b) { return a * columns + b; };
  auto on_perimeter = [&](int a, int b) { return a == 0 || a == rows - 1 || b == 0 || b == columns - 1; };
  // Besides the random cuts, one grain loses all its bonds (a rattler) and a triangle of three
  // is cut loose (an island).
  const int rattler = id(5, 5);
  const std::vector<int> island{id(7, 8), id(7, 9), id(8, 9)};
  auto in_island = [&](int g) { return std::count(island.begin(), island.end(), g) == 1; };
  int removed = 0;
  for (int a = 0; a < rows; ++a) {
    for (int b = 0; b < columns; ++b) {
      // neighbours: right; up-left and up-right (rows alternate their half offset)
      std::vector<std::pair<int, int>> neighbours{{a, b + 1}};
      const int shift = a % 2;
      neighbours.emplace_back(a + 1, b - 1 + shift);
      neighbours.emplace_back(a + 1, b + shift);
      for (const auto& [na, nb] : neighbours) {
        if (na >= rows || nb < 0 || nb >= columns) continue;
        const int u = id(a, b), v = id(na, nb);
        bool keep = (on_perimeter(a, b) && on_perimeter(na, nb)) || (in_island(u) && in_island(v)) ||
                    uniform() >= 0.35;
        if (u == rattler || v == rattler || in_island(u) != in_island(v)) keep = false;
        if (!keep) {
          ++removed;
          continue;
        }
        const double meniscus = uniform() < 0.3 ? 0.0 : 0.05 * R * R * uniform();
        s.add_bond(u, v, meniscus);
      }
    }
  }
  REQUIRE(removed > 100);
  const PoreNetwork net = s.build();
  check_invariants(s, net);
  INFO("closed pores: " << net.closed_pore_count());
  REQUIRE(net.closed_pore_count() > 50);

  // Against boundary.cpp's outer walk: the same grains, walked the other way round.
  const Boundary boundary = outer_boundary(s.centres, s.bonds);
  const Pore& outside = net.pores[net.exterior];
  REQUIRE(outside.island_walks.size() == 1);
  std::vector<int> reversed(outside.island_walks[0].rbegin(), outside.island_walks[0].rend());
  CHECK(same_cycle(reversed, boundary.walk));
  // The closed pores tile the polygon, and its solid is theirs (boundary grains: the sectors
  // inside; every other grain whole, rattlers and loose clusters included).
  const BoundaryMeasures measures = measure_boundary(boundary, s.centres, s.radii, s.bonds);
  double polygon = 0.0, solid = 0.0, free_area = 0.0, water = 0.0;
  int rattlers = 0, islands = 0;
  for (const Pore& pore : net.pores) {
    if (pore.open) continue;
    CHECK(pore.free_area > 0.0);
    polygon += pore.polygon_area;
    solid += pore.solid_area;
    free_area += pore.free_area;
    water += pore.meniscus_area;
    rattlers += static_cast<int>(pore.rattlers.size());
    islands += static_cast<int>(pore.island_walks.size());
  }
  CHECK(polygon == Approx(boundary_area(boundary, s.centres)).epsilon(1e-10));
  CHECK(solid == Approx(measures.solid_area).epsilon(1e-10));
  CHECK(free_area + water == Approx(measures.area - measures.solid_area).epsilon(1e-10));
  INFO("rattlers " << rattlers << ", islands " << islands);
  CHECK(rattlers >= 1);
  CHECK(islands >= 1);

  // Bond order and orientation do not matter: reversed list, every pair flipped.
  Packing flipped = s;
  std::reverse(flipped.bonds.begin(), flipped.bonds.end());
  std::reverse(flipped.meniscus_area.begin(), flipped.meniscus_area.end());
  for (auto& bond : flipped.bonds) std::swap(bond.first, bond.second);
  const PoreNetwork again = flipped.build();
  check_invariants(flipped, again);
  REQUIRE(again.closed_pore_count() == net.closed_pore_count());
  auto sorted_areas = [](const PoreNetwork& network) {
    std::vector<double> areas;
    for (const Pore& pore : network.pores) areas.push_back(pore.free_area);
    std::sort(areas.begin(), areas.end());
    return areas;
  };
  const std::vector<double> a = sorted_areas(net), b = sorted_areas(again);
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(b[k] == Approx(a[k]).epsilon(1e-12).margin(1e-30));
  // bond 0 of s is the last of `flipped`, running the other way: its sides swap
  const std::size_t last = s.bonds.size() - 1;
  CHECK(net.pores[net.bond_pores[0][0]].free_area ==
        Approx(again.pores[again.bond_pores[last][1]].free_area).epsilon(1e-12));
  CHECK(net.pores[net.bond_pores[0][1]].free_area ==
        Approx(again.pores[again.bond_pores[last][0]].free_area).epsilon(1e-12));
}

TEST_CASE("pores: crossing bonds are flagged as not planar", "[pores]") {
  // two bonds crossing inside a square ring: not the bond graph of touching discs
  Packing s;
  for (Vec2 p : {Vec2{0, 0}, Vec2{2 * R, 0}, Vec2{2 * R, 2 * R}, Vec2{0, 2 * R}}) s.add_grain(p);
  for (int k = 0; k < 4; ++k) s.add_bond(k, (k + 1) % 4);
  s.add_bond(0, 2);
  s.add_bond(1, 3);
  CHECK_FALSE(s.build().planar);
}

TEST_CASE("pores: bad input is refused with a reason", "[pores]") {
  Packing s;
  s.add_ring(6, {0, 0});
  auto fails = [](Packing p) { CHECK_THROWS_AS(p.build(), std::invalid_argument); };
  Packing t = s;
  t.radii.pop_back();
  fails(t);
  t = s;
  t.meniscus_area.pop_back();
  fails(t);
  t = s;
  t.add_bond(0, 6);  // no grain 6
  fails(t);
  t = s;
  t.add_bond(2, 2);
  fails(t);
  t = s;
  t.add_bond(1, 0);  // (0, 1) again, reversed
  fails(t);
  t = s;
  const int twin = t.add_grain(t.centres[0]);
  t.add_bond(0, twin);
  fails(t);
  t = s;
  t.meniscus_area.clear();  // no water: allowed
  CHECK(t.build().pores[1].meniscus_area == 0.0);
}

TEST_CASE("pores: meniscus cross-section of a zero-contact-angle meniscus in closed form",
          "[pores][meniscus]") {
  // With theta = 0 the meridian circle touches each sphere on the line from its centre to the
  // arc's centre C, so the upper half is the triangle O1 O2 C less the three sectors at O1, O2
  // and C (plus half the solids' lens when they interpenetrate): an independent closed form.
  const double r1 = 20e-6, r2 = 15e-6;
  for (double gap : {2e-6, 0.0, -0.3e-6}) {
    for (double psi1 : {0.25, 0.5, 0.9}) {
      const double d = r1 + r2 + gap;
      const double rho =
          (r1 * r1 + d * d - 2 * r1 * d * std::cos(psi1) - r2 * r2) / (2 * (r2 - r1 + d * std::cos(psi1)));
      REQUIRE(rho > 0);
      const Vec2 c = (r1 + rho) * Vec2{std::cos(psi1), std::sin(psi1)};
      REQUIRE(norm(c - Vec2{d, 0}) == Approx(r2 + rho).epsilon(1e-12));
      const double psi2 = std::atan2(c.y, d - c.x);
      const double half = 0.5 * d * c.y - 0.5 * r1 * r1 * psi1 - 0.5 * r2 * r2 * psi2 -
                          0.5 * rho * rho * (pi - psi1 - psi2) + 0.5 * disc_overlap_area(r1, r2, d);
      INFO("gap " << gap << " psi1 " << psi1);
      CHECK(meniscus_cross_section_area(r1, r2, gap, psi1, psi2, rho) == Approx(2 * half).epsilon(1e-9));
    }
  }
}

TEST_CASE("pores: meniscus cross-section of a toroidal bridge with a contact angle, by grid count",
          "[pores][meniscus]") {
  // The bridge from the capillary library; its arc centre taken from the BridgeState
  // (x_c = neck_position, y_c = neck_radius + meridian_radius), independently of how the area
  // function places it. A point is water when it lies in the quadrilateral O1 O2 P2 P1, above
  // the axis, outside both discs and outside the meridian circle.
  capillary::PairGeometry geometry;
  geometry.r1 = 20e-6;
  geometry.r2 = 15e-6;
  geometry.gap = 1e-6;
  geometry.contact_angle = 0.3;
  const capillary::BridgeState bridge = capillary::toroidal_from_filling_angle(geometry, 0.6);
  const double d = geometry.centre_distance(), rho = bridge.meridian_radius;
  const Vec2 p1 = geometry.r1 * Vec2{std::cos(bridge.psi1), std::sin(bridge.psi1)};
  const Vec2 p2{d - geometry.r2 * std::cos(bridge.psi2), geometry.r2 * std::sin(bridge.psi2)};
  const Vec2 c{bridge.neck_position, bridge.neck_radius + rho};
  REQUIRE(norm(p1 - c) == Approx(rho).epsilon(1e-9));
  REQUIRE(norm(p2 - c) == Approx(rho).epsilon(1e-9));
  const Vec2 corners[4] = {{0, 0}, {d, 0}, p2, p1};
  auto is_water = [&](const Vec2& q) {
    for (int k = 0; k < 4; ++k) {
      if (cross(corners[(k + 1) % 4] - corners[k], q - corners[k]) < 0) return false;
    }
    return norm(q) > geometry.r1 && norm(q - Vec2{d, 0}) > geometry.r2 && norm(q - c) > rho;
  };
  const int cells = 2000;
  const double height = std::max(p1.y, p2.y), dx = d / cells, dy = height / cells;
  long water_cells = 0;
  for (int a = 0; a < cells; ++a) {
    for (int b = 0; b < cells; ++b) water_cells += is_water({(b + 0.5) * dx, (a + 0.5) * dy});
  }
  const double grid_area = 2 * static_cast<double>(water_cells) * dx * dy;
  const double area =
      meniscus_cross_section_area(geometry.r1, geometry.r2, geometry.gap, bridge.psi1, bridge.psi2, rho);
  CHECK(area == Approx(grid_area).epsilon(1e-3));
  CHECK(area > 0.0);
  CHECK_THROWS_AS(meniscus_cross_section_area(geometry.r1, geometry.r2, geometry.gap, bridge.psi1,
                                              bridge.psi2, 0.1 * norm(p2 - p1)),
                  std::invalid_argument);
}

TEST_CASE("pores: size histogram and the pore-size table", "[pores][io]") {
  const PoreSizeHistogram h = pore_size_histogram({1.0, 1.5, 2.5, 0.2}, 1.0);
  CHECK(h.counts == std::vector<int>{1, 2, 1});
  REQUIRE(h.fractions.size() == 3);
  CHECK(h.fractions[1] == Approx(0.5).epsilon(1e-15));
  CHECK(h.bin_centre(2) == Approx(2.5).epsilon(1e-15));
  CHECK(pore_size_histogram({}, 1.0).counts.empty());
  CHECK_THROWS_AS(pore_size_histogram({1.0}, 0.0), std::invalid_argument);

  Packing s;
  s.add_ring(6, {0, 0});
  s.add_ring(6, {10 * R, 0});
  const PoreNetwork net = s.build();
  REQUIRE(closed_pore_diameters(net).size() == 2);
  std::ostringstream out;
  write_pore_sizes_csv(out, net, {"test table\nsecond line"});
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  CHECK(line == "# test table");
  std::getline(in, line);
  CHECK(line == "# second line");
  std::getline(in, line);
  CHECK(line == "pore,equivalent_diameter,free_area,polygon_area,centroid_x,centroid_y,bounding_grains");
  int rows = 0;
  while (std::getline(in, line)) {
    const Pore& pore = net.pores[std::atoi(line.c_str())];
    const std::size_t comma = line.find(',');
    CHECK(std::strtod(line.c_str() + comma + 1, nullptr) == pore.equivalent_diameter);  // reads back exactly
    CHECK(line.substr(line.rfind(',') + 1) == "6");
    ++rows;
  }
  CHECK(rows == 2);
}
