// The outer-face boundary, its tractions and the porosity measure on hand-built configurations.
#include <catch2/catch.hpp>

#include <cmath>

#include "wetgrain/geometry/boundary.hpp"
#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/physics/constants.hpp"

using namespace wetgrain;
using wetgrain::constants::pi;

namespace {
// n x n square lattice of touching discs of radius r, bonds between lattice neighbours.
void lattice(int n, double r, std::vector<Vec2>& x, std::vector<std::pair<int, int>>& bonds,
             bool diagonals = false) {
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) x.push_back({2 * r * b, 2 * r * a});
  }
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const int k = a * n + b;
      if (b + 1 < n) bonds.emplace_back(k, k + 1);
      if (a + 1 < n) bonds.emplace_back(k, k + n);
      if (diagonals && a + 1 < n && b + 1 < n) bonds.emplace_back(k, k + n + 1);
    }
  }
}
}  // namespace

TEST_CASE("square lattice: walk, area and porosity 1 - pi/4", "[boundary]") {
  const double r = 20e-6;
  for (bool diagonals : {false, true}) {
    std::vector<Vec2> x;
    std::vector<std::pair<int, int>> bonds;
    lattice(3, r, x, bonds, diagonals);
    const Boundary b = outer_boundary(x, bonds);
    REQUIRE(b.walk.size() == 8);  // the eight outer grains, centre excluded
    CHECK(boundary_area(b, x) == Approx(16 * r * r).epsilon(1e-12));  // counter-clockwise: positive
    const std::vector<double> radius(x.size(), r);
    const BoundaryMeasures m = measure_boundary(b, x, radius, bonds);
    CHECK(m.porosity == Approx(1 - pi / 4).epsilon(1e-12));
    CHECK(m.l11 == Approx(4 * r).epsilon(1e-12));
    CHECK(m.l22 == Approx(4 * r).epsilon(1e-12));
    CHECK(m.boundary_grains == 8);
  }
}

TEST_CASE("a dangling chain is walked out and back and adds no area", "[boundary]") {
  const double r = 20e-6;
  std::vector<Vec2> x;
  std::vector<std::pair<int, int>> bonds;
  lattice(3, r, x, bonds);
  x.push_back({4 * r + 2 * r, 2 * r});  // sticks out of the right side's middle grain (5)
  bonds.emplace_back(5, 9);
  x.push_back({-30 * r, 0});  // a rattler far away: not in the walk
  const Boundary b = outer_boundary(x, bonds);
  CHECK(b.walk.size() == 10);
  CHECK(boundary_area(b, x) == Approx(16 * r * r).epsilon(1e-12));
  const std::vector<double> radius(x.size(), r);
  // The dangling grain's sector angle is zero; grain 5 gets its half disc from its two visits.
  CHECK(measure_boundary(b, x, radius, bonds).porosity == Approx(1 - pi / 4).epsilon(1e-12));
}

TEST_CASE("porosity counts each overlap lens once: a squeezed square lattice", "[boundary]") {
  // Spacing a = 1.9 r: every bond's discs overlap by 5 % of a diameter. The polygon through the
  // outer centres holds four unit cells, each with one disc's area less two lenses (its right and
  // upper bonds), so n = 1 - (pi r^2 - 2 L) / a^2 exactly: the sectors and halves of the boundary
  // grains and bonds add up to whole cells.
  const double r = 20e-6, a = 1.9 * r;
  std::vector<Vec2> x;
  std::vector<std::pair<int, int>> bonds;
  lattice(3, r, x, bonds);
  for (Vec2& p : x) p *= 0.95;  // lattice() spaces the centres 2r apart
  const Boundary b = outer_boundary(x, bonds);
  const std::vector<double> radius(x.size(), r);
  const double lens = disc_overlap_area(r, r, a);
  REQUIRE(lens > 0.01 * r * r);
  const BoundaryMeasures m = measure_boundary(b, x, radius, bonds);
  CHECK(m.porosity == Approx(1.0 - (pi * r * r - 2.0 * lens) / (a * a)).epsilon(1e-12));
  // Without the pairs every lens counts twice: the porosity is lower by 8 lenses over the area.
  const BoundaryMeasures twice = measure_boundary(b, x, radius, {});
  CHECK(m.porosity - twice.porosity == Approx(8.0 * lens / (4.0 * a * a)).epsilon(1e-10));
  // A chain dangling outwards: its bond is walked out and back, and its lens lies outside.
  x.push_back(x[5] + Vec2{a, 0.0});
  bonds.emplace_back(5, 9);
  const std::vector<double> radius10(x.size(), r);
  const Boundary dangling = outer_boundary(x, bonds);
  REQUIRE(dangling.walk.size() == 10);
  CHECK(measure_boundary(dangling, x, radius10, bonds).porosity == Approx(m.porosity).epsilon(1e-12));
}

TEST_CASE("boundary tractions: no net force, and their virial is -sigma A t", "[boundary]") {
  const double r = 20e-6, t = 40e-6, sh = 3e3, sv = 7e3;
  std::vector<Vec2> x;
  std::vector<std::pair<int, int>> bonds;
  lattice(5, r, x, bonds);
  for (Vec2& p : x) p += Vec2{1e-6 * std::sin(7 * p.y / r), 1e-6 * std::cos(5 * p.x / r)};  // irregular
  const Boundary b = outer_boundary(x, bonds);
  std::vector<Vec2> f(x.size());
  add_boundary_tractions(b, x, sh, sv, t, f);
  Vec2 total;
  double vxx = 0, vyy = 0, vxy = 0, vyx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    total += f[k];
    vxx += f[k].x * x[k].x;
    vyy += f[k].y * x[k].y;
    vxy += f[k].x * x[k].y;
    vyx += f[k].y * x[k].x;
  }
  const double area = boundary_area(b, x), scale = sv * 8 * r * t;
  CHECK(norm(total) < 1e-12 * scale);
  // sum F (x) x = -sigma A t exactly for a closed polygon (midpoint rule is exact on segments)
  CHECK(vxx == Approx(-sh * area * t).epsilon(1e-12));
  CHECK(vyy == Approx(-sv * area * t).epsilon(1e-12));
  CHECK(std::fabs(vxy) < 1e-12 * sv * area * t);
  CHECK(std::fabs(vyx) < 1e-12 * sv * area * t);
  // and it pushes inwards: the top grains are pushed down
  CHECK(f[22].y < 0);
}
