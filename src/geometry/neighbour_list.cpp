#include "wetgrain/geometry/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wetgrain {

void NeighbourList::build(const std::vector<Vec2>& position, const std::vector<double>& radius,
                          double reach, double skin) {
  const int n = static_cast<int>(position.size());
  reach_ = reach;
  skin_ = skin;
  ++builds_;
  reference_ = position;
  pairs_.clear();
  if (n < 2) return;
  double rmax = 0.0;
  Vec2 lo = position[0], hi = position[0];
  for (int i = 0; i < n; ++i) {
    rmax = std::max(rmax, radius[i]);
    lo.x = std::min(lo.x, position[i].x);
    lo.y = std::min(lo.y, position[i].y);
    hi.x = std::max(hi.x, position[i].x);
    hi.y = std::max(hi.y, position[i].y);
  }
  // A cell as wide as the longest possible interacting centre distance: neighbours are then in
  // the 3x3 block of cells around a grain's own.
  const double cell = 2.0 * rmax + reach + skin;
  if (!(cell > 0.0) || !std::isfinite(cell)) throw std::invalid_argument("neighbour list: bad cell size");
  const int nx = std::max(1, static_cast<int>((hi.x - lo.x) / cell) + 1);
  const int ny = std::max(1, static_cast<int>((hi.y - lo.y) / cell) + 1);
  if (static_cast<double>(nx) * ny > 64.0 * n + 1024.0) {
    throw std::runtime_error("neighbour list: grains spread over too large an area (a grain has flown away)");
  }
  // Counting sort of grains into cells (CSR layout): deterministic order, no allocation per cell.
  std::vector<int> cell_of(n), start(static_cast<std::size_t>(nx) * ny + 1, 0), members(n);
  for (int i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>((position[i].x - lo.x) / cell));
    const int cy = std::min(ny - 1, static_cast<int>((position[i].y - lo.y) / cell));
    cell_of[i] = cy * nx + cx;
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i) members[fill[cell_of[i]]++] = i;
  for (int i = 0; i < n; ++i) {
    const int cx = cell_of[i] % nx, cy = cell_of[i] / nx;
    for (int dy = -1; dy <= 1; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= ny) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= nx) continue;
        const int c = y * nx + x;
        for (int k = start[c]; k < start[c + 1]; ++k) {
          const int j = members[k];
          if (j <= i) continue;
          const double limit = radius[i] + radius[j] + reach + skin;
          if (norm2(position[j] - position[i]) < limit * limit) pairs_.emplace_back(i, j);
        }
      }
    }
  }
  std::sort(pairs_.begin(), pairs_.end());
}

bool NeighbourList::expired(const std::vector<Vec2>& position) const {
  if (reference_.size() != position.size()) return true;
  const double limit = 0.25 * skin_ * skin_;  // (skin/2)^2
  for (std::size_t i = 0; i < position.size(); ++i) {
    if (norm2(position[i] - reference_[i]) > limit) return true;
  }
  return false;
}

}  // namespace wetgrain
