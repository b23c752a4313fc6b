#pragma once
// The quasi-static integrator's mechanics core (issue 14, item 1 and 3): the loading path followed
// as a sequence of equilibria. Each increment of path time solves force and moment balance of
// every grain, F(du) = 0 with du = (dx, dy, dtheta) per grain from the last committed state, by
// KINSOL and KLU (NewtonSolver) with the exact Jacobian (dual numbers per pair, the boundary
// tractions' dependence on the walk's positions included). The contact history advances by
// return mapping inside the iteration (quasistatic/pair_law.hpp) and is committed only at
// accepted increments. Water modes: dry, uniform (menisci at the path's suction s(t)), and liquid
// (each meniscus at its own water, fixed within an increment; the caller moves the water between
// increments, water_changed()).
//
// Floppy modes (rattlers, grains with one contact, free spins) make dF/du singular. They are
// handled by a proximal (pseudo-transient continuation) term: each round solves
//   F(du) - C (du - du_prev) = 0,   C = diag(alpha K_N, alpha K_N, alpha K_N R_i^2),
// with du_prev the previous round's answer and alpha shrinking by `proximal_shrink` per round down
// to `proximal_min`; the rounds stop when the true residual F(du) meets the tolerance, so the
// answer is an equilibrium of F itself and a floppy grain stays where it was (round 0 is centred
// on the committed state, whatever the predictor guessed). A round whose Newton solve fails is
// retried with a stiffer term (pseudo-transient back-off). `Floppy::fixed`
// keeps one round of the term with alpha = proximal_min (a stiffness-proportional regularisation,
// not iterated): the answer is then off equilibrium by C du, measured in the tests; `Floppy::none`
// solves F = 0 as it is (singular with any floppy mode).
//
// A free sample (no fixed unknowns, no external load) has three rigid-body null modes, and the
// contact law's torques R_i T, R_j T leave a net moment sum(delta T) that no equilibrium can
// cancel; the residual therefore takes off a balancing load of rigid-body shape (equilibrium up to
// rigid motion; the moment removed is in the statistics). Candidates for contact are the neighbour
// list's pairs; an increment moves no grain more than a quarter of the skin, and one that would
// expire the list is solved again on a list rebuilt at the committed state.
//
// Increments in path time grow after easy solves and halve after failures. A limit point -- Newton
// (or the proximal rounds) failing at the smallest increment, or Hill's test failing -- ends
// advance() with equilibrium_lost, its time and reason: where a stepper would hand the state to a
// dynamic integrator and come back once the equilibrium criterion holds (not done here).
//
// The hand-over to the dynamics and the staggered water of the liquid mode are the run's
// (QuasiStaticStepper, run/stepper.hpp). Not built: the water as a DAE state (IDA), the full mode.
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wetgrain/integrators/newton_solver.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"

namespace wetgrain::quasistatic {

struct QuasiStaticOptions {
  // Equilibrium: max over grains of |F| / force_scale and |M| / (force_scale R_i) below this.
  double residual_tolerance = 1e-9;
  // Force scale [N]; 0: p t dbar at the start (the traction on one mean segment), or the mean
  // contact normal force if larger.
  double force_scale = 0.0;
  // Path-time increments [s]: the first, the smallest (below it equilibrium is lost), the largest.
  double initial_increment = 1e-7;
  double min_increment = 1e-12;
  double max_increment = 1e-3;
  double growth = 2.0;            // after a solve of at most easy_iterations Newton iterations
  long easy_iterations = 6;
  // A grain moving more than this in one increment [m] rejects it (a path tolerance); 0: a quarter
  // of the neighbour list's skin.
  double max_displacement = 0.0;
  // proximal: iterated rounds (the default); fixed: one round at proximal_min, a regularisation
  // left in the answer; none: no term (a floppy mode makes the Newton matrix singular).
  enum class Floppy { proximal, fixed, none };
  Floppy floppy = Floppy::proximal;
  double proximal_initial = 1e-2;  // alpha of the first round (failures back off from it)
  double proximal_shrink = 0.1;
  double proximal_min = 1e-8;
  // A round whose Newton solve fails is retried from its start with alpha times proximal_backoff
  // (pseudo-transient continuation's shorter pseudo step), while alpha stays <= proximal_max.
  double proximal_backoff = 100.0;
  double proximal_max = 100.0;
  int max_rounds = 40;
  // Overdamped increments: each increment h solves F(du) = D du / h instead of F(du) = 0, with D
  // the global damping of the grains' translation (eta_GL) and spin (eta_Gtheta): backward Euler
  // on the dynamics without inertia and contact dashpots. A mechanism driven by the load (a
  // grain rolling off, a chain buckling) then creeps at the rate the global damping sets, as in
  // the dynamic integrators, instead of making the equilibrium problem unsolvable; where an
  // equilibrium exists the increments converge to it (du -> 0). equilibrate() does nothing then
  // (any state is a start), and the proximal rounds are not used. The committed grains move at
  // du / h (velocities and spins), and the model's forces are the net forces D du / h, so that
  // the kinetic energy and unbalanced force a dynamic run reports mean the same here.
  bool drag = false;
  // Predict each increment's du from the last accepted one (secant in path time), until
  // new_segment().
  bool predictor = true;
  // Hill's stability test at each accepted increment: the symmetric part of the tangent stiffness
  // K = -dF/du plus proximal_min's C must be positive definite (dense Cholesky, done while the
  // unknowns are at most this many, about 200 grains; 0: never; a sparse LDL^T would lift the
  // limit).
  int definiteness_max_unknowns = 600;
  long newton_max_iterations = 30;
  // Newton iterations between Jacobian evaluations (1: the exact Newton method; more: a modified
  // Newton method, fewer KLU factorisations and dual-number passes for more iterations).
  long jacobian_refresh = 1;
  bool line_search = true;  // KINSOL's line search (false: full Newton steps)
  NewtonOptions::LinearSolver linear_solver = NewtonOptions::LinearSolver::automatic;  // the Newton matrix's LU
  NewtonOptions::Ordering ordering = NewtonOptions::Ordering::amd;  // KLU's fill-reducing ordering
  // Unknowns held at zero increment (3 g + 0, 1, 2 for grain g's x, y, theta): supports in tests,
  // walls later. Their rows are du = 0.
  std::vector<int> fixed_unknowns;
  // External forces as functions of path time, added to the model's constant external_force
  // (tests' loads, walls later): load(t, force) adds into force (one entry per grain).
  std::function<void(double, std::vector<Vec2>&)> external_load;
  // A loss of Hill's condition ends advance() (true) or is only counted (false).
  bool definiteness_ends_advance = true;
};

struct QuasiStaticStats {
  long increments = 0;           // accepted
  long rejected = 0;             // rejected increments (Newton failure, displacement cap, list expiry)
  long newton_solves = 0;        // KINSOL solves (proximal rounds)
  long newton_iterations = 0;
  long newton_failures = 0;      // solves that did not converge
  long linear_setups = 0;        // Jacobian evaluations = KLU factorisations
  long residual_evaluations = 0;
  long pattern_changes = 0;      // neighbour-list rebuilds (KLU analyses again)
  long proximal_backoffs = 0;    // rounds retried with a stiffer proximal term
  long definiteness_checks = 0;
  long definiteness_failures = 0;  // accepted increments whose tangent failed Hill's test
  long slips = 0, contacts_made = 0, contacts_lost = 0, menisci_formed = 0, menisci_ruptured = 0;
  double smallest_increment = 0.0, largest_increment = 0.0;
  // A free sample: the largest net moment of the residual [N m] taken off by the rigid-mode
  // balance (the contact law's torques R T leave sum delta T; quasistatic_solver.cpp).
  double largest_balancing_moment = 0.0;
  double wall_seconds = 0.0;
  std::vector<std::string> reasons;  // why increments were rejected or equilibrium lost (first 50)
  std::string to_json() const;
  // Sums another solver's counts (smallest and largest increments and the balancing moment: the
  // extremes; reasons: appended up to 50).
  QuasiStaticStats& operator+=(const QuasiStaticStats& other);
};

// The counts of QuasiStaticStats in one order (a checkpoint's).
const std::array<long QuasiStaticStats::*, 16>& quasistatic_count_fields();

struct AdvanceResult {
  enum class Status { reached, equilibrium_lost };
  Status status = Status::reached;
  double t = 0.0;      // the last committed path time
  std::string reason;  // equilibrium_lost: why (the hand-over to the dynamics would start here)
};

class QuasiStaticSolver {
 public:
  // Takes the model's grains, contacts (histories), neighbour list and settings as the committed
  // state at path time t0. The model must outlive the solver.
  QuasiStaticSolver(GranularModel& model, const QuasiStaticOptions& options = {}, double t0 = 0.0);
  ~QuasiStaticSolver();
  QuasiStaticSolver(const QuasiStaticSolver&) = delete;
  QuasiStaticSolver& operator=(const QuasiStaticSolver&) = delete;

  // Follows the path to t_target as equilibria, committing each accepted increment into the model
  // (positions, angles, contact histories and forces, boundary walk, settings and stress at the
  // path's controls); zero velocities (du / h with drag). Stops early with equilibrium_lost at a
  // limit point.
  AdvanceResult advance(double t_target, const std::function<Controls(double)>& controls);
  // A path breakpoint: the controls' slope changes, so the next increment is not predicted from
  // the last one.
  void new_segment();
  // The model's water changed between increments (liquid mode: a flow step moved water between
  // menisci, films and pores, and may have flooded pores or submerged menisci): the committed
  // histories are read again from the model.
  void water_changed();
  // Equilibrium at fixed controls from the committed state (the first solve of a run, or after
  // the model was changed from outside): as one increment of zero length.
  AdvanceResult equilibrate(const Controls& controls);

  double time() const;
  const QuasiStaticStats& stats() const;
  const QuasiStaticOptions& options() const;
  double force_scale() const;
  // The largest |F| / force_scale over the grains at the committed state (moments / R).
  double residual_norm() const;
  // The increments of the last accepted increment (3 per grain), for tests.
  const std::vector<double>& last_increment() const;
  // The system's Jacobian at increments `du` (3 per grain) and controls against central finite
  // differences of the residual with steps `relative_step` times each unknown's scale: the largest
  // |J - J_fd| over max |J| of its row (tests; the contact set and branches must not change within
  // the steps).
  double jacobian_error(const std::vector<double>& du, const Controls& controls, double relative_step = 1e-6);
  // dF/du at `du` as a dense row-major matrix (3 per grain squared; tests and diagnostics).
  std::vector<double> dense_jacobian(const std::vector<double>& du, const Controls& controls);
  // The residual F(du) at the given controls, without the proximal term (3 per grain: fx, fy, M).
  std::vector<double> residual(const std::vector<double>& du, const Controls& controls);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether the solver of `grains` grains (3 unknowns each) factorises its Newton matrix with
// UMFPACK under `choice` (auto decides by the size; otherwise KLU).
bool uses_umfpack(NewtonOptions::LinearSolver choice, int grains);

}  // namespace wetgrain::quasistatic
