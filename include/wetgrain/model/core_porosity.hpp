#pragma once
// The porosity of the sample's core: the void fraction inside a circle about the grains' median
// centre (coordinate-wise), of radius fraction x R_s, R_s = sqrt(2) x the median distance of the
// grain centres from it (the radius of a uniformly filled disc with that median). Unlike the porosity of the
// boundary polygon (measure_boundary), it does not jump when grains join or leave the bonded
// cluster whose outer face is the boundary (as when flooding submerges boundary menisci).
#include "wetgrain/model/particles.hpp"

namespace wetgrain {

// fraction in (0, 1]; -> porosity in [0, 1] (1 without grains).
double core_porosity(const Particles& particles, double fraction = 0.6);

}  // namespace wetgrain
