#pragma once
// The sample's boundary (docs/theory/mechanics.md, "The boundary and the applied stress"): the
// polygon through the centres of the grains on the outer face of the bond graph (bonds: solid
// contacts and menisci), the tractions sigma . n L t it carries, and the measures read off it
// (area, porosity, extents).
#include <utility>
#include <vector>

#include "wetgrain/geometry/vec2.hpp"

namespace wetgrain {

struct Boundary {
  // The outer-face walk, counter-clockwise (interior on the left). A grain can appear more than
  // once (a chain dangling outwards is walked out and back); consecutive entries are bonded.
  std::vector<int> walk;
  std::vector<int> component;  // the grains of the bonded cluster that the walk encloses
  bool valid() const { return walk.size() >= 3; }
};

// The outer face of the largest connected component of the bond graph. Bonds are pairs (i, j);
// the graph is planar for touching discs (bridges cannot cross through grains). Returns an invalid
// (empty) boundary when no component of three or more grains exists.
Boundary outer_boundary(const std::vector<Vec2>& position, const std::vector<std::pair<int, int>>& bonds);

// Mean position of the walk's entries (a dangling grain counts once per visit): the sample's
// centre for radial measures and the boundary films' outward directions. Origin if empty.
Vec2 walk_centre(const Boundary& b, const std::vector<Vec2>& position);

// Shoelace area of the walk [m^2] (out-and-back chains add nothing).
double boundary_area(const Boundary& b, const std::vector<Vec2>& position);

// Adds to `force` the boundary tractions of the net stress diag(sigma_horizontal,
// sigma_vertical) (compression positive) over a sample of out-of-plane thickness t: each walk
// segment of length L and outward normal n carries -sigma n L t, half to each end grain.
void add_boundary_tractions(const Boundary& b, const std::vector<Vec2>& position,
                            double sigma_horizontal, double sigma_vertical, double thickness,
                            std::vector<Vec2>& force);

struct BoundaryMeasures {
  double area = 0.0;         // polygon area [m^2]
  double solid_area = 0.0;   // grain cross-sections inside it [m^2]
  double porosity = 0.0;     // 1 - solid/area
  double l11 = 0.0;          // vertical extent of the polygon [m]
  double l22 = 0.0;          // horizontal extent [m]
  int boundary_grains = 0;   // distinct grains on the walk
};

// Whether q lies inside the walk's polygon (even-odd rule; false for an invalid walk).
bool walk_contains(const Boundary& b, const std::vector<Vec2>& position, Vec2 q);

// Porosity n = 1 - A_solid/A, A_solid the union of the grains' cross-sections inside the polygon
// (docs/theory/mechanics.md, "Measures"): boundary grains contribute the sector of their disc
// inside the polygon (its interior angle), every other grain whose centre lies inside counts
// whole, and the lens of every overlapping pair in `pairs` is taken off once where both discs
// counted it (half of it for a bond on the boundary, whose outer half lies outside). Pairs that
// do not overlap cost nothing; `pairs` may hold every candidate pair (e.g. the contacts).
BoundaryMeasures measure_boundary(const Boundary& b, const std::vector<Vec2>& position,
                                  const std::vector<double>& radius,
                                  const std::vector<std::pair<int, int>>& pairs);

}  // namespace wetgrain
