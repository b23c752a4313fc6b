#pragma once
// A square nonlinear system F(u) = 0 with a fixed sparse pattern and an analytic Jacobian, solved
// by SUNDIALS' KINSOL (Newton's method with a line search) and SUNDIALS' KLU linear solver. The
// building block of the quasi-static integrator: each load increment is one such solve (the
// grains' force and moment balance). Like the CVODE driver, this knows no physics; SUNDIALS is
// included only by src/integrators/ (this file's source, cvode_integrator.cpp, klu_schur_solver.*).
#include <memory>
#include <string>
#include <vector>

#include "wetgrain/system/system.hpp"

namespace wetgrain {

class NonlinearSystem {
 public:
  virtual ~NonlinearSystem() = default;
  virtual int size() const = 0;
  // CSR pattern of dF/du, every diagonal entry stored; it must not change during a solve.
  virtual const SparsityPattern& pattern() const = 0;
  // F(u). Returns 0 on success, > 0 for a recoverable failure (the line search shortens the step),
  // < 0 for an unrecoverable one (the solve fails).
  virtual int residual(const double* u, double* f) = 0;
  // dF/du at u in pattern order (values has pattern().nonzeros() entries); same return codes.
  virtual int jacobian(const double* u, double* values) = 0;
  // Positive scales: the solve converges when max_i |F_i| / residual_scale_i <= residual_tolerance;
  // solution_scale_i is the size of a meaningful change of u_i (KINSOL's u_scale is its inverse).
  // Both 1 by default.
  virtual void scales(double* solution_scale, double* residual_scale) const;
};

struct NewtonOptions {
  double residual_tolerance = 1e-10;  // on the scaled max norm of F
  // A step whose scaled max norm is below this ends the solve as `stalled` (KINSOL's scsteptol).
  double step_tolerance = 1e-14;
  long max_iterations = 50;
  // Newton steps longer than this (scaled 2-norm) are cut to it; 0: no cap. (KINSOL's own default,
  // 1000 times the scaled norm of the guess but at least 1, would cap every step at one solution
  // scale when the unknowns are increments that start at zero.)
  double max_step = 0.0;
  bool line_search = true;  // KIN_LINESEARCH; false: full Newton steps (KIN_NONE)
  // Iterations between Jacobian refreshes: 1 is the exact Newton method (KINSOL's default is 10,
  // a modified Newton method).
  long jacobian_refresh = 1;
  // The sparse LU of the Newton matrix: KLU (left-looking, no dense kernels: the faster on the
  // paper's 592 grains), UMFPACK (multifrontal, its dense fronts through BLAS: the faster from
  // about 1 000 grains), or automatic: UMFPACK above umfpack_above_unknowns unknowns, else KLU.
  // Measured in docs/benchmarks.md, "Session 12".
  enum class LinearSolver { automatic, klu, umfpack };
  LinearSolver linear_solver = LinearSolver::automatic;
  static constexpr int umfpack_above_unknowns = 3000;  // 1 000 grains of the quasi-static integrator
  // KLU's fill-reducing ordering: AMD (the default), or COLAMD (SUNDIALS' default, which orders
  // for A^T A and fills more on these structurally symmetric matrices).
  enum class Ordering { amd, colamd };
  Ordering ordering = Ordering::amd;
};

// The ordering named amd or colamd, the linear solver named auto, klu or umfpack
// (std::invalid_argument otherwise, its message "'NAME': expected ..." for the caller to prefix
// with the option or key it read).
NewtonOptions::Ordering ordering_named(const std::string& name);
NewtonOptions::LinearSolver linear_solver_named(const std::string& name);
// Whether a Newton solver of `unknowns` unknowns with this choice factorises with UMFPACK.
bool uses_umfpack(NewtonOptions::LinearSolver choice, int unknowns);

struct NewtonStats {
  long solves = 0, converged = 0, stalled = 0, failed = 0;
  long iterations = 0;
  long residual_evaluations = 0;
  long jacobian_evaluations = 0;
  long backtracks = 0;  // line-search step reductions
  long klu_factorisations = 0;  // linear setups (one KLU factorisation each)
  long klu_analyses = 0;         // symbolic analyses (the first solve, and after pattern_changed)
  long klu_full_factorisations = 0;  // factorisations with a pivot search (after an analysis, or a poor refactorisation)
  double wall_seconds = 0.0;
  std::string to_json() const;
};

enum class NewtonStatus {
  converged,  // the scaled residual is below residual_tolerance
  stalled,    // the step became shorter than step_tolerance before the residual was small enough
  failed      // anything else: iteration limit, line-search failure, singular matrix, F failing
};

struct NewtonResult {
  NewtonStatus status = NewtonStatus::failed;
  int flag = 0;              // KINSOL's return flag
  std::string message;       // KINSOL's flag name and, on failure, what it means
  double residual_norm = 0;  // scaled max norm of F at the returned u
  long iterations = 0;
};

class NewtonSolver {
 public:
  // `system` must outlive the solver. Throws std::invalid_argument on a bad pattern or option,
  // std::runtime_error when SUNDIALS cannot be set up.
  explicit NewtonSolver(NonlinearSystem& system, const NewtonOptions& options = {});
  ~NewtonSolver();
  NewtonSolver(const NewtonSolver&) = delete;
  NewtonSolver& operator=(const NewtonSolver&) = delete;

  // Solves F(u) = 0 from the guess in u (size() entries), leaving the last iterate in u. Never
  // throws for a solve that does not converge: the result says why. An exception thrown by the
  // system inside KINSOL's callbacks is rethrown.
  NewtonResult solve(std::vector<double>& u);
  // The system's pattern changed (same size): KLU analyses the new one at the next solve.
  void pattern_changed();
  const NewtonStats& stats() const;
  const NewtonOptions& options() const;
  // The LU the options chose for this size: "klu" or "umfpack" (linear_solver = auto decides by size).
  const char* linear_solver_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wetgrain
