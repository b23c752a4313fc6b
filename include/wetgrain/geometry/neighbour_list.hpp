#pragma once
// Verlet neighbour list built with a cell list in O(N): every pair whose surfaces are closer than
// `reach` + `skin`. Valid until some grain has moved more than skin/2 since the build (then two
// grains can have closed the skin between them): `expired()` tells.
#include <utility>
#include <vector>

#include "wetgrain/geometry/vec2.hpp"

namespace wetgrain {

class NeighbourList {
 public:
  // reach: the largest surface gap at which two grains interact (e.g. the meniscus rupture
  // distance); skin: the extra margin that lets the list live for several steps.
  void build(const std::vector<Vec2>& position, const std::vector<double>& radius, double reach,
             double skin);
  bool expired(const std::vector<Vec2>& position) const;
  // Pairs (i, j), i < j, sorted lexicographically.
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  int builds() const { return builds_; }
  double reach() const { return reach_; }
  double skin() const { return skin_; }
  // For checkpoints: the positions at the last build, and the whole list put back as it was.
  const std::vector<Vec2>& reference() const { return reference_; }
  void restore(std::vector<std::pair<int, int>> pairs, std::vector<Vec2> reference, double reach, double skin,
               int builds) {
    pairs_ = std::move(pairs);
    reference_ = std::move(reference);
    reach_ = reach;
    skin_ = skin;
    builds_ = builds;
  }

 private:
  std::vector<std::pair<int, int>> pairs_;
  std::vector<Vec2> reference_;  // positions at the last build
  double reach_ = 0.0, skin_ = 0.0;
  int builds_ = 0;
};

}  // namespace wetgrain
