#pragma once
// The paper's explicit scheme (docs/theory/mechanics.md, "The explicit scheme"): central differences (leapfrog) at a fixed
// mechanical step, the incremental tangential spring truncated at mu N. Velocities live at half
// steps: v(n+1/2) = v(n-1/2) + dt F(x(n), v(n-1/2)) / m, x(n+1) = x(n) + dt v(n+1/2); the contact
// dashpots see v(n-1/2), the global damping is centred (see step()).
#include <stdexcept>
#include <string>

#include "wetgrain/model/granular_model.hpp"

namespace wetgrain {

// The stable step of central differences, bounded over every grain by Gershgorin row sums of the
// stiffest springs (K_D + K_S on each solid contact, translation and rotation) and of the dashpots:
// dt < (2/w)(sqrt(1 + zeta^2) - zeta). With Table III's dashpots the damping bound governs: a 30 um
// grain gets ~8e-9 s on one contact, ~2e-9 s on four (Gershgorin is conservative: the
// stability study measures the true limit), against the paper's 5e-9 s. Each grain is taken to have at
// least `assumed_contacts` contacts (the count grows as a loose sample closes).
// `mass_scale` is the density-scaling factor f of ExplicitOptions: the inertia of every grain is
// f times its own, so without dashpots the bound grows by exactly sqrt(f).
double critical_time_step(const Particles& particles, const std::vector<Contact>& contacts,
                          const ContactParameters& law, int assumed_contacts = 1, double mass_scale = 1.0);

// Options of the explicit scheme that YADE users take on quasi-static paths (scene keys
// explicit.density_scaling and explicit.local_damping; docs/benchmarks.md compares them).
struct ExplicitOptions {
  // Density scaling: the inertial mass and moment of inertia of every grain are multiplied by
  // f >= 1 in the update (the forces, and so every static equilibrium, are unchanged); the
  // critical step grows by sqrt(f) (exactly, for undamped springs). The dynamics are slowed by
  // sqrt(f): only a path slow enough to stay quasi-static at f-fold inertia keeps its answer.
  double density_scaling = 1.0;
  // Cundall's local non-viscous damping, 0 <= alpha < 1: each component of a grain's unbalanced
  // force and its torque is reduced by alpha |F| against the sign of the grain's velocity (the
  // mid-step estimate v(n-1/2) + dt F / 2m, as in YADE's NewtonIntegrator). A one-dimensional
  // oscillator then keeps (1 - alpha)/(1 + alpha) of its energy every half cycle, whatever its
  // frequency: no viscosity to tune per mode, and no force at rest.
  double local_damping = 0.0;
};

// A step that diverged: named time, grain and state, never a NaN in the output.
class BlowUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ExplicitScheme {
 public:
  ExplicitScheme(GranularModel& model, double time_step, ExplicitOptions options = {})
      : model_(model), dt_(time_step), options_(options) {}
  // Advances one step from time t. Throws BlowUp when a grain moves more than 5 % of the smallest
  // radius in one step or any state is not finite (a stable run moves ~1e-6 of that).
  void step(double t);
  double time_step() const { return dt_; }
  long steps() const { return steps_; }
  // For a resumed run: the step count of the checkpoint (the time is steps x dt).
  void restore_steps(long steps) { steps_ = steps; }
  long force_evaluations() const { return steps_; }
  const ExplicitOptions& options() const { return options_; }
  // Boundary topology is refreshed every this many steps (and at every neighbour rebuild).
  int boundary_refresh_interval = 50;
  // The critical step a divergence message quotes; 0: estimated from the contacts at that moment.
  // The runner sets the one it printed at the start, so that the two messages agree.
  double reported_critical_step = 0.0;

 private:
  GranularModel& model_;
  double dt_;
  ExplicitOptions options_;
  long steps_ = 0;
};

}  // namespace wetgrain
