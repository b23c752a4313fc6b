#pragma once
// Checks that a run is still a result: every number of the state finite, and the kinetic energy
// within what the boundary and the menisci could have supplied. A run that fails either has
// diverged (a step above the stable one, a bad input that got through) and must stop with exit 1
// rather than write rows. They read the model only: the physics and its numbers are unchanged.
#include <string>
#include <vector>

#include "wetgrain/model/granular_model.hpp"

namespace wetgrain {

// "" when every number of the state is finite (grains' positions, velocities, angles and spins;
// contacts' springs, forces, meniscus water, suction and dissolved air; grain films; the totals of
// water and air, which sum the pores' contents); else what, and which grain or contact.
std::string first_non_finite(const GranularModel& model);

// The grains' kinetic energy, translation and spin [J].
double kinetic_energy(const Particles& particles);

// The energy audit. With no energy source but the boundary tractions and the menisci, the kinetic
// energy can never exceed
//   E_available = K(0) + E_elastic(0) + max(W_boundary, 0) + max(W_capillary, 0) + E_capillary,
// K(0), E_elastic(0): the kinetic energy and an upper bound of the elastic energy (F^2 / 2 K_N
// normal, T^2 / 2 K_S tangential, on every touching contact) at the start; W_boundary: the work of
// the boundary tractions so far (trapezoidal in the forces between audits); W_capillary: the work
// of the capillary forces so far (signed, trapezoidal in the force between audits, on every
// meniscus present at both); E_capillary: what the menisci could still do now, F (max(gap, 0) + F / K_N) each (the
// approach to where the spring holds the pull). Dissipation is not subtracted, so the bound is
// loose on purpose: a stable run stays orders of magnitude below it (measured in decisions.md), an
// unstable one crosses it within a few output rows.
class EnergyAudit {
 public:
  // Takes the starting state.
  explicit EnergyAudit(const GranularModel& model);
  // Accounts the work done since the last call; call at every output row, after the step.
  void update(const GranularModel& model);
  double kinetic() const { return kinetic_; }
  double available() const { return available_; }
  double boundary_work() const { return boundary_work_; }
  double capillary_work() const { return capillary_work_; }
  double initial() const { return initial_; }                  // K(0) + E_elastic(0)
  double capillary_potential() const { return potential_; }    // E_capillary now
  // The kinetic energy is beyond `factor` times the available energy (and above `floor` J).
  bool exceeded(double factor = 1.0, double floor = 1e-30) const {
    return kinetic_ > floor && kinetic_ > factor * available_;
  }
  // For checkpoints: everything update() reads, out and back in.
  struct Saved {
    double initial = 0.0, boundary_work = 0.0, capillary_work = 0.0;
    std::vector<Vec2> last_position, last_traction;
    std::vector<long long> keys;
    std::vector<double> gaps, forces;
  };
  Saved save() const;
  void restore(const Saved& saved);

 private:
  std::vector<Vec2> tractions(const GranularModel& model) const;
  double initial_ = 0.0;
  double boundary_work_ = 0.0, capillary_work_ = 0.0;
  double kinetic_ = 0.0, available_ = 0.0, potential_ = 0.0;
  std::vector<Vec2> last_position_, last_traction_;
  struct Meniscus {
    long long key;  // i * N + j
    double gap, force;
  };
  std::vector<Meniscus> last_gap_;  // the menisci at the last audit, by key
};

}  // namespace wetgrain
