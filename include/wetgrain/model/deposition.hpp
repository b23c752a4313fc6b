#pragma once
// Radial deposition with rolling: a purely geometric preparation of a sample (no forces, no
// dynamics), the radial analogue of Visscher & Bolsterli's sequential deposition under gravity
// (Nature 239, 504, 1972). Discs are added one at a time to a cluster around the origin under a
// "gravity" g = -x/|x| that points at the origin:
//  - the first disc sits at the origin, the second touches it along a random direction;
//  - every next one comes in from far out along a random direction, straight towards the origin,
//    until it first touches a placed disc (exact ray-circle intersection);
//  - it rolls on that support (its centre on the circle of radius r + r_j about x_j) in the
//    direction that brings it closer to the origin until it touches another disc (exact
//    circle-circle intersection, the first angle reached) or loses the support (where
//    (x_j - x).x = 0: the radial line is tangent to the rolling circle), then falls straight on;
//  - on two supports it stays if g lies in the cone of the two contact normals, otherwise it
//    rolls on the one that carries it, away from the other.
// Every move brings the disc closer to the origin, so the sequence ends; a bound on the number of
// moves guards against rounding cycles. "Touching" is the distance (r_i + r_j)(1 - overlap_fraction)
// exactly (to rounding), so that contacts are unambiguous (the model forms a meniscus at gap <= 0).
// Nothing else comes closer than that, to ~1e-15 relative; the one exception is a disc that fills
// a gap just its size (equal discs in a crystal): there its supports' circles are nearly tangent,
// and a third disc it touches there as well may come out up to ~1e-8 relative closer.
#include <array>
#include <random>
#include <utility>
#include <vector>

#include "wetgrain/geometry/vec2.hpp"

namespace wetgrain {

struct DepositionResult {
  std::vector<Vec2> centres;                 // same order as the radii
  std::vector<std::pair<int, int>> contacts;  // (i < j) pairs placed touching (the supports), sorted
  // Discs after the second that do not end on two supports holding them (g in the cone of the
  // two normals): those stopped by the move bound, and those resting on one support alone (a disc
  // that comes straight down onto the disc at the origin: g is its contact normal, an equilibrium).
  int unstable = 0;
  int move_bound = 0;  // of which: stopped by the move bound (where they were, touching >= 1 disc)
};

// Deterministic for the rng's state (the directions are drawn from raw rng() output, the same on
// every standard library). radii: all > 0 and finite (std::invalid_argument naming the index and
// value otherwise); overlap_fraction in [0, 0.1).
DepositionResult deposit_towards_centre(const std::vector<double>& radii, std::mt19937_64& rng,
                                        double overlap_fraction = 1e-6);

// The engine behind deposit_towards_centre, public for hand-made cases: discs may be seeded where
// one wants them (add_fixed), then dropped along a chosen direction. A uniform grid of cells one
// largest diameter wide finds the candidates; it grows as the cluster does.
class RadialDeposit {
 public:
  struct Landing {
    int index = -1;
    std::array<int, 2> supports{{-1, -1}};  // the discs it rests on (-1: none)
    int n_supports = 0;
    bool stable = false;      // two supports with g in the cone of their normals
    bool move_bound = false;  // stopped by the move bound
    int moves = 0;
  };

  // largest_radius: no disc may be larger (it sets the cell size).
  explicit RadialDeposit(double largest_radius, double overlap_fraction = 1e-6, int max_moves = 200);

  // A disc placed as given, without checks.
  int add_fixed(Vec2 centre, double radius);
  // A disc dropped along direction theta (radians from +x): the first disc goes to the origin, the
  // second touches the first along theta, the others come in from far out along theta.
  Landing drop(double radius, double theta);

  const std::vector<Vec2>& centres() const { return centre_; }
  const std::vector<double>& radii() const { return radius_; }
  // Centre distance at which a disc of radius r touches disc j.
  double contact_distance(double r, int j) const { return (r + radius_[j]) * (1.0 - overlap_); }

 private:
  void insert(int i);
  void grow(int needed_half);
  template <class F>
  void for_each_near(Vec2 lo, Vec2 hi, F&& f) const;
  // First disc hit moving from x straight towards the origin (t: distance travelled); -1 if none.
  int first_hit(Vec2 x, double r, const std::array<int, 2>& exclude, double& t) const;

  std::vector<Vec2> centre_;
  std::vector<double> radius_;
  double largest_, overlap_, cell_;
  int max_moves_;
  double extent_ = 0.0;  // max |x_j| + r_j
  int half_ = 16;        // the grid covers cells [-half_, half_) in x and y
  std::vector<std::vector<int>> cells_;
};

// Fraction of the circle of radius R about the origin covered by the discs (exact disc-circle
// intersection areas; overlaps between discs are not subtracted, they are at most the tiny
// overlap_fraction here).
double area_fraction_within(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                            double R);

}  // namespace wetgrain
