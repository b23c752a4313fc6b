#pragma once
// The inertia-free DAE of a mechanical System, integrated by IDA (docs/theory/integration.md,
// "The inertia-free DAE (IDA)"). The System's ODE y' = f(t, y) has position rows x' = v
// (System::kinematic_pairs) and velocity rows v' = F / m. Dropping the inertia turns each velocity
// row into force balance, 0 = F(t, y) / m, an algebraic equation for v (the dashpots make it
// solvable: dF/dv is the damping, never singular where every grain has global damping); every other
// entry -- positions, the contact history, meniscus, film and pore water, the air -- stays
// differential. The residual is
//   G(t, y, y') = D y' - f(t, y),   D = diag(1 on differential entries, 0 on velocities),
// its Newton matrix cj D - J with the System's analytic Jacobian J, factorised by KLU (with the
// positions eliminated as in the CVODE driver: the position rows, divided by cj, have CVODE's form).
// Roots and events are the System's, handled as by CvodeIntegrator (cvode_integrator.hpp); after
// every (re)start IDACalcIC makes the velocities consistent with the forces (IDA_YA_YDP_INIT).
// Only ida_integrator.cpp includes SUNDIALS headers.
#include <memory>
#include <vector>

#include "wetgrain/integrators/cvode_integrator.hpp"

namespace wetgrain {

struct IdaOptions {
  // rtol, max_step, initial_step, max_steps_per_call, max_order, max_events_at_same_time,
  // restart_step_fraction, eliminate_positions, refine_solves, klu_pivot_tolerance and
  // klu_min_rgrowth mean what they mean for CVODE; delta_gamma_max_setup is IDA's
  // IDASetDeltaCjLSetup (relative change of cj before a new Newton matrix).
  CvodeOptions common;
  // Leave the algebraic entries (the velocities) out of IDA's local error test
  // (IDASetSuppressAlg): they follow the differential ones through force balance.
  bool suppress_algebraic_errors = true;
  // Without inertia the velocities jump wherever the forces do, and a restart's consistent
  // velocities can move a root function that sits near zero across it (two contacts at their
  // Coulomb limits at once, say). Such a flip is an event at the restart; after this many rounds
  // of them at one time (each switch flipping another root back) the state is taken as it is.
  // Likewise a root that fires this many times at one time (a contact whose stick mode gives
  // velocities that make it slip and whose slip mode gives velocities that make it stick) is not
  // handled again at that time: IDA goes on in the mode it has. Both are counted
  // (CvodeStats::unresolved_flips).
  int max_flip_rounds = 8;
  // IDA evaluates the Jacobian at every linear setup (each change of cj beyond
  // delta_gamma_max_setup), where CVODE keeps J and only forms I - gamma J anew. The driver keeps
  // the System's J for up to this many steps and forms cj D - J from it, evaluating it afresh
  // after a restart, a Newton convergence failure, or this many steps (CVODE's rule, with 20 for its 50).
  // 0: a fresh J at every setup.
  int jacobian_reuse_steps = 20;
};

class IdaIntegrator : public ImplicitIntegrator {
 public:
  // Reads size, pattern, tolerances, roots and state from `system` (which must outlive this); the
  // velocities are then made consistent with force balance. Throws std::invalid_argument on a bad
  // pattern, tolerance or state, std::runtime_error on a SUNDIALS failure.
  explicit IdaIntegrator(System& system, const IdaOptions& options = {}, double initial_time = 0.0);
  ~IdaIntegrator() override;
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  double time() const override;
  // As CvodeIntegrator::advance_to.
  AdvanceResult advance_to(double t_out) override;
  // IDA's counters in CVODE's fields (rhs_evaluations: residual evaluations; linear_setups and
  // newton_iterations include the consistent-initial-condition solves).
  const CvodeStats& stats() const override;
  std::vector<double> state() const override;
  void set_interrupt(std::function<bool()> asked) override;  // as CvodeIntegrator's
  long initial_condition_solves() const;  // IDACalcIC calls (one per start and restart)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wetgrain
