// Radial deposition with rolling (include/wetgrain/model/deposition.hpp): the geometry of the
// placed discs checked from their positions alone.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "wetgrain/model/deposition.hpp"

using namespace wetgrain;

namespace {

constexpr double kEps = 1e-6;  // the default overlap_fraction

// Equal numbers of 15, 20 and 25 um radii in a random order.
std::vector<double> soil_radii(int n, unsigned seed) {
  std::vector<double> r;
  for (int i = 0; i < n; ++i) r.push_back((i % 3 == 0 ? 15e-6 : (i % 3 == 1 ? 20e-6 : 25e-6)));
  std::mt19937_64 g(seed);
  std::shuffle(r.begin(), r.end(), g);
  return r;
}

struct Run {
  std::vector<double> radii;
  DepositionResult res;
};

Run deposit(int n, unsigned seed) {
  Run run;
  run.radii = soil_radii(n, seed);
  std::mt19937_64 rng(seed + 1000);
  run.res = deposit_towards_centre(run.radii, rng);
  return run;
}

double contact_distance(const std::vector<double>& r, int i, int j) { return (r[i] + r[j]) * (1.0 - kEps); }

bool touching(const Run& run, int i, int j) {
  const double d = norm(run.res.centres[i] - run.res.centres[j]);
  return std::fabs(d - contact_distance(run.radii, i, j)) <= 1e-9 * (run.radii[i] + run.radii[j]);
}

// Does disc i rest on two earlier discs with g = -x/|x| in the cone of their contact normals?
bool stable_from_positions(const Run& run, int i) {
  const std::vector<Vec2>& x = run.res.centres;
  std::vector<int> sup;
  for (int m = 0; m < i; ++m) {
    if (touching(run, i, m)) sup.push_back(m);
  }
  const Vec2 g = (-1.0 / norm(x[i])) * x[i];
  for (std::size_t p = 0; p < sup.size(); ++p) {
    for (std::size_t q = p + 1; q < sup.size(); ++q) {
      const Vec2 nj = (1.0 / norm(x[sup[p]] - x[i])) * (x[sup[p]] - x[i]);
      const Vec2 nk = (1.0 / norm(x[sup[q]] - x[i])) * (x[sup[q]] - x[i]);
      const double det = cross(nj, nk);
      if (std::fabs(det) < 1e-12) continue;
      const double a = cross(g, nk) / det, b = cross(nj, g) / det;
      if (a >= -1e-9 && b >= -1e-9) return true;
    }
  }
  return false;
}

int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

TEST_CASE("deposited discs touch exactly and never overlap", "[deposition]") {
  const Run run = deposit(600, 1);
  const std::vector<Vec2>& x = run.res.centres;
  const std::vector<double>& r = run.radii;
  REQUIRE(x.size() == 600);
  // Every pair (600 discs: all of them, no cell list to trust).
  int worst_i = -1, worst_j = -1;
  double worst = 0.0;  // largest overlap beyond the allowed one, relative to r_i + r_j
  for (int i = 0; i < 600; ++i) {
    for (int j = i + 1; j < 600; ++j) {
      const double excess = (contact_distance(r, i, j) - norm(x[i] - x[j])) / (r[i] + r[j]);
      if (excess > worst) {
        worst = excess;
        worst_i = i;
        worst_j = j;
      }
    }
  }
  INFO("worst pair " << worst_i << ", " << worst_j);
  CHECK(worst <= 1e-12);
  REQUIRE(run.res.contacts.size() >= 2 * 600 - 5);
  CHECK(std::is_sorted(run.res.contacts.begin(), run.res.contacts.end()));
  CHECK(std::adjacent_find(run.res.contacts.begin(), run.res.contacts.end()) == run.res.contacts.end());
  for (const auto& c : run.res.contacts) {
    REQUIRE(c.first < c.second);
    const double d = norm(x[c.first] - x[c.second]);
    CHECK(std::fabs(d / contact_distance(r, c.first, c.second) - 1.0) <= 1e-12);
  }
}

TEST_CASE("every disc rests on earlier ones, nearly all stably on two, in one cluster", "[deposition]") {
  const Run run = deposit(600, 2);
  const int n = 600;
  std::vector<int> earlier(n, 0);
  for (const auto& c : run.res.contacts) earlier[c.second]++;
  for (int i = 1; i < n; ++i) {
    INFO("disc " << i);
    CHECK(earlier[i] >= 1);
    bool geometric = false;  // and that contact is real
    for (int m = 0; m < i && !geometric; ++m) geometric = touching(run, i, m);
    CHECK(geometric);
  }
  int not_stable = 0;
  for (int i = 2; i < n; ++i) not_stable += stable_from_positions(run, i) ? 0 : 1;
  // Measured: 1 of 598 (a disc that came straight down onto the disc at the origin).
  CHECK(not_stable <= (n - 2) / 20);
  CHECK(run.res.unstable == not_stable);
  CHECK(run.res.move_bound == 0);

  // One cluster through the listed contacts.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& c : run.res.contacts) parent[find(parent, c.first)] = find(parent, c.second);
  int clusters = 0;
  for (int i = 0; i < n; ++i) clusters += find(parent, i) == i ? 1 : 0;
  CHECK(clusters == 1);
}

TEST_CASE("deposition is deterministic for a seed and differs between seeds", "[deposition]") {
  const std::vector<double> r = soil_radii(300, 7);
  std::mt19937_64 a(11), b(11), c(12);
  const DepositionResult ra = deposit_towards_centre(r, a);
  const DepositionResult rb = deposit_towards_centre(r, b);
  const DepositionResult rc = deposit_towards_centre(r, c);
  bool same = true, differ = false;
  for (std::size_t i = 0; i < r.size(); ++i) {
    same = same && ra.centres[i].x == rb.centres[i].x && ra.centres[i].y == rb.centres[i].y;
    differ = differ || ra.centres[i].x != rc.centres[i].x || ra.centres[i].y != rc.centres[i].y;
  }
  CHECK(same);
  CHECK(ra.contacts == rb.contacts);
  CHECK(differ);
}

TEST_CASE("the central region is a dense random packing", "[deposition]") {
  const Run run = deposit(600, 3);
  const std::vector<Vec2>& x = run.res.centres;
  double extent = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) extent = std::max(extent, norm(x[i]) + run.radii[i]);
  const double R = 0.5 * extent;
  const double phi = area_fraction_within(x, run.radii, R);
  // Independent estimate: a 1000 x 1000 grid of points over the square around the circle.
  const int m = 1000;
  long inside = 0, covered = 0;
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const Vec2 p{R * (2.0 * (a + 0.5) / m - 1.0), R * (2.0 * (b + 0.5) / m - 1.0)};
      if (norm(p) > R) continue;
      ++inside;
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (norm2(p - x[i]) < run.radii[i] * run.radii[i]) {
          ++covered;
          break;
        }
      }
    }
  }
  const double phi_grid = static_cast<double>(covered) / static_cast<double>(inside);
  INFO("area fraction " << phi << " (grid " << phi_grid << ") inside R = " << R);
  CHECK(std::fabs(phi - phi_grid) < 0.005);
  // Measured 0.830 (seed 3): neither a dilute aggregate (~0.5) nor a crystal (0.907).
  CHECK(phi > 0.70);
  CHECK(phi < 0.88);
}

TEST_CASE("area_fraction_within: exact disc-circle intersection areas", "[deposition]") {
  const double pi = std::acos(-1.0);
  // A disc inside, one outside, one centred on the boundary with R >> r (half of it, nearly).
  CHECK(area_fraction_within({{0.5, 0.0}}, {0.25}, 1.0) == Approx(0.0625).epsilon(1e-14));
  CHECK(area_fraction_within({{2.0, 0.0}}, {0.5}, 1.0) == 0.0);
  // Two equal circles (r = R = 1) at distance 1: lens area 2 pi/3 - sqrt(3)/2.
  CHECK(area_fraction_within({{0.0, 1.0}}, {1.0}, 1.0) ==
        Approx((2.0 * pi / 3.0 - std::sqrt(3.0) / 2.0) / pi).epsilon(1e-13));
  // A disc larger than the circle and covering it.
  CHECK(area_fraction_within({{0.1, 0.0}}, {3.0}, 1.0) == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("a disc dropped onto two touching discs lands in the analytic notch", "[deposition]") {
  for (double eps : {0.0, kEps}) {
    // Two unit discs at (+-1, 0): the origin is their contact point. The notch above them is
    // where the third disc touches both: (0, sqrt((2(1 - eps))^2 - 1)), sqrt(3) for eps = 0.
    const double y = std::sqrt(4.0 * (1.0 - eps) * (1.0 - eps) - 1.0);
    const double pi = std::acos(-1.0);
    for (double deg : {90.0, 90.0001, 91.0, 100.0, 150.0, 170.0, 30.0}) {
      RadialDeposit dep(1.0, eps);
      dep.add_fixed({-1.0, 0.0}, 1.0);
      dep.add_fixed({1.0, 0.0}, 1.0);
      const RadialDeposit::Landing l = dep.drop(1.0, deg * pi / 180.0);
      INFO("theta " << deg << " deg, eps " << eps << ", moves " << l.moves);
      const Vec2 c = dep.centres()[2];
      CHECK(std::fabs(c.x) <= 1e-12);
      CHECK(std::fabs(c.y - y) <= 1e-12);
      CHECK(l.stable);
      CHECK(l.n_supports == 2);
      CHECK(std::min(l.supports[0], l.supports[1]) == 0);
      CHECK(std::max(l.supports[0], l.supports[1]) == 1);
      // Off the symmetry line it first touches one of them and then rolls (two moves at least).
      if (deg != 90.0) CHECK(l.moves >= 2);
      CHECK(std::fabs(norm(c - dep.centres()[0]) - 2.0 * (1.0 - eps)) <= 1e-12);
      CHECK(std::fabs(norm(c - dep.centres()[1]) - 2.0 * (1.0 - eps)) <= 1e-12);
    }
    // From below: the mirror notch.
    RadialDeposit dep(1.0, eps);
    dep.add_fixed({-1.0, 0.0}, 1.0);
    dep.add_fixed({1.0, 0.0}, 1.0);
    dep.drop(1.0, -pi / 2 + 0.2);
    CHECK(std::fabs(dep.centres()[2].x) <= 1e-12);
    CHECK(std::fabs(dep.centres()[2].y + y) <= 1e-12);
  }
}

TEST_CASE("a disc landing unstably on two supports rolls on the one that carries it", "[deposition]") {
  // A unit disc A at the origin and B on it at (2, 0). A unit disc coming in at 30 degrees first
  // touches B at (3, sqrt 3) and rolls on B over its top towards A. A small fixed disc C (radius
  // 0.2) stands in the way in the gap above A and B: the newcomer meets it at B-angle 100 degrees,
  // where g points at 230 degrees, the normal to B at 280 and the normal to C at 235: g is
  // outside their cone, on C's side. So C carries it: it rolls on C, away from B, down to A, and
  // rests on A and C (g along A's normal: stable).
  const double pi = std::acos(-1.0);
  const double deg = pi / 180.0;
  const Vec2 P{2.0 + 2.0 * std::cos(100 * deg), 2.0 * std::sin(100 * deg)};
  const Vec2 C = P + 1.2 * Vec2{std::cos(235 * deg), std::sin(235 * deg)};
  RadialDeposit dep(1.0, 0.0);
  dep.add_fixed({0.0, 0.0}, 1.0);
  dep.add_fixed({2.0, 0.0}, 1.0);
  dep.add_fixed(C, 0.2);
  const RadialDeposit::Landing l = dep.drop(1.0, 30 * deg);
  const Vec2 x = dep.centres()[3];
  INFO("moves " << l.moves << ", at (" << x.x << ", " << x.y << ")");
  CHECK(l.stable);
  CHECK(l.moves == 3);  // fall onto B, roll on B into C, roll on C into A
  CHECK(std::min(l.supports[0], l.supports[1]) == 0);
  CHECK(std::max(l.supports[0], l.supports[1]) == 2);
  // Where the circles |x| = 2 and |x - C| = 1.2 meet, on the side away from B.
  const double D = norm(C);
  const double a = (D * D + 4.0 - 1.44) / (2.0 * D), h = std::sqrt(4.0 - a * a);
  const Vec2 u = (1.0 / D) * C;
  const Vec2 expected = a * u + h * perp(u);  // the left one (cross(C, x) > 0)
  CHECK(std::fabs(x.x - expected.x) <= 1e-12);
  CHECK(std::fabs(x.y - expected.y) <= 1e-12);
  CHECK(norm(x - Vec2{2.0, 0.0}) > 2.0);
}

TEST_CASE("a disc that rolls off its support falls on towards the centre", "[deposition]") {
  // A unit disc A at the origin and a lone unit disc B at (5, 0). A unit disc coming in at 10
  // degrees meets B and rolls on it over its top towards the origin until its support is lost,
  // where the radial line is tangent to the rolling circle: cos = -2/5 from B's direction, at
  // (5 - 0.8, 2 sqrt(0.84)). It falls from there along that line onto A: 2 (sqrt(0.84), 0.4). On
  // the disc at the origin alone g is the contact normal: it stays, on one support.
  RadialDeposit dep(1.0, 0.0);
  dep.add_fixed({0.0, 0.0}, 1.0);
  dep.add_fixed({5.0, 0.0}, 1.0);
  const RadialDeposit::Landing l = dep.drop(1.0, std::acos(-1.0) / 18.0);
  const Vec2 x = dep.centres()[2];
  INFO("moves " << l.moves << ", at (" << x.x << ", " << x.y << ")");
  CHECK(l.moves == 3);  // fall onto B, roll off B, fall onto A
  CHECK(l.n_supports == 1);
  CHECK(l.supports[0] == 0);
  CHECK_FALSE(l.stable);
  CHECK(std::fabs(x.x - 2.0 * std::sqrt(0.84)) <= 1e-12);
  CHECK(std::fabs(x.y - 0.8) <= 1e-12);

  // With one move allowed it stays where it first touched B, and says so.
  RadialDeposit bounded(1.0, 0.0, 1);
  bounded.add_fixed({0.0, 0.0}, 1.0);
  bounded.add_fixed({5.0, 0.0}, 1.0);
  const RadialDeposit::Landing b = bounded.drop(1.0, std::acos(-1.0) / 18.0);
  CHECK(b.move_bound);
  CHECK(b.moves == 1);
  CHECK(b.n_supports == 1);
  CHECK(b.supports[0] == 1);
  CHECK(std::fabs(norm(bounded.centres()[2] - Vec2{5.0, 0.0}) - 2.0) <= 1e-12);
}

TEST_CASE("deposit_towards_centre rejects a non-positive radius by index and value", "[deposition]") {
  std::mt19937_64 rng(1);
  std::string what;
  try {
    deposit_towards_centre({1e-5, 2e-5, -3e-5}, rng);
  } catch (const std::invalid_argument& e) {
    what = e.what();
  }
  CHECK(what.find("radius 2") != std::string::npos);
  CHECK(what.find("-3e-05") != std::string::npos);
  CHECK_THROWS_AS(deposit_towards_centre({1e-5, 0.0}, rng), std::invalid_argument);
  CHECK_THROWS_AS(deposit_towards_centre({1e-5, std::nan("")}, rng), std::invalid_argument);
  CHECK(deposit_towards_centre({}, rng).centres.empty());
}

TEST_CASE("10 000 discs deposit in a few seconds", "[deposition]") {
  const std::vector<double> r = soil_radii(10000, 5);
  std::mt19937_64 rng(6);
  const auto t0 = std::chrono::steady_clock::now();
  const DepositionResult res = deposit_towards_centre(r, rng);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO("10 000 discs: " << s << " s, unstable " << res.unstable << ", move bound " << res.move_bound);
  CHECK(res.centres.size() == 10000);
  CHECK(res.unstable <= 500);
  CHECK(s < 5.0);
}
