#pragma once
// The contact law of docs/theory/mechanics.md, each part written once: the hysteretic normal
// spring (K_N on virgin loading, K_D on unloading/reloading above the plastic overlap), the normal
// and tangential dashpots, the tangential spring K_S with the Coulomb limit mu N_delta on the
// *mechanical* (spring) normal force (eq 15), the capillary force along the normal, and global
// damping. Both integrators compose the pair's force from these parts:
//   - the explicit scheme (explicit_contact_forces, the paper's incremental rules) on doubles;
//   - the implicit system's mode form (pair_dynamics in mechanics_system.cpp) on doubles and on
//     dual numbers (its exact Jacobian), and its root functions and output sync on doubles.
// Each function keeps one floating-point operation order, so the integrators' results do not
// depend on which of them calls it. Templated on the number type where a Jacobian needs it.
#include <algorithm>
#include <cmath>

#include "wetgrain/geometry/vec2.hpp"
#include "wetgrain/math/dual.hpp"
#include "wetgrain/model/materials.hpp"

namespace wetgrain::contact_law {

// --- normal spring --------------------------------------------------------------------------
// Virgin loading: K_N delta.
template <typename T>
T virgin_spring(const ContactParameters& law, const T& overlap) {
  return law.normal_stiffness * overlap;
}
// Unloading/reloading: K_D (delta - delta_p), delta_p = delta_max (1 - K_N/K_D) the plastic
// overlap; negative below delta_p (the caller clamps: no_tension).
template <typename T>
T unloading_spring(const ContactParameters& law, const T& overlap, const T& max_overlap) {
  const T plastic = max_overlap * (1.0 - law.normal_stiffness / law.unloading_stiffness);
  return law.unloading_stiffness * (overlap - plastic);
}
// A spring force never pulls: slack below the plastic overlap.
inline double no_tension(double f) { return f > 0.0 ? f : 0.0; }
// The spring on a given branch (the implicit system's mode, or its state's).
inline double branch_spring(const ContactParameters& law, double overlap, double max_overlap, bool unloading) {
  return unloading ? no_tension(unloading_spring(law, overlap, max_overlap)) : virgin_spring(law, overlap);
}
// The spring from the history alone (the explicit scheme's rule): virgin where
// delta >= delta_max, else unloading; zero for no overlap.
inline double hysteretic_spring(const ContactParameters& law, double overlap, double max_overlap) {
  if (overlap <= 0.0) return 0.0;
  if (overlap >= max_overlap) return virgin_spring(law, overlap);
  return no_tension(unloading_spring(law, overlap, max_overlap));
}

// --- dashpots -------------------------------------------------------------------------------
// Normal dashpot N_eta = -eta_N v_n (v_n > 0 separating): the mechanical normal is N_delta + N_eta.
template <typename T>
T normal_dashpot(const ContactParameters& law, const T& normal_velocity) {
  return -law.normal_damping * normal_velocity;
}
template <typename T>
T tangential_dashpot(const ContactParameters& law, const T& sliding_velocity) {
  return law.tangential_damping * sliding_velocity;
}

// --- tangential spring and Coulomb ----------------------------------------------------------
template <typename T>
T tangential_spring(const ContactParameters& law, const T& elongation) {
  return law.tangential_stiffness * elongation;
}
// The Coulomb limit mu N_delta: on the spring force, not the dashpot's or the meniscus's (eq 15).
template <typename T>
T coulomb_limit(double friction, const T& spring) {
  return friction * spring;
}
// Sticking: spring and dashpot.
template <typename T>
T sticking_tangential(const ContactParameters& law, const T& elongation, const T& sliding_velocity) {
  return tangential_spring(law, elongation) + tangential_dashpot(law, sliding_velocity);
}
// Sliding in direction sign (+1/-1): T = sign mu N_delta.
template <typename T>
T sliding_tangential(int sign, double friction, const T& spring) {
  return (sign * friction) * spring;
}
// The tangential element is the slider in series with the Kelvin element (spring K_S in parallel
// with the dashpot eta_S), and eq 15 bounds the force it carries, T = T_delta + T_eta (eq 17):
// |K_S xi + eta_S v_t| <= mu N_delta while sticking (xi' = v_t). While sliding the Kelvin element
// carries T = sign mu N_delta, so its elongation moves at xi' = (sign mu N_delta - K_S xi) / eta_S
// and the slider slips at sign (v_t - xi') >= 0. Both the force and xi' are continuous through
// either switch (docs/develop/decisions.md section 6). Without a dashpot (eta_S = 0) xi stays on
// the limit, xi' = sign (mu / K_S) dN_delta/dt.
template <typename T>
T sliding_elongation_rate(const ContactParameters& law, int sign, double friction, const T& spring,
                          const T& spring_rate, const T& elongation) {
  if (law.tangential_damping > 0.0) {
    return (sliding_tangential(sign, friction, spring) - tangential_spring(law, elongation)) / law.tangential_damping;
  }
  return (sign * friction / law.tangential_stiffness) * spring_rate;
}
// The explicit scheme's step of the tangential element over dt: the trial sticks (xi + v_t dt)
// unless its force exceeds mu N_delta; then the element slides and the Kelvin element carries
// T = sign mu N_delta over the step, by backward Euler: K_S xi_new + eta_S (xi_new - xi) / dt = T.
// The step then slides exactly where the trial force exceeds the limit (xi_new - xi < v_t dt).
// Returns T; xi is updated in place and sliding set.
inline double tangential_step(const ContactParameters& law, double friction, double spring, double sliding_velocity,
                              double dt, double& elongation, bool& sliding) {
  const double trial_elongation = elongation + sliding_velocity * dt;
  const double trial = sticking_tangential(law, trial_elongation, sliding_velocity);
  const double limit = coulomb_limit(friction, spring);
  sliding = std::fabs(trial) > limit;
  if (!sliding) {
    elongation = trial_elongation;
    return trial;
  }
  const double force = std::copysign(limit, trial);
  elongation = (force * dt + law.tangential_damping * elongation) / (law.tangential_stiffness * dt + law.tangential_damping);
  return force;
}

// --- the pair's kinematics (on doubles) ---------------------------------------------------------
struct PairKinematics {
  double distance = 0.0;  // between the centres [m]
  Vec2 normal, tangent;   // unit, from i to j, and perp(normal)
  double gap = 0.0;       // surface separation D [m] (negative: overlap)
  double normal_velocity = 0.0;   // v_n of j relative to i, > 0 separating [m/s]
  double sliding_velocity = 0.0;  // v_t of j's contact point relative to i's along the tangent [m/s]
};
// The same on any number type, by components: (lx, ly) = x_j - x_i, (dvx, dvy) = v_j - v_i. The
// implicit system differentiates it on duals; on doubles it is pair_kinematics.
template <typename T>
struct PairMotion {
  T distance, nx, ny, gap, normal_velocity, sliding_velocity;  // tangent (-ny, nx)
};
template <typename T>
PairMotion<T> pair_motion(const T& lx, const T& ly, const T& dvx, const T& dvy, const T& spin_i, const T& spin_j,
                          double radius_i, double radius_j) {
  using math::hypot;
  using std::hypot;
  PairMotion<T> k;
  k.distance = hypot(lx, ly);
  const T inverse = 1.0 / k.distance;
  k.nx = inverse * lx;
  k.ny = inverse * ly;
  k.gap = k.distance - radius_i - radius_j;
  k.normal_velocity = dvx * k.nx + dvy * k.ny;
  k.sliding_velocity = dvx * (-k.ny) + dvy * k.nx - spin_i * radius_i - spin_j * radius_j;
  return k;
}
// branch = x_j - x_i, relative_velocity = v_j - v_i.
inline PairKinematics pair_kinematics(Vec2 branch, Vec2 relative_velocity, double spin_i, double spin_j,
                                      double radius_i, double radius_j) {
  const PairMotion<double> m = pair_motion(branch.x, branch.y, relative_velocity.x, relative_velocity.y, spin_i,
                                           spin_j, radius_i, radius_j);
  PairKinematics k;
  k.distance = m.distance;
  k.normal = {m.nx, m.ny};
  k.tangent = perp(k.normal);
  k.gap = m.gap;
  k.normal_velocity = m.normal_velocity;
  k.sliding_velocity = m.sliding_velocity;
  return k;
}

// --- composition ----------------------------------------------------------------------------
// The force on grain i (grain j gets the opposite) and the two torques, from the normal's
// components, the mechanical normal force N = N_delta + N_eta (repulsive, pushes i along -n), the
// capillary force F_w (attractive, pulls i along +n) and the tangential force T (on i along
// perp(n)).
template <typename T>
struct PairForce {
  T fx_i, fy_i;
  T torque_i, torque_j;
};
template <typename T>
PairForce<T> pair_force(const T& nx, const T& ny, const T& mechanical_normal, const T& capillary,
                        const T& tangential, double radius_i, double radius_j) {
  const T normal_on_i = capillary - mechanical_normal;
  const T tx = -ny, ty = nx;
  return {normal_on_i * nx + tangential * tx, normal_on_i * ny + tangential * ty, radius_i * tangential,
          radius_j * tangential};
}

// --- global damping ---------------------------------------------------------------------------
// eta_GL on each grain's velocity and eta_Gtheta on its spin: the force -eta v.
struct GlobalDamping {
  double translational = 0.0;  // eta_GL [N s/m]
  double rotational = 0.0;     // eta_Gtheta [N m s]

  static GlobalDamping of(const ContactParameters& law) {
    return {law.global_damping, law.global_rotational_damping};
  }
  // The damping force and torque (the implicit system's rates).
  double force(double velocity) const { return -translational * velocity; }
  double torque(double spin) const { return -rotational * spin; }
  double dforce_dvelocity() const { return -translational; }
  double dtorque_dspin() const { return -rotational; }
  // The explicit scheme's update in centred form: v(n+1/2) = ((1 - a) v(n-1/2) + dt F / m) / (1 + a),
  // a = eta dt / (2 m), F the other forces. Table III's eta_Gtheta relaxes a 30 um grain's spin in
  // ~1e-11 s, so a lagged (explicit) damping term would need dt < 3e-11 s; the centred one is
  // stable at any dt.
  Vec2 centred_velocity(Vec2 velocity, Vec2 force, double dt, double mass) const {
    const double a = 0.5 * translational * dt / mass;
    return (1.0 / (1.0 + a)) * ((1.0 - a) * velocity + (dt / mass) * force);
  }
  double centred_spin(double spin, double torque, double dt, double inertia) const {
    const double b = 0.5 * rotational * dt / inertia;
    return ((1.0 - b) * spin + dt / inertia * torque) / (1.0 + b);
  }
};

}  // namespace wetgrain::contact_law
