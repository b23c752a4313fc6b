#include "wetgrain/model/core_porosity.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "wetgrain/geometry/pore_network.hpp"

namespace wetgrain {

double core_porosity(const Particles& p, const std::vector<std::pair<int, int>>& overlapping, double fraction) {
  const std::size_t n = p.size();
  if (n == 0) return 1.0;
  // The centre: the coordinate-wise median of the grain centres (a rattler far out moves it not).
  std::vector<double> xs(n), ys(n);
  for (std::size_t k = 0; k < n; ++k) {
    xs[k] = p.position[k].x;
    ys[k] = p.position[k].y;
  }
  const auto middle = static_cast<long>(n / 2);
  std::nth_element(xs.begin(), xs.begin() + middle, xs.end());
  std::nth_element(ys.begin(), ys.begin() + middle, ys.end());
  const Vec2 centre{xs[n / 2], ys[n / 2]};
  std::vector<double> distance(n);
  for (std::size_t k = 0; k < n; ++k) distance[k] = norm(p.position[k] - centre);
  std::vector<double> sorted = distance;
  std::nth_element(sorted.begin(), sorted.begin() + middle, sorted.end());
  const double radius = fraction * std::sqrt(2.0) * sorted[n / 2];
  if (!(radius > 0.0)) return 1.0;
  double solid = 0.0;
  for (std::size_t k = 0; k < n; ++k) solid += disc_overlap_area(radius, p.radius[k], distance[k]);
  for (const auto& [i, j] : overlapping) {
    const Vec2 branch = p.position[j] - p.position[i];
    const double d = norm(branch);
    if (!(d > 0.0) || !(d < p.radius[i] + p.radius[j])) continue;
    // The chord's midpoint: where the radical line crosses the line of centres.
    const double to_chord = (d * d + p.radius[i] * p.radius[i] - p.radius[j] * p.radius[j]) / (2.0 * d);
    const Vec2 chord_middle = p.position[i] + (to_chord / d) * branch;
    if (norm(chord_middle - centre) < radius) solid -= disc_overlap_area(p.radius[i], p.radius[j], d);
  }
  return 1.0 - solid / (constants::pi * radius * radius);
}

}  // namespace wetgrain
