#pragma once
// The implicit integrator of the whole stiff state (docs/theory/integration.md): CVODE's variable-order BDF with
// Newton iterations, the System's analytic sparse Jacobian (CSR) factorised by KLU with AMD
// ordering, per-entry absolute tolerances, and root finding for events. Only
// cvode_integrator.cpp includes SUNDIALS headers; this header keeps them out (pimpl).
//
// Events: when a root function changes sign, the driver hands the state at the root to
// System::handle_events and acts on its EventOutcome:
//   layout_changed            -> rebuild everything at the new size (CVODE cannot resize)
//   pattern_changed           -> KLU re-analysis (SUNLinSol_KLUReInit, FULL) and re-initialisation
//   state_changed, modes_changed, or a new root_count() -> CVodeReInit from System::state()
//   nothing                   -> carry on (CVODE continues past the root)
// Counters are accumulated across re-initialisations (CVodeReInit resets CVODE's).
//
// Roots exactly zero at a (re)start: CVODE deactivates such a root until it leaves zero and never
// reports that departure, so a crossing that begins exactly at the start would be lost. The driver
// therefore evaluates the roots at every (re)start; for each one exactly zero it takes an explicit
// Euler probe of 0.1 tolerance unit (check_roots_at_restart in the .cpp) and, when the root leaves
// zero in a direction the system accepts, reports an event there and then. A system that has just
// put a root at zero and moves away from it in an accepted direction is told again; it must
// switch the mode or the direction. More than max_events_at_same_time events without time
// advancing is an event storm and throws.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wetgrain/system/system.hpp"

namespace wetgrain {

struct CvodeOptions {
  double rtol = 1e-6;                 // scalar relative tolerance; absolute ones come from the System
  double max_step = 0;                // 0: unbounded. Bound it where two crossings could share a step
  double initial_step = 0;            // 0: CVODE estimates it (again after every re-initialisation)
  long max_steps_per_call = 100000;   // CVodeSetMaxNumSteps, per CVode call (default there is 500)
  int max_order = 5;                  // BDF order limit (1..5)
  // CVODE's BDF stability limit detection (CVodeSetStabLimDet): orders 3 to 5 are not A-stable,
  // and with eigenvalues near the imaginary axis (lightly damped oscillations) a step that their
  // error test accepts can still grow them; the detection lowers the order where it sees that.
  bool stability_limit_detection = false;
  int max_events_at_same_time = 1000; // beyond this the driver throws (event storm)
  // After an event, CVODE restarts at order 1 with this fraction of the step it was taking
  // before (0: CVODE's own initial-step estimate, which knows nothing of the previous steps).
  double restart_step_fraction = 0.0;
  // Solve the Newton systems by eliminating the positions (System::kinematic_pairs, x' = v) and
  // factoring the Schur complement on the rest with KLU; false: KLU on the whole matrix.
  bool eliminate_positions = true;
  // With eliminate_positions: one step of iterative refinement on the whole Newton matrix after
  // each solve (a residual and a second solve), so that the solve's rounding does not break the
  // system's linear invariants (docs/theory/integration.md).
  bool refine_solves = false;
  // Factorise the Newton matrix (its Schur complement with eliminate_positions) with UMFPACK
  // (multifrontal, dense fronts through BLAS) instead of KLU: the faster on large samples, where
  // KLU's refactorisations dominate (docs/benchmarks.md, "Session 16").
  bool umfpack = false;
  // KLU's partial-pivoting threshold (klu_common.tol): a diagonal pivot is kept unless it is
  // below this fraction of its column's largest entry. KLU's default is 1e-3; see the .cpp.
  double klu_pivot_tolerance = 1e-6;
  // Reciprocal pivot growth (KLU's rgrowth, min over columns of max|A| / max|U|) below which a
  // refactorisation with the kept pivot order is redone with a pivot search. 1e-8 keeps the
  // growth, hence the loss of digits in the Newton correction, below eight orders.
  double klu_min_rgrowth = 1e-8;
  // CVodeSetDeltaGammaMaxLSetup: relative change of gamma that triggers a new Newton matrix
  // (CVODE's default 0.3).
  double delta_gamma_max_setup = 0.3;
};

struct CvodeStats {
  long steps = 0;
  long rhs_evaluations = 0;  // CVODE's, plus the driver's own at restarts (root probes)
  long jacobian_evaluations = 0;
  long linear_setups = 0;
  long newton_iterations = 0;
  long newton_convergence_failures = 0;
  long error_test_failures = 0;
  long root_function_evaluations = 0;
  long roots_found = 0;        // events handed to handle_events (CVODE's and those at restarts)
  long reinitialisations = 0;  // restarts after events, reallocations included
  long reallocations = 0;      // rebuilds after a layout change
  long switches_without_restart = 0;  // events whose system asked to keep the history (keep_history)
  // Counted by a forwarding wrapper around SUNDIALS' KLU solver: an analysis is a setup that KLU
  // starts with klu_analyze (its first after initialisation or SUNLinSol_KLUReInit); every setup
  // is one numeric factorisation (klu_factor after an analysis, klu_refactor otherwise; KLU's own
  // extra klu_factor when a refactorisation looks ill-conditioned is not seen and not counted).
  long klu_analyses = 0;
  long klu_factorisations = 0;
  // Of those, the ones with a pivot search (klu_factor): after each analysis, and where a
  // refactorisation with the kept pivot order failed or grew its pivots past 1 / klu_min_rgrowth.
  long klu_full_factorisations = 0;
  long warnings = 0;  // CVODE warnings (also printed to stderr)
  // IDA only (ida_integrator.hpp): root functions that the consistent velocities of a restart
  // moved across zero, handled as events there; and the times the driver left events unhandled
  // (IdaOptions::max_flip_rounds): restarts whose flips were still found after that many rounds at
  // one time, and roots dropped after firing that many times at one time.
  long restart_flips = 0;
  long unresolved_flips = 0;
  double wall_seconds = 0.0;  // inside advance_to

  std::string to_json() const;
  // Adds every count and the wall time of `other` (the totals of several integrators).
  CvodeStats& operator+=(const CvodeStats& other);
};

// interrupted: the caller's interrupt test (ImplicitIntegrator::set_interrupt) turned true.
enum class AdvanceResult { reached_output_time, stopped_by_event, interrupted };

// What a stepper needs of an implicit integrator of a System: CVODE on the ODE, or IDA on the
// inertia-free DAE (ida_integrator.hpp). Both report their counters as CvodeStats.
class ImplicitIntegrator {
 public:
  virtual ~ImplicitIntegrator() = default;
  virtual double time() const = 0;
  virtual AdvanceResult advance_to(double t_out) = 0;
  virtual const CvodeStats& stats() const = 0;
  virtual std::vector<double> state() const = 0;
  // A test asked before every evaluation of the System's right-hand side or Jacobian and before every
  // factorisation of the Newton matrix (an empty function: none).
  // When it returns true the integrator abandons the step it is in and advance_to returns
  // AdvanceResult::interrupted at the last step it completed: time() and state() are that step's,
  // and System::observe has been called there. Calling advance_to again re-initialises the
  // integrator there and carries on. So a stop asked for by a signal waits for at most one such
  // piece of work (on 10 000 grains a factorisation, seconds), not for the next output time (which
  // may lie many steps away on a large sample).
  virtual void set_interrupt(std::function<bool()> asked) = 0;
};

class CvodeIntegrator : public ImplicitIntegrator {
 public:
  // Reads size, pattern, tolerances, roots and state from `system` (which must outlive this).
  // Throws std::invalid_argument on a bad pattern, tolerance or state, std::runtime_error on a
  // SUNDIALS failure.
  explicit CvodeIntegrator(System& system, const CvodeOptions& options = {}, double initial_time = 0.0);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  double time() const override;
  // Integrates to exactly t_out (a stop time, never past it), handling every event on the way,
  // then calls System::observe(t_out, y). Returns early, at the event's time and after calling
  // observe there with the post-event state, when an event sets EventOutcome::stop; calling
  // advance_to again continues from there. t_out < time() is an error; t_out == time() only observes.
  // Every SUNDIALS failure throws std::runtime_error with the flag's name and the time; an exception
  // thrown by the System inside CVODE's callbacks is rethrown nested in that error.
  AdvanceResult advance_to(double t_out) override;

  const CvodeStats& stats() const override;  // totals since construction
  CvodeStats session_stats() const;     // CVODE's counters since the last (re)initialisation only
  std::vector<double> state() const override;  // the current state (at time())
  void set_interrupt(std::function<bool()> asked) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wetgrain
