#include "wetgrain/geometry/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetgrain/geometry/pore_network.hpp"
#include "wetgrain/physics/constants.hpp"

namespace wetgrain {

namespace {

constexpr double two_pi = 2.0 * constants::pi;

// Angle of direction d in [0, 2 pi).
double direction_angle(const Vec2& d) {
  double a = std::atan2(d.y, d.x);
  return a < 0.0 ? a + two_pi : a;
}

// Counter-clockwise rotation from angle a to angle b, in (0, 2 pi].
double ccw_from(double a, double b) {
  double d = b - a;
  while (d <= 0.0) d += two_pi;
  while (d > two_pi) d -= two_pi;
  return d;
}

}  // namespace

Boundary outer_boundary(const std::vector<Vec2>& position, const std::vector<std::pair<int, int>>& bonds) {
  const int n = static_cast<int>(position.size());
  std::vector<std::vector<int>> adjacent(n);
  for (const auto& [i, j] : bonds) {
    adjacent[i].push_back(j);
    adjacent[j].push_back(i);
  }
  // Largest connected component (ties: the one with the smallest grain id, for determinism).
  std::vector<int> label(n, -1);
  int best_label = -1;
  std::size_t best_size = 0;
  std::vector<std::vector<int>> components;
  for (int s = 0; s < n; ++s) {
    if (label[s] >= 0 || adjacent[s].empty()) continue;
    std::vector<int> members{s};
    label[s] = static_cast<int>(components.size());
    for (std::size_t k = 0; k < members.size(); ++k) {
      for (int m : adjacent[members[k]]) {
        if (label[m] < 0) {
          label[m] = label[s];
          members.push_back(m);
        }
      }
    }
    if (members.size() > best_size) {
      best_size = members.size();
      best_label = label[s];
    }
    components.push_back(std::move(members));
  }
  Boundary b;
  if (best_label < 0 || best_size < 3) return b;
  b.component = components[best_label];
  std::sort(b.component.begin(), b.component.end());
  // Start at the lowest grain of the component (then leftmost), arriving "from below".
  int start = b.component.front();
  for (int k : b.component) {
    if (position[k].y < position[start].y ||
        (position[k].y == position[start].y && position[k].x < position[start].x)) {
      start = k;
    }
  }
  // Walk the outer face: at v, arriving from u, leave along the first bond counter-clockwise from
  // the direction back to u. From the lowest vertex, "back" points straight down.
  auto next_from = [&](int v, double back_angle, int exclude_if_alternatives) {
    int best = -1;
    double best_turn = std::numeric_limits<double>::infinity();
    for (int w : adjacent[v]) {
      double turn = ccw_from(back_angle, direction_angle(position[w] - position[v]));
      if (w == exclude_if_alternatives && adjacent[v].size() > 1) turn = two_pi;  // back only if forced
      if (turn < best_turn || (turn == best_turn && w < best)) {
        best_turn = turn;
        best = w;
      }
    }
    return best;
  };
  const int first = next_from(start, 1.5 * constants::pi, -1);
  int u = start, v = first;
  b.walk.push_back(start);
  const std::size_t max_steps = 2 * bonds.size() + 4;
  for (std::size_t step = 0; step < max_steps; ++step) {
    const int w = next_from(v, direction_angle(position[u] - position[v]), u);
    if (v == start && w == first) break;  // the walk has closed
    b.walk.push_back(v);
    u = v;
    v = w;
  }
  return b;
}

Vec2 walk_centre(const Boundary& b, const std::vector<Vec2>& position) {
  Vec2 centre;
  for (int g : b.walk) centre += position[g];
  if (!b.walk.empty()) centre *= 1.0 / static_cast<double>(b.walk.size());
  return centre;
}

double boundary_area(const Boundary& b, const std::vector<Vec2>& position) {
  double twice = 0.0;
  const std::size_t m = b.walk.size();
  for (std::size_t k = 0; k < m; ++k) {
    twice += cross(position[b.walk[k]], position[b.walk[(k + 1) % m]]);
  }
  return 0.5 * twice;
}

void add_boundary_tractions(const Boundary& b, const std::vector<Vec2>& position,
                            double sigma_horizontal, double sigma_vertical, double thickness,
                            std::vector<Vec2>& force) {
  const std::size_t m = b.walk.size();
  if (m < 3) return;
  for (std::size_t k = 0; k < m; ++k) {
    const int a = b.walk[k], c = b.walk[(k + 1) % m];
    const Vec2 e = position[c] - position[a];
    // Outward normal times length: the right-hand normal of a counter-clockwise walk.
    const Vec2 n_len{e.y, -e.x};
    const Vec2 traction{-sigma_horizontal * n_len.x * thickness, -sigma_vertical * n_len.y * thickness};
    force[a] += 0.5 * traction;
    force[c] += 0.5 * traction;
  }
}

bool walk_contains(const Boundary& b, const std::vector<Vec2>& position, Vec2 q) {
  const std::size_t m = b.walk.size();
  bool inside = false;
  for (std::size_t k = 0, l = m - 1; m >= 3 && k < m; l = k++) {
    const Vec2 a = position[b.walk[k]], c = position[b.walk[l]];
    if ((a.y > q.y) != (c.y > q.y) && q.x < (c.x - a.x) * (q.y - a.y) / (c.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

BoundaryMeasures measure_boundary(const Boundary& b, const std::vector<Vec2>& position,
                                  const std::vector<double>& radius,
                                  const std::vector<std::pair<int, int>>& pairs) {
  BoundaryMeasures out;
  const std::size_t m = b.walk.size();
  if (m < 3) return out;
  out.area = boundary_area(b, position);
  std::vector<char> on_walk(position.size(), 0);
  // At each visit the walk turns from the direction back to prev, counter-clockwise, to the
  // direction to next: that wedge belongs to the exterior face. The interior angle at a grain is
  // what its visits leave of the full turn (zero at the tip of a dangling chain, and right at a
  // grain visited twice).
  std::vector<double> exterior(position.size(), 0.0);
  // How often the walk runs along each bond: once for a bond on the boundary, twice for a bond of
  // a chain dangling outwards (walked out and back), never for a bond inside.
  std::vector<std::pair<int, int>> walked;
  walked.reserve(m);
  double xmin = position[b.walk[0]].x, xmax = xmin, ymin = position[b.walk[0]].y, ymax = ymin;
  for (std::size_t k = 0; k < m; ++k) {
    const int v = b.walk[k];
    const int prev = b.walk[(k + m - 1) % m], next = b.walk[(k + 1) % m];
    exterior[v] += prev == next ? two_pi
                                : ccw_from(direction_angle(position[prev] - position[v]),
                                           direction_angle(position[next] - position[v]));
    walked.emplace_back(std::min(v, next), std::max(v, next));
    if (!on_walk[v]) ++out.boundary_grains;
    on_walk[v] = 1;
    xmin = std::min(xmin, position[v].x);
    xmax = std::max(xmax, position[v].x);
    ymin = std::min(ymin, position[v].y);
    ymax = std::max(ymax, position[v].y);
  }
  std::sort(walked.begin(), walked.end());
  std::vector<char> counted(position.size(), 0);
  for (std::size_t g = 0; g < position.size(); ++g) {
    if (on_walk[g]) {
      counted[g] = 1;
      out.solid_area += 0.5 * radius[g] * radius[g] * std::max(0.0, two_pi - exterior[g]);
    }
  }
  // Every other grain whose centre lies inside the polygon (even-odd rule) counts whole.
  for (std::size_t g = 0; g < position.size(); ++g) {
    if (on_walk[g]) continue;
    if (walk_contains(b, position, position[g])) {
      counted[g] = 1;
      out.solid_area += constants::pi * radius[g] * radius[g];
    }
  }
  // Each overlap lens once: both discs counted it where both count. The bond line halves the
  // lens, and each half lies inside unless the walk runs along that side of the bond.
  for (const auto& [i, j] : pairs) {
    if (!counted[i] || !counted[j]) continue;
    const double lens = disc_overlap_area(radius[i], radius[j], norm(position[j] - position[i]));
    if (!(lens > 0.0)) continue;
    const auto key = std::make_pair(std::min(i, j), std::max(i, j));
    const auto run = std::equal_range(walked.begin(), walked.end(), key);
    const double sides_outside = static_cast<double>(std::distance(run.first, run.second));
    out.solid_area -= lens * std::max(0.0, 1.0 - 0.5 * sides_outside);
  }
  out.porosity = 1.0 - out.solid_area / out.area;
  out.l11 = ymax - ymin;
  out.l22 = xmax - xmin;
  return out;
}

}  // namespace wetgrain
