#pragma once
// The porosity of the sample's core: the void fraction inside a circle about the grains' median
// centre (coordinate-wise), of radius fraction x R_s, R_s = sqrt(2) x the median distance of the
// grain centres from it (the radius of a uniformly filled disc with that median). Unlike the porosity of the
// boundary polygon (measure_boundary), it does not jump when grains join or leave the bonded
// cluster whose outer face is the boundary (as when flooding submerges boundary menisci).
//
// Each overlap lens of a pair in `overlapping` counts once: it is taken off where its centre (the
// midpoint of its chord) lies inside the circle. That is exact for every lens wholly inside or
// outside; a lens cut by the circle (a few of the ~100 on its rim, each ~1e-3 of a grain's
// area) is taken off whole or not at all, an error that averages out along the rim.
#include <utility>
#include <vector>

#include "wetgrain/model/particles.hpp"

namespace wetgrain {

// fraction in (0, 1]; -> porosity in [0, 1] (1 without grains).
double core_porosity(const Particles& particles, const std::vector<std::pair<int, int>>& overlapping,
                     double fraction = 0.6);

}  // namespace wetgrain
