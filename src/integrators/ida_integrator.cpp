// The IDA driver of the inertia-free DAE (ida_integrator.hpp): variable-order BDF on
// G(t, y, y') = D y' - f(t, y), Newton iterations with the System's analytic Jacobian in a CSR
// SUNSparseMatrix (cj D - J), factorised by KLU behind the CVODE driver's counting wrapper (and
// its Schur reduction on the positions); per-entry absolute tolerances; root finding for events,
// with the event protocol of cvode_integrator.hpp. What differs from CVODE is stated where it is.
#include "wetgrain/integrators/ida_integrator.hpp"

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <klu.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "driver_support.hpp"
#include "klu_schur_solver.hpp"
#include "wetgrain/system/jacobian_check.hpp"

namespace wetgrain {

static_assert(std::is_same<sunindextype, std::int64_t>::value, "SUNDIALS must be built with 64-bit indices");

namespace {

constexpr double machine_epsilon = std::numeric_limits<double>::epsilon();
using driver::entry_label;
using driver::owned_name;
using driver::WallClock;

using VectorOwner = std::unique_ptr<std::remove_pointer<N_Vector>::type, void (*)(N_Vector)>;

int sign_of(double v) { return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0); }

// A counter read inside a callback cannot fail on a live IDA memory; if it does, say so.
void check_counter(int flag) {
  if (flag < 0) throw std::runtime_error("IDA: reading a counter failed inside the Jacobian callback");
}

}  // namespace

struct IdaIntegrator::Impl {
  Impl(System& s, const IdaOptions& o, double t0);
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  System& system;
  IdaOptions options;
  const CvodeOptions& common;
  double t;

  SUNContext context = nullptr;
  void* ida = nullptr;
  N_Vector y = nullptr, yp = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver klu = nullptr;
  SUNLinearSolver counting_solver = nullptr;
  KluCounters klu_counters;

  int size = 0;
  std::vector<char> differential;  // per entry: 1 differential, 0 algebraic (a velocity)
  bool has_algebraic = false;
  int registered_roots = 0;
  std::vector<int> root_info, root_directions;
  SparsityPattern analysed_pattern;

  bool restart_pending = true;
  bool session_has_stepped = false;
  bool stop_requested = false;
  InterruptTest interrupt;              // set_interrupt: asked before every residual evaluation and factorisation
  bool resume_after_interrupt = false;  // IDA failed on purpose there: re-initialise first
  double target = 0.0, call_start = 0.0;
  double burst_time = 0.0;
  int burst_events = 0;
  long ic_solves = 0;
  int flip_rounds = 0;     // rounds of restart flips at flip_time
  double flip_time = 0.0;
  std::vector<int> fired_in_burst;  // per root: events handled at burst_time
  // The System's J kept between setups (jacobian_reuse_steps): valid until a restart.
  std::vector<double> kept_jacobian;
  bool jacobian_kept = false;
  long kept_at_step = 0, kept_at_failures = 0;

  CvodeStats banked;
  mutable CvodeStats totals;
  mutable std::exception_ptr callback_error;
  mutable std::string ida_message;

  void build();
  void destroy();
  void load_state_from_system();
  void register_roots();
  CvodeStats read_session() const;
  void bank_session();
  void reinitialise(bool from_system = true);
  void reallocate();
  AdvanceResult advance_to(double t_out);
  bool restart();
  bool check_zero_roots(const std::vector<double>& g);
  void handle_event(const int* found_by_ida);
  double time_resolution() const;
  bool fresh_jacobian_needed() const;

  [[noreturn]] void fail(const std::string& call, long flag, const std::string& flag_name, double at) const;
  void check(int flag, const char* call) const;
  void check_linear(int flag, const char* call) const;
  void check_solver(int flag, const char* call) const;

  static int residual_callback(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* data);
  static int jacobian_callback(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix jacobian,
                               void* data, N_Vector, N_Vector, N_Vector);
  static int root_callback(realtype t, N_Vector y, N_Vector yp, realtype* g, void* data);
  static void error_callback(int code, const char* module, const char* function, char* message, void* data);
};

IdaIntegrator::Impl::Impl(System& s, const IdaOptions& o, double t0)
    : system(s), options(o), common(options.common), t(t0) {
  driver::validate_options(common, t0, "IdaIntegrator");
  if (SUNContext_Create(nullptr, &context) != 0) throw std::runtime_error("IdaIntegrator: SUNContext_Create failed");
}

IdaIntegrator::Impl::~Impl() {
  destroy();
  if (context != nullptr) SUNContext_Free(&context);
}

void IdaIntegrator::Impl::destroy() {
  if (ida != nullptr) IDAFree(&ida);
  if (counting_solver != nullptr) SUNLinSolFree(counting_solver);
  if (klu != nullptr) SUNLinSolFree(klu);
  if (matrix != nullptr) SUNMatDestroy(matrix);
  if (y != nullptr) N_VDestroy(y);
  if (yp != nullptr) N_VDestroy(yp);
  ida = nullptr;
  counting_solver = klu = nullptr;
  matrix = nullptr;
  y = yp = nullptr;
  klu_counters.klu = nullptr;
}

void IdaIntegrator::Impl::build() {
  size = system.size();
  if (size <= 0) throw std::invalid_argument("IdaIntegrator: the system has no state");
  const SparsityPattern& pattern = system.pattern();
  const std::string defect = pattern_defect(pattern, size);
  if (!defect.empty()) throw std::invalid_argument("IdaIntegrator: invalid Jacobian pattern: " + defect);

  const std::vector<std::pair<int, int>> pairs = system.kinematic_pairs();
  differential.assign(static_cast<std::size_t>(size), 1);
  std::vector<int> positions;
  for (const auto& [position, velocity] : pairs) {
    differential[static_cast<std::size_t>(velocity)] = 0;
    positions.push_back(position);
  }
  has_algebraic = !pairs.empty();

  y = N_VNew_Serial(size, context);
  yp = N_VNew_Serial(size, context);
  if (y == nullptr || yp == nullptr) throw std::runtime_error("IdaIntegrator: N_VNew_Serial failed");
  load_state_from_system();

  ida = IDACreate(context);
  if (ida == nullptr) throw std::runtime_error("IdaIntegrator: IDACreate failed");
  check(IDASetErrHandlerFn(ida, error_callback, this), "IDASetErrHandlerFn");
  check(IDAInit(ida, residual_callback, t, y, yp), "IDAInit");
  check(IDASetUserData(ida, this), "IDASetUserData");
  {
    VectorOwner atol(N_VNew_Serial(size, context), N_VDestroy);
    VectorOwner id(N_VNew_Serial(size, context), N_VDestroy);
    if (!atol || !id) throw std::runtime_error("IdaIntegrator: N_VNew_Serial failed");
    driver::read_tolerances(system, N_VGetArrayPointer(atol.get()), size, "IdaIntegrator");
    check(IDASVtolerances(ida, common.rtol, atol.get()), "IDASVtolerances");
    double* d = N_VGetArrayPointer(id.get());
    for (int i = 0; i < size; ++i) d[i] = differential[static_cast<std::size_t>(i)] ? 1.0 : 0.0;
    check(IDASetId(ida, id.get()), "IDASetId");
    if (has_algebraic && options.suppress_algebraic_errors) check(IDASetSuppressAlg(ida, SUNTRUE), "IDASetSuppressAlg");
  }

  matrix = SUNSparseMatrix(size, size, pattern.nonzeros(), CSR_MAT, context);
  if (matrix == nullptr) throw std::runtime_error("IdaIntegrator: SUNSparseMatrix failed");
  klu = SUNLinSol_KLU(y, matrix, context);
  if (klu == nullptr) throw std::runtime_error("IdaIntegrator: SUNLinSol_KLU failed");
  check_solver(SUNLinSol_KLUSetOrdering(klu, 0), "SUNLinSol_KLUSetOrdering");  // AMD, as for CVODE
  SUNLinSol_KLUGetCommon(klu)->tol = common.klu_pivot_tolerance;
  klu_counters.klu = klu;
  klu_counters.interrupt = &interrupt;
  klu_counters.min_rgrowth = common.klu_min_rgrowth;
  klu_counters.scaled_rows = positions;
  configure_schur(klu_counters.schur, common.eliminate_positions ? pairs : std::vector<std::pair<int, int>>{}, size,
                  common.refine_solves, common.klu_pivot_tolerance, common.umfpack);
  klu_counters.umfpack.enabled = common.umfpack && !common.eliminate_positions;  // UMFPACK on the whole matrix
  counting_solver = make_counting_solver(context, klu_counters);
  check_linear(IDASetLinearSolver(ida, counting_solver, matrix), "IDASetLinearSolver");
  check_linear(IDASetJacFn(ida, jacobian_callback), "IDASetJacFn");

  check(IDASetMaxNumSteps(ida, common.max_steps_per_call), "IDASetMaxNumSteps");
  check(IDASetMaxOrd(ida, common.max_order), "IDASetMaxOrd");
  check(IDASetDeltaCjLSetup(ida, common.delta_gamma_max_setup), "IDASetDeltaCjLSetup");
  if (common.max_step > 0.0) check(IDASetMaxStep(ida, common.max_step), "IDASetMaxStep");
  if (common.initial_step > 0.0) check(IDASetInitStep(ida, common.initial_step), "IDASetInitStep");
  register_roots();

  analysed_pattern = pattern;
  session_has_stepped = false;
  restart_pending = true;
  jacobian_kept = false;
}

// y from the System; y' a first guess for IDACalcIC: f on the differential entries (exact for
// them once the velocities are consistent), zero on the velocities (their y' is not used).
void IdaIntegrator::Impl::load_state_from_system() {
  double* values = N_VGetArrayPointer(y);
  system.state(values);
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream msg;
      msg << "IdaIntegrator: state entry " << entry_label(system, i) << " is " << values[i] << " at t = " << t;
      throw std::invalid_argument(msg.str());
    }
  }
  double* d = N_VGetArrayPointer(yp);
  ++banked.rhs_evaluations;
  if (system.rhs(t, values, d) != 0) {
    std::ostringstream msg;
    msg << "IdaIntegrator: the right-hand side fails at the state of t = " << t;
    throw std::runtime_error(msg.str());
  }
  for (int i = 0; i < size; ++i) {
    if (!differential[static_cast<std::size_t>(i)]) d[i] = 0.0;
  }
}

void IdaIntegrator::Impl::register_roots() {
  const int count = system.root_count();
  if (count < 0) throw std::invalid_argument("IdaIntegrator: negative root_count()");
  check(IDARootInit(ida, count, count > 0 ? root_callback : nullptr), "IDARootInit");
  registered_roots = count;
  root_info.assign(count, 0);
  root_directions.assign(count, 0);
  if (count == 0) return;
  system.root_directions(root_directions.data());
  driver::check_root_directions(root_directions, "IdaIntegrator");
  check(IDASetRootDirection(ida, root_directions.data()), "IDASetRootDirection");
  check(IDASetNoInactiveRootWarn(ida), "IDASetNoInactiveRootWarn");
}

CvodeStats IdaIntegrator::Impl::read_session() const {
  CvodeStats s;
  if (ida == nullptr || !session_has_stepped) return s;
  long linear_residuals = 0;
  check(IDAGetNumSteps(ida, &s.steps), "IDAGetNumSteps");
  check(IDAGetNumResEvals(ida, &s.rhs_evaluations), "IDAGetNumResEvals");
  check(IDAGetNumLinSolvSetups(ida, &s.linear_setups), "IDAGetNumLinSolvSetups");
  check(IDAGetNumErrTestFails(ida, &s.error_test_failures), "IDAGetNumErrTestFails");
  check(IDAGetNumNonlinSolvIters(ida, &s.newton_iterations), "IDAGetNumNonlinSolvIters");
  check(IDAGetNumNonlinSolvConvFails(ida, &s.newton_convergence_failures), "IDAGetNumNonlinSolvConvFails");
  check(IDAGetNumGEvals(ida, &s.root_function_evaluations), "IDAGetNumGEvals");
  // jacobian_evaluations: the System's J evaluated afresh, counted by the callback (IDA's own
  // count is of its setups, linear_setups here).
  check_linear(IDAGetNumLinResEvals(ida, &linear_residuals), "IDAGetNumLinResEvals");
  s.rhs_evaluations += linear_residuals;
  return s;
}

void IdaIntegrator::Impl::bank_session() {
  banked += read_session();
  session_has_stepped = false;
}

// from_system: the state is the System's (after an event); otherwise the one in y, yp (after an interrupt).
void IdaIntegrator::Impl::reinitialise(bool from_system) {
  double last_step = 0.0;
  if (session_has_stepped && common.restart_step_fraction > 0.0) check(IDAGetLastStep(ida, &last_step), "IDAGetLastStep");
  bank_session();
  if (from_system) load_state_from_system();
  check(IDAReInit(ida, t, y, yp), "IDAReInit");
  jacobian_kept = false;
  check(IDASetInitStep(ida, last_step > 0.0 ? common.restart_step_fraction * last_step : common.initial_step),
        "IDASetInitStep");
  register_roots();
  ++banked.reinitialisations;
  restart_pending = true;
}

void IdaIntegrator::Impl::reallocate() {
  fired_in_burst.assign(fired_in_burst.size(), 0);  // the roots' indices change with the layout
  bank_session();
  destroy();
  build();
  ++banked.reallocations;
  ++banked.reinitialisations;
}


// Whether the Jacobian callback evaluates the System's J afresh (IdaOptions::jacobian_reuse_steps).
bool IdaIntegrator::Impl::fresh_jacobian_needed() const {
  if (!jacobian_kept || options.jacobian_reuse_steps <= 0) return true;
  long steps = 0, failures = 0;
  check_counter(IDAGetNumSteps(ida, &steps));
  check_counter(IDAGetNumNonlinSolvConvFails(ida, &failures));
  return failures != kept_at_failures || steps - kept_at_step >= options.jacobian_reuse_steps;
}

double IdaIntegrator::Impl::time_resolution() const { return driver::time_resolution(t, target, call_start); }

void IdaIntegrator::Impl::handle_event(const int* found_by_ida) {
  const bool same_time = burst_events > 0 && std::abs(t - burst_time) <= time_resolution();
  if (!same_time) {
    burst_time = t;
    burst_events = 0;
    fired_in_burst.assign(static_cast<std::size_t>(registered_roots), 0);
  }
  fired_in_burst.resize(static_cast<std::size_t>(registered_roots), 0);
  // A root that has fired max_flip_rounds times at this one time (a contact whose stick and slip
  // modes are each inconsistent with the velocities the other gives) is left as it is: its event
  // is not handled again at this time, and IDA goes on with the mode it has (unresolved_flips).
  std::vector<int> found(found_by_ida, found_by_ida + registered_roots);
  bool any = false, dropped = false;
  for (int k = 0; k < registered_roots; ++k) {
    if (found[k] == 0) continue;
    if (fired_in_burst[static_cast<std::size_t>(k)] >= options.max_flip_rounds) {
      found[k] = 0;
      dropped = true;
    } else {
      ++fired_in_burst[static_cast<std::size_t>(k)];
      any = true;
    }
  }
  if (dropped) ++banked.unresolved_flips;
  if (!any) return;
  ++banked.roots_found;
  ++burst_events;
  if (burst_events > common.max_events_at_same_time) {
    driver::throw_event_storm("IdaIntegrator", burst_events, t, found.data(), registered_roots, "");
  }
  const EventOutcome outcome = system.handle_events(t, N_VGetArrayPointer(y), found.data());
  driver::act_on_outcome(*this, outcome, "IdaIntegrator");
}

// At every (re)start: the velocities are made consistent with force balance (IDACalcIC), which
// moves them at once. A root function that this moves across zero is an event here and now (the
// crossing happened in the jump, not in time); roots that are exactly zero are probed as in the
// CVODE driver. Returns whether an event was handled.
bool IdaIntegrator::Impl::restart() {
  restart_pending = false;
  std::vector<double> before(static_cast<std::size_t>(registered_roots));
  if (registered_roots > 0) {
    system.roots(t, N_VGetArrayPointer(y), before.data());
    ++banked.root_function_evaluations;
  }
  if (has_algebraic) {
    // tout1 only sizes CalcIC's own step (h = 0.001 (tout1 - t)).
    const double span = target > t ? target - t : std::max(std::abs(t), 1.0) * 1e-6;
    session_has_stepped = true;
    ++ic_solves;
    const int flag = IDACalcIC(ida, IDA_YA_YDP_INIT, t + span);
    if (flag < 0 && interrupt.happened) return false;  // y, yp as they were: advance_to returns
    if (flag < 0) {
      std::ostringstream call;
      call.precision(15);
      call << "IDACalcIC (force balance for the velocities at t = " << t << ")";
      fail(call.str(), flag, owned_name(IDAGetReturnFlagName(flag), flag), t);
    }
    check(IDAGetConsistentIC(ida, y, yp), "IDAGetConsistentIC");
  }
  if (registered_roots == 0) return false;
  std::vector<double> after(static_cast<std::size_t>(registered_roots));
  system.roots(t, N_VGetArrayPointer(y), after.data());
  ++banked.root_function_evaluations;
  std::vector<int> found(static_cast<std::size_t>(registered_roots), 0);
  bool any = false;
  for (int k = 0; k < registered_roots; ++k) {
    const int was = sign_of(before[k]), now = sign_of(after[k]);
    if (was != 0 && now != 0 && was != now && (root_directions[k] == 0 || root_directions[k] == now)) {
      found[k] = now;
      any = true;
    }
  }
  if (any) {
    if (flip_rounds > 0 && std::abs(t - flip_time) <= time_resolution()) {
      ++flip_rounds;
    } else {
      flip_time = t;
      flip_rounds = 1;
    }
    if (flip_rounds <= options.max_flip_rounds) {
      ++banked.restart_flips;
      handle_event(found.data());
      if (restart_pending || stop_requested) return true;  // re-initialised: the next restart looks again
      // Nothing was re-initialised (a closest approach, say): the roots exactly zero at this
      // restart must still be probed, or IDA would deactivate them and miss their crossing.
      system.roots(t, N_VGetArrayPointer(y), after.data());
      ++banked.root_function_evaluations;
      check_zero_roots(after);
      return true;
    }
    ++banked.unresolved_flips;
  }
  return check_zero_roots(after);
}

bool IdaIntegrator::Impl::check_zero_roots(const std::vector<double>& g) {
  if (std::none_of(g.begin(), g.end(), [](double v) { return v == 0.0; })) return false;
  // The probe moves the differential entries along y' and keeps the velocities.
  const std::vector<int> found =
      driver::probe_zero_roots(system, t, target, common.rtol, size, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                               &differential, g, root_directions, banked.root_function_evaluations);
  if (found.empty()) return false;
  handle_event(found.data());
  return true;
}

AdvanceResult IdaIntegrator::Impl::advance_to(double t_out) {
  WallClock clock(banked.wall_seconds);
  if (!std::isfinite(t_out) || t_out < t) {
    std::ostringstream msg;
    msg.precision(15);
    msg << "IdaIntegrator::advance_to(" << t_out << "): the integrator is at t = " << t << " and only goes forward";
    throw std::invalid_argument(msg.str());
  }
  target = t_out;
  call_start = t;
  stop_requested = false;
  driver::reinitialise_after_interrupt(*this);
  while (!stop_requested) {
    if (t >= t_out) break;
    if (restart_pending && restart()) continue;
    // A callback refused on purpose inside IDACalcIC: y, yp are the restart's state.
    if (interrupt.happened) return driver::interrupted_at(*this, t, ida_message);
    if (t_out - t <= 4.0 * machine_epsilon * std::max(std::abs(t), std::abs(t_out))) {
      t = t_out;  // a few ulps: nothing changes measurably (IDA would refuse: IDA_TOO_CLOSE)
      break;
    }
    realtype internal_time = t;
    check(IDAGetCurrentTime(ida, &internal_time), "IDAGetCurrentTime");
    if (!session_has_stepped || t_out > internal_time) check(IDASetStopTime(ida, t_out), "IDASetStopTime");
    session_has_stepped = true;
    realtype reached = t;
    const int flag = IDASolve(ida, t_out, &reached, y, yp, IDA_NORMAL);
    // or inside a step: IDA returned the last completed step's y, yp.
    if (flag < 0 && interrupt.happened) return driver::interrupted_at(*this, reached, ida_message);
    if (flag < 0) {
      std::ostringstream call;
      call.precision(15);
      call << "IDASolve (advancing from t = " << t << " to " << t_out << ")";
      fail(call.str(), flag, owned_name(IDAGetReturnFlagName(flag), flag), reached);
    }
    if (flag == IDA_ROOT_RETURN) {
      t = reached;
      check(IDAGetRootInfo(ida, root_info.data()), "IDAGetRootInfo");
      handle_event(root_info.data());
      continue;
    }
    t = t_out;
  }
  system.observe(t, N_VGetArrayPointer(y));
  return stop_requested ? AdvanceResult::stopped_by_event : AdvanceResult::reached_output_time;
}

void IdaIntegrator::Impl::fail(const std::string& call, long flag, const std::string& flag_name, double at) const {
  std::ostringstream msg;
  msg.precision(15);
  msg << "IDA: " << call << " failed with " << flag_name << " (" << flag << ") at t = " << at;
  if (!ida_message.empty()) msg << ": " << ida_message;
  ida_message.clear();
  driver::throw_failure(msg.str(), callback_error);
}

void IdaIntegrator::Impl::check(int flag, const char* call) const {
  if (flag < 0) fail(call, flag, owned_name(IDAGetReturnFlagName(flag), flag), t);
}

void IdaIntegrator::Impl::check_linear(int flag, const char* call) const {
  if (flag != IDALS_SUCCESS) fail(call, flag, owned_name(IDAGetLinReturnFlagName(flag), flag), t);
}

void IdaIntegrator::Impl::check_solver(int flag, const char* call) const {
  if (flag != SUNLS_SUCCESS) fail(call, flag, "SUNLinearSolver error", t);
}

// G = D y' - f(t, y): y' - f on the differential entries, -F/m (force balance) on the velocities.
int IdaIntegrator::Impl::residual_callback(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* data) {
  auto* self = static_cast<Impl*>(data);
  try {
    if (self->interrupt.ask()) {
      return -1;  // unrecoverable: IDA returns at once with the last completed step
    }
    double* rr = N_VGetArrayPointer(r);
    const double* d = N_VGetArrayPointer(yp);
    const int flag = self->system.rhs(t, N_VGetArrayPointer(y), rr);
    if (flag != 0) return flag;
    for (int i = 0; i < self->size; ++i) rr[i] = self->differential[static_cast<std::size_t>(i)] ? d[i] - rr[i] : -rr[i];
    return 0;
  } catch (...) {
    self->callback_error = std::current_exception();
    return -1;
  }
}

// cj D - J, with the position rows divided by cj (klu_schur_solver.hpp, KluCounters::scaled_rows).
int IdaIntegrator::Impl::jacobian_callback(realtype t, realtype cj, N_Vector y, N_Vector, N_Vector,
                                           SUNMatrix jacobian, void* data, N_Vector, N_Vector, N_Vector) {
  auto* self = static_cast<Impl*>(data);
  try {
    if (self->interrupt.ask()) return -1;  // unrecoverable, as in the rhs callback
    const SparsityPattern& pattern = self->system.pattern();
    const sunindextype nonzeros = pattern.nonzeros();
    double* values = driver::write_pattern(pattern, self->analysed_pattern, jacobian);
    if (!self->fresh_jacobian_needed()) {
      std::copy(self->kept_jacobian.begin(), self->kept_jacobian.end(), values);
    } else {
      const int flag = self->system.jacobian(t, N_VGetArrayPointer(y), values);
      if (flag != 0) return flag;
      ++self->banked.jacobian_evaluations;
      if (self->options.jacobian_reuse_steps > 0) {
        self->kept_jacobian.assign(values, values + nonzeros);
        self->jacobian_kept = true;
        check_counter(IDAGetNumSteps(self->ida, &self->kept_at_step));
        check_counter(IDAGetNumNonlinSolvConvFails(self->ida, &self->kept_at_failures));
      }
    }
    for (int row = 0; row < self->size; ++row) {
      const bool diff = self->differential[static_cast<std::size_t>(row)] != 0;
      for (std::int64_t k = pattern.row_start[row]; k < pattern.row_start[row + 1]; ++k) {
        values[k] = -values[k] + (diff && pattern.columns[k] == row ? cj : 0.0);
      }
    }
    const double scale = 1.0 / cj;
    for (const int row : self->klu_counters.scaled_rows) {
      for (std::int64_t k = pattern.row_start[row]; k < pattern.row_start[row + 1]; ++k) values[k] *= scale;
    }
    self->klu_counters.rhs_row_scale = scale;
    return 0;
  } catch (...) {
    self->callback_error = std::current_exception();
    return -1;
  }
}

int IdaIntegrator::Impl::root_callback(realtype t, N_Vector y, N_Vector, realtype* g, void* data) {
  auto* self = static_cast<Impl*>(data);
  try {
    self->system.roots(t, N_VGetArrayPointer(y), g);
    return 0;
  } catch (...) {
    self->callback_error = std::current_exception();
    return -1;
  }
}

void IdaIntegrator::Impl::error_callback(int code, const char* module, const char* function, char* message,
                                         void* data) {
  auto* self = static_cast<Impl*>(data);
  driver::note_message(code == IDA_WARNING, module, function, message, "IDA", self->banked.warnings, self->ida_message);
}

IdaIntegrator::IdaIntegrator(System& system, const IdaOptions& options, double initial_time)
    : impl_(std::make_unique<Impl>(system, options, initial_time)) {
  impl_->build();
}

IdaIntegrator::~IdaIntegrator() = default;

double IdaIntegrator::time() const { return impl_->t; }

AdvanceResult IdaIntegrator::advance_to(double t_out) { return impl_->advance_to(t_out); }

const CvodeStats& IdaIntegrator::stats() const {
  const Impl& m = *impl_;
  driver::total_stats(m.totals, m.banked, m.read_session(), m.klu_counters);
  return m.totals;
}

std::vector<double> IdaIntegrator::state() const {
  const double* values = N_VGetArrayPointer(impl_->y);
  return std::vector<double>(values, values + impl_->size);
}

long IdaIntegrator::initial_condition_solves() const { return impl_->ic_solves; }

void IdaIntegrator::set_interrupt(std::function<bool()> asked) { impl_->interrupt.asked = std::move(asked); }

}  // namespace wetgrain
