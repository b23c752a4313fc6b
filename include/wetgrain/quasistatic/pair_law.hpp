#pragma once
// The contact law of one pair as the quasi-static integrator applies it (docs/theory/mechanics.md,
// "The contact law"): a function of the increments (dx, dy, dtheta) of the pair's two grains from
// the last committed state, templated on the number type (double for the residual, math::Dual<6>
// for the pair's Jacobian block, exact to rounding). The history advances by return mapping: the
// normal branch is decided from the trial overlap against the committed delta_max, the tangential
// trial xi = xi_n + ds_t is returned to +-mu N_delta / K_S when |K_S xi| > mu N_delta (eq 15, on
// the spring force), and the contact opens or closes with the trial overlap. No dashpots: they
// vanish at equilibrium.
//
// Increments as unknowns (newton_solver's lesson): the overlap is the committed overlap minus the
// change of the centre distance, computed from the committed branch vector and the increments
// without subtracting positions, so an overlap of 1e-9 m keeps its digits.
#include <cmath>

#include "wetgrain/geometry/vec2.hpp"
#include "wetgrain/math/dual.hpp"
#include "wetgrain/model/contact_law.hpp"
#include "wetgrain/model/materials.hpp"

namespace wetgrain::quasistatic {

// The committed state of one candidate pair at the start of an increment.
struct PairHistory {
  double overlap = 0.0;      // delta_n = R_i + R_j - |X_j - X_i| at the committed positions [m]
  double max_overlap = 0.0;  // delta_max [m]
  double xi = 0.0;           // tangential spring elongation [m]
  bool meniscus = false;     // a meniscus joins the pair
};

// The pair's forces at one trial increment, and the history it would commit.
template <typename T>
struct PairTrial {
  T fx_i{0.0}, fy_i{0.0};        // force on grain i (grain j gets the opposite)
  T torque_i{0.0}, torque_j{0.0};
  T overlap{0.0};                // trial delta (negative: gap)
  T spring{0.0};                 // N_delta >= 0
  T tangential{0.0};             // T on i along t = perp(n)
  T capillary{0.0};              // F_w >= 0, attractive
  T xi{0.0};                     // the spring elongation after the return mapping
  T max_overlap{0.0};            // delta_max after the increment (0 once the solids separate)
  Vec2 normal;                   // unit, i to j (values)
  bool touching = false, unloading = false, sliding = false, slack = false, meniscus = false;
};

// `du` = (dx_i, dy_i, dtheta_i, dx_j, dy_j, dtheta_j); `branch` = X_j - X_i committed.
// `capillary(gap, force)`: whether a meniscus holds at this trial gap (false: none, or ruptured),
// and if so its force; called only when the pair had a meniscus or the trial solids touch (a
// meniscus forms on touching, docs/theory/mechanics.md "Menisci").
template <typename T, typename Capillary>
PairTrial<T> pair_trial(const PairHistory& h, double ri, double rj, Vec2 branch, const ContactParameters& law,
                        double friction, const T* du, Capillary&& capillary) {
  using math::sqrt;
  using math::value_of;
  using std::sqrt;
  PairTrial<T> out;
  const T dlx = du[3] - du[0], dly = du[4] - du[1];
  const T lx = branch.x + dlx, ly = branch.y + dly;
  const double d0 = std::sqrt(branch.x * branch.x + branch.y * branch.y);
  const T d = sqrt(lx * lx + ly * ly);
  // d - d0 = (2 b.dl + |dl|^2) / (d + d0): no cancellation.
  const T change = (2.0 * (branch.x * dlx + branch.y * dly) + dlx * dlx + dly * dly) / (d + d0);
  const T overlap = h.overlap - change;
  const T nx = lx / d, ny = ly / d;
  const T tx = -ny, ty = nx;
  out.overlap = overlap;
  out.normal = Vec2{value_of(nx), value_of(ny)};
  if (value_of(overlap) > 0.0) {
    out.touching = true;
    if (value_of(overlap) >= h.max_overlap) {
      out.spring = contact_law::virgin_spring(law, overlap);  // virgin loading: delta_max follows delta
      out.max_overlap = overlap;
    } else {
      out.unloading = true;
      out.max_overlap = T(h.max_overlap);
      out.spring = contact_law::unloading_spring(law, overlap, T(h.max_overlap));
      if (value_of(out.spring) < 0.0) {
        out.spring = T(0.0);  // slack below the plastic overlap, the contact kept
        out.slack = true;
      }
    }
    // Relative tangential displacement of j's contact point on i's over the increment.
    const T ds = dlx * tx + dly * ty - du[2] * ri - du[5] * rj;
    const T trial = h.xi + ds;
    const T spring_t = contact_law::tangential_spring(law, trial);
    const T limit = contact_law::coulomb_limit(friction, out.spring);
    if (std::fabs(value_of(spring_t)) > value_of(limit)) {
      out.sliding = true;
      out.tangential = value_of(spring_t) >= 0.0 ? limit : -limit;
      out.xi = out.tangential / law.tangential_stiffness;
    } else {
      out.tangential = spring_t;
      out.xi = trial;
    }
  }
  // Separated solids keep no spring memory: xi = delta_max = 0 (the defaults).
  if (h.meniscus || out.touching) {
    T f(0.0);
    if (capillary(-overlap, f)) {
      out.meniscus = true;
      out.capillary = f;
    }
  }
  const contact_law::PairForce<T> force = contact_law::pair_force(nx, ny, out.spring, out.capillary, out.tangential, ri, rj);
  out.fx_i = force.fx_i;
  out.fy_i = force.fy_i;
  out.torque_i = force.torque_i;
  out.torque_j = force.torque_j;
  return out;
}

}  // namespace wetgrain::quasistatic
