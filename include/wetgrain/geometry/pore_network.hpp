#pragma once
// The pore network (docs/theory/pores.md, "Decision: faces of the bond graph"): the voids of the
// 2D arrangement as the faces of the planar bond graph (bonds: solid contacts and menisci), with
// their areas, centroids and sizes, and the paper's three connectivity matrices (particle ->
// menisci, pore -> menisci, meniscus -> 2 particles + 2 pores) as compressed sparse rows.
//
// Every bounded face of the bond graph is a closed pore; the unbounded face, together with every
// region reached from it through a gap that no bond closes, is the single open region (the
// exterior). A pure geometry library: centres, radii and bonds in, pores out.
#include <array>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "wetgrain/geometry/vec2.hpp"

namespace wetgrain {

// One row of a compressed-sparse-row table, iterable: for (int bond : network.bonds_of_pore(p)).
struct IndexRange {
  const int* first = nullptr;
  const int* last = nullptr;
  const int* begin() const { return first; }
  const int* end() const { return last; }
  int size() const { return static_cast<int>(last - first); }
  bool contains(int value) const;
};

// Compressed sparse rows: row r holds entries[offsets[r] .. offsets[r + 1]).
struct SparseRows {
  std::vector<int> offsets{0};
  std::vector<int> entries;
  int rows() const { return static_cast<int>(offsets.size()) - 1; }
  IndexRange row(int r) const { return {entries.data() + offsets[r], entries.data() + offsets[r + 1]}; }
};

struct Pore {
  int id = 0;         // index in PoreNetwork::pores
  bool open = false;  // true only for the exterior
  // Grain ids around the pore's outer contour, counter-clockwise (the pore on the left); a chain
  // dangling into the pore is walked out and back, so a grain can appear more than once. Empty
  // for the exterior, which has no outer contour.
  std::vector<int> walk;
  // The outer contours of the bonded clusters that sit inside the pore (for the exterior: every
  // cluster not enclosed by another one), each clockwise so that the pore is again on the left.
  std::vector<std::vector<int>> island_walks;
  // Unbonded grains (rattlers) whose centre lies in the pore; their discs are not free area.
  std::vector<int> rattlers;
  // Area enclosed by the contour minus the areas enclosed by the islands [m^2]. 0 for the exterior.
  double polygon_area = 0.0;
  // Solid inside the polygon [m^2]: the sector of each bounding grain's disc that faces the pore
  // (the pore's wedge at that grain), whole rattlers, less the halves of solid overlap lenses
  // that two sectors would otherwise count twice. For the exterior: the solid facing it.
  double solid_area = 0.0;
  // In-plane cross-sections of the menisci inside the pore [m^2]: half of each bordering
  // meniscus (all of it for a meniscus the pore borders on both sides). For the exterior too.
  double meniscus_area = 0.0;
  // polygon_area - solid_area - meniscus_area [m^2]: the paper's A(P_i) (eq 5). 0 for the exterior.
  double free_area = 0.0;
  Vec2 centroid;                     // of the polygon (contour minus islands); (0, 0) for the exterior
  double equivalent_diameter = 0.0;  // sqrt(4 max(free_area, 0) / pi) [m]; 0 for the exterior
};

struct PoreNetwork {
  // pores[exterior] is the open region; every other pore is closed. exterior is always 0.
  std::vector<Pore> pores;
  int exterior = 0;
  SparseRows particle_bonds;  // particle -> its bonds, ascending (empty row: a rattler)
  SparseRows pore_bonds;      // pore -> the bonds on its walks, ascending, each once
  // bond b = (i, j) -> {pore on the left of i -> j, pore on the right}; the same pore twice for a
  // bond that does not separate two pores (a dangling chain, a tree cluster).
  std::vector<std::array<int, 2>> bond_pores;
  // False when Euler's formula V - E + F = 2 fails for some bonded cluster or a closed contour
  // is not counter-clockwise: bonds cross each other, and the faces are not those of a plane
  // graph (the input is then outside the model; pores are still returned, but mean nothing).
  bool planar = true;

  int closed_pore_count() const { return static_cast<int>(pores.size()) - 1; }
  IndexRange bonds_of_pore(int pore) const { return pore_bonds.row(pore); }
  IndexRange bonds_of_particle(int particle) const { return particle_bonds.row(particle); }
};

// Builds the pore network of grains with `centres` and `radii` joined by `bonds` (pairs (i, j),
// any order, each pair once). `meniscus_area_per_bond[b]` is the whole in-plane cross-section of
// bond b's meniscus (0 for a dry contact; see meniscus_cross_section_area); each of the bond's two
// sides gets half. An empty vector means no water anywhere. Throws std::invalid_argument for
// sizes that disagree, a bond index out of range, a grain bonded to itself, a pair bonded twice
// or two bonded grains at the same centre.
PoreNetwork build_pore_network(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                               const std::vector<std::pair<int, int>>& bonds,
                               const std::vector<double>& meniscus_area_per_bond = {});

// In-plane cross-section [m^2] of a toroidal meniscus between sphere 1 (radius r1, centre at the
// origin) and sphere 2 (r2, at distance r1 + r2 + gap): the water between the two discs and the
// two meridian arcs, both halves (one on each side of the line of centres). psi1, psi2 and
// meridian_radius are those of capillary::BridgeState; the arc of radius meridian_radius joins the
// contact points with its centre on the side away from the line of centres (a concave meniscus).
// Throws std::invalid_argument where that arc cannot join the contact points.
double meniscus_cross_section_area(double r1, double r2, double gap, double psi1, double psi2,
                                   double meridian_radius);

// Area of the lens where two discs of radii r1, r2 at centre distance d overlap (0 if they do not).
double disc_overlap_area(double r1, double r2, double d);

// The closed pores' equivalent diameters [m], in pore order: the pore sizes of Figures 12 and 21.
std::vector<double> closed_pore_diameters(const PoreNetwork& network);

// Number distribution of pore sizes: bin k counts diameters in [k w, (k + 1) w).
struct PoreSizeHistogram {
  double bin_width = 0.0;         // w [m]
  std::vector<int> counts;        // up to the bin of the largest diameter
  std::vector<double> fractions;  // counts / number of diameters (both empty without pores)
  double bin_centre(int k) const { return (k + 0.5) * bin_width; }
};
PoreSizeHistogram pore_size_histogram(const std::vector<double>& diameters, double bin_width);

// One row per closed pore: pore,equivalent_diameter,free_area,polygon_area,centroid_x,centroid_y,
// bounding_grains (SI units), after "# " comment lines. Read by scripts/plots/pore_sizes.gp.
void write_pore_sizes_csv(std::ostream& out, const PoreNetwork& network,
                          const std::vector<std::string>& comments = {});

}  // namespace wetgrain
