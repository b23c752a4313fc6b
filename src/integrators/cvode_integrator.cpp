// The CVODE driver: with its Newton solver (klu_schur_solver.cpp) the only code that includes
// SUNDIALS headers; no public header does. Method: variable-order (1..5) BDF, Newton iterations
// with the System's analytic Jacobian in a CSR SUNSparseMatrix, factorised by KLU (AMD ordering);
// per-entry absolute tolerances and one relative tolerance; root finding for events
// (docs/theory/integration.md). The facts about SUNDIALS 6.4.1 that shape it are stated where they
// are used; the event protocol is described in cvode_integrator.hpp.
#include "wetgrain/integrators/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <klu.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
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

// The pattern's 64-bit indices go into the SUNMatrix's index arrays unchanged.
static_assert(std::is_same<sunindextype, std::int64_t>::value,
              "SUNDIALS must be built with 64-bit indices (sunindextype = int64_t)");
static_assert(std::is_same<realtype, double>::value, "SUNDIALS must be built in double precision");

namespace {

constexpr double machine_epsilon = std::numeric_limits<double>::epsilon();
using driver::entry_label;
using driver::owned_name;
using driver::WallClock;

}  // namespace

std::string CvodeStats::to_json() const {
  std::ostringstream out;
  out << "{\"steps\": " << steps << ", \"rhs_evaluations\": " << rhs_evaluations
      << ", \"jacobian_evaluations\": " << jacobian_evaluations << ", \"linear_setups\": " << linear_setups
      << ", \"newton_iterations\": " << newton_iterations
      << ", \"newton_convergence_failures\": " << newton_convergence_failures
      << ", \"error_test_failures\": " << error_test_failures
      << ", \"root_function_evaluations\": " << root_function_evaluations << ", \"roots_found\": " << roots_found
      << ", \"reinitialisations\": " << reinitialisations << ", \"reallocations\": " << reallocations
      << ", \"switches_without_restart\": " << switches_without_restart
      << ", \"klu_analyses\": " << klu_analyses << ", \"klu_factorisations\": " << klu_factorisations
      << ", \"klu_full_factorisations\": " << klu_full_factorisations
      << ", \"warnings\": " << warnings << ", \"restart_flips\": " << restart_flips
      << ", \"unresolved_flips\": " << unresolved_flips;
  out.precision(6);
  out << ", \"wall_seconds\": " << wall_seconds << "}";
  return out.str();
}

CvodeStats& CvodeStats::operator+=(const CvodeStats& s) {
  steps += s.steps;
  rhs_evaluations += s.rhs_evaluations;
  jacobian_evaluations += s.jacobian_evaluations;
  linear_setups += s.linear_setups;
  newton_iterations += s.newton_iterations;
  newton_convergence_failures += s.newton_convergence_failures;
  error_test_failures += s.error_test_failures;
  root_function_evaluations += s.root_function_evaluations;
  roots_found += s.roots_found;
  reinitialisations += s.reinitialisations;
  reallocations += s.reallocations;
  switches_without_restart += s.switches_without_restart;
  klu_analyses += s.klu_analyses;
  klu_factorisations += s.klu_factorisations;
  klu_full_factorisations += s.klu_full_factorisations;
  warnings += s.warnings;
  restart_flips += s.restart_flips;
  unresolved_flips += s.unresolved_flips;
  wall_seconds += s.wall_seconds;
  return *this;
}

struct CvodeIntegrator::Impl {
  Impl(System& s, const CvodeOptions& o, double t0);
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  System& system;
  CvodeOptions options;
  double t;  // the time of the state in y

  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver klu = nullptr;
  SUNLinearSolver counting_solver = nullptr;
  KluCounters klu_counters;

  int size = 0;
  int registered_roots = 0;
  std::vector<int> root_info, root_directions;
  SparsityPattern analysed_pattern;  // what the SUNMatrix and KLU's analysis were set up for

  bool restart_pending = true;       // the roots must be looked at before CVODE starts
  bool session_has_stepped = false;  // CVode was called since the last (re)initialisation
  bool stop_requested = false;
  InterruptTest interrupt;                 // set_interrupt: asked before every rhs evaluation and factorisation
  bool resume_after_interrupt = false;     // CVODE failed on purpose there: re-initialise first
  double target = 0.0, call_start = 0.0;  // of the current advance_to
  double burst_time = 0.0;
  int burst_events = 0;

  CvodeStats banked;  // finished sessions plus the driver's own counters
  mutable CvodeStats totals;
  // Kept by the callbacks for the next failure report; mutable so that const readers can fail too.
  mutable std::exception_ptr callback_error;  // thrown by the System inside a CVODE callback
  mutable std::string cvode_message;          // CVODE's last error message

  void build();
  void destroy();
  void load_state_from_system();
  void register_roots();
  void bank_session();
  CvodeStats read_session() const;
  void reinitialise(bool from_system = true);
  void reallocate();
  AdvanceResult advance_to(double t_out);
  bool check_roots_at_restart();
  void handle_event(const int* found);
  double time_resolution() const;

  [[noreturn]] void fail(const std::string& call, long flag, const std::string& flag_name, double at) const;
  void check(int flag, const char* call) const;
  void check_linear(int flag, const char* call) const;
  void check_solver(int flag, const char* call) const;

  static int rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* data);
  static int jacobian_callback(realtype t, N_Vector y, N_Vector fy, SUNMatrix jacobian, void* data,
                               N_Vector, N_Vector, N_Vector);
  static int root_callback(realtype t, N_Vector y, realtype* g, void* data);
  static void error_callback(int code, const char* module, const char* function, char* message, void* data);
};

CvodeIntegrator::Impl::Impl(System& s, const CvodeOptions& o, double t0) : system(s), options(o), t(t0) {
  driver::validate_options(options, t0, "CvodeIntegrator");
  if (SUNContext_Create(nullptr, &context) != 0) throw std::runtime_error("CvodeIntegrator: SUNContext_Create failed");
}

CvodeIntegrator::Impl::~Impl() {
  destroy();
  if (context != nullptr) SUNContext_Free(&context);
}

void CvodeIntegrator::Impl::destroy() {
  if (cvode != nullptr) CVodeFree(&cvode);
  if (counting_solver != nullptr) SUNLinSolFree(counting_solver);
  if (klu != nullptr) SUNLinSolFree(klu);
  if (matrix != nullptr) SUNMatDestroy(matrix);
  if (y != nullptr) N_VDestroy(y);
  cvode = nullptr;
  counting_solver = klu = nullptr;
  matrix = nullptr;
  y = nullptr;
  klu_counters.klu = nullptr;
}

void CvodeIntegrator::Impl::build() {
  size = system.size();
  if (size <= 0) throw std::invalid_argument("CvodeIntegrator: the system has no state");
  const SparsityPattern& pattern = system.pattern();
  const std::string defect = pattern_defect(pattern, size);
  if (!defect.empty()) throw std::invalid_argument("CvodeIntegrator: invalid Jacobian pattern: " + defect);

  y = N_VNew_Serial(size, context);
  if (y == nullptr) throw std::runtime_error("CvodeIntegrator: N_VNew_Serial failed");
  load_state_from_system();

  cvode = CVodeCreate(CV_BDF, context);
  if (cvode == nullptr) throw std::runtime_error("CvodeIntegrator: CVodeCreate failed");
  check(CVodeSetErrHandlerFn(cvode, error_callback, this), "CVodeSetErrHandlerFn");
  check(CVodeInit(cvode, rhs_callback, t, y), "CVodeInit");
  check(CVodeSetUserData(cvode, this), "CVodeSetUserData");

  {
    // CVODE copies the absolute tolerances, so this vector lives only here.
    std::unique_ptr<std::remove_pointer<N_Vector>::type, void (*)(N_Vector)> atol(N_VNew_Serial(size, context),
                                                                                   N_VDestroy);
    if (!atol) throw std::runtime_error("CvodeIntegrator: N_VNew_Serial failed");
    driver::read_tolerances(system, N_VGetArrayPointer(atol.get()), size, "CvodeIntegrator");
    check(CVodeSVtolerances(cvode, options.rtol, atol.get()), "CVodeSVtolerances");
  }

  matrix = SUNSparseMatrix(size, size, pattern.nonzeros(), CSR_MAT, context);
  if (matrix == nullptr) throw std::runtime_error("CvodeIntegrator: SUNSparseMatrix failed");
  klu = SUNLinSol_KLU(y, matrix, context);
  if (klu == nullptr) throw std::runtime_error("CvodeIntegrator: SUNLinSol_KLU failed");
  // AMD (0) factors ~6x faster than the default COLAMD on DEM-like patterns (measured).
  check_solver(SUNLinSol_KLUSetOrdering(klu, 0), "SUNLinSol_KLUSetOrdering");
  // Partial-pivoting threshold. In I - gamma J of a stiff mechanical system the off-diagonal
  // gamma K/m dwarfs the unit diagonal of the position rows, so KLU's default (1e-3) pivots off
  // the diagonal and destroys the AMD ordering: measured on the 592-grain sample (5760 unknowns)
  // 1.9e6 entries in L+U instead of 3.4e5 and 330 ms per factorisation instead of 30.
  SUNLinSol_KLUGetCommon(klu)->tol = options.klu_pivot_tolerance;
  klu_counters.klu = klu;
  klu_counters.interrupt = &interrupt;
  klu_counters.min_rgrowth = options.klu_min_rgrowth;
  configure_schur(klu_counters.schur,
                  options.eliminate_positions ? system.kinematic_pairs() : std::vector<std::pair<int, int>>{}, size,
                  options.refine_solves, options.klu_pivot_tolerance, options.umfpack);
  klu_counters.umfpack.enabled = options.umfpack && !options.eliminate_positions;  // UMFPACK on the whole matrix
  counting_solver = make_counting_solver(context, klu_counters);
  check_linear(CVodeSetLinearSolver(cvode, counting_solver, matrix), "CVodeSetLinearSolver");
  check_linear(CVodeSetJacFn(cvode, jacobian_callback), "CVodeSetJacFn");

  check(CVodeSetMaxNumSteps(cvode, options.max_steps_per_call), "CVodeSetMaxNumSteps");
  check(CVodeSetMaxOrd(cvode, options.max_order), "CVodeSetMaxOrd");
  if (options.stability_limit_detection) check(CVodeSetStabLimDet(cvode, SUNTRUE), "CVodeSetStabLimDet");
  // How far gamma = h beta may drift before CVODE sets the Newton matrix up again: every setup is
  // a KLU factorisation, the dominant cost on large samples.
  check(CVodeSetDeltaGammaMaxLSetup(cvode, options.delta_gamma_max_setup), "CVodeSetDeltaGammaMaxLSetup");
  if (options.max_step > 0.0) check(CVodeSetMaxStep(cvode, options.max_step), "CVodeSetMaxStep");
  if (options.initial_step > 0.0) check(CVodeSetInitStep(cvode, options.initial_step), "CVodeSetInitStep");
  register_roots();

  analysed_pattern = pattern;
  session_has_stepped = false;
  restart_pending = true;
}

void CvodeIntegrator::Impl::load_state_from_system() {
  double* values = N_VGetArrayPointer(y);
  system.state(values);
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream msg;
      msg << "CvodeIntegrator: state entry " << entry_label(system, i) << " is " << values[i] << " at t = " << t;
      throw std::invalid_argument(msg.str());
    }
  }
}

void CvodeIntegrator::Impl::register_roots() {
  const int count = system.root_count();
  if (count < 0) throw std::invalid_argument("CvodeIntegrator: negative root_count()");
  check(CVodeRootInit(cvode, count, count > 0 ? root_callback : nullptr), "CVodeRootInit");
  registered_roots = count;
  root_info.assign(count, 0);
  root_directions.assign(count, 0);
  if (count == 0) return;
  system.root_directions(root_directions.data());
  driver::check_root_directions(root_directions, "CvodeIntegrator");
  check(CVodeSetRootDirection(cvode, root_directions.data()), "CVodeSetRootDirection");
  // The driver looks at roots that are zero at a restart itself (check_roots_at_restart).
  check(CVodeSetNoInactiveRootWarn(cvode), "CVodeSetNoInactiveRootWarn");
}

CvodeStats CvodeIntegrator::Impl::read_session() const {
  CvodeStats s;
  // Until CVode runs after CVodeReInit the linear solver's counters still hold the previous
  // session's values (CVODE zeroes them lazily, in its first step): they were banked already.
  if (cvode == nullptr || !session_has_stepped) return s;
  long linear_rhs = 0;
  check(CVodeGetNumSteps(cvode, &s.steps), "CVodeGetNumSteps");
  check(CVodeGetNumRhsEvals(cvode, &s.rhs_evaluations), "CVodeGetNumRhsEvals");
  check(CVodeGetNumLinSolvSetups(cvode, &s.linear_setups), "CVodeGetNumLinSolvSetups");
  check(CVodeGetNumErrTestFails(cvode, &s.error_test_failures), "CVodeGetNumErrTestFails");
  check(CVodeGetNumNonlinSolvIters(cvode, &s.newton_iterations), "CVodeGetNumNonlinSolvIters");
  check(CVodeGetNumNonlinSolvConvFails(cvode, &s.newton_convergence_failures),
              "CVodeGetNumNonlinSolvConvFails");
  check(CVodeGetNumGEvals(cvode, &s.root_function_evaluations), "CVodeGetNumGEvals");
  check_linear(CVodeGetNumJacEvals(cvode, &s.jacobian_evaluations), "CVodeGetNumJacEvals");
  check_linear(CVodeGetNumLinRhsEvals(cvode, &linear_rhs), "CVodeGetNumLinRhsEvals");
  s.rhs_evaluations += linear_rhs;  // zero with an analytic Jacobian; counted in case
  return s;
}

void CvodeIntegrator::Impl::bank_session() {
  banked += read_session();  // CVODE's counters only: the driver's own are zero in a session
  session_has_stepped = false;
}

// from_system: the state is the System's (after an event); otherwise the one in y (after an interrupt).
void CvodeIntegrator::Impl::reinitialise(bool from_system) {
  // The step in use before the event, to restart near it rather than from CVODE's own estimate
  // (which assumes nothing and starts orders of magnitude smaller).
  double last_step = 0.0;
  if (session_has_stepped && options.restart_step_fraction > 0.0) check(CVodeGetLastStep(cvode, &last_step), "CVodeGetLastStep");
  bank_session();
  if (from_system) load_state_from_system();
  check(CVodeReInit(cvode, t, y), "CVodeReInit");
  check(CVodeSetInitStep(cvode, last_step > 0.0 ? options.restart_step_fraction * last_step : options.initial_step),
        "CVodeSetInitStep");
  register_roots();  // the count or the directions may have changed with the modes
  ++banked.reinitialisations;
  restart_pending = true;
}

void CvodeIntegrator::Impl::reallocate() {
  // CVODE cannot change the problem size (no CVodeResize): start again from scratch.
  bank_session();
  destroy();
  build();
  ++banked.reallocations;
  ++banked.reinitialisations;
}


double CvodeIntegrator::Impl::time_resolution() const { return driver::time_resolution(t, target, call_start); }

void CvodeIntegrator::Impl::handle_event(const int* found) {
  ++banked.roots_found;
  if (burst_events > 0 && std::abs(t - burst_time) <= time_resolution()) {
    ++burst_events;
  } else {
    burst_time = t;
    burst_events = 1;
  }
  if (burst_events > options.max_events_at_same_time) {
    driver::throw_event_storm("CvodeIntegrator", burst_events, t, found, registered_roots,
                              " After handling an event the system must move its root function away from zero "
                              "(switch the mode or the root direction) so that the same root is not found again.");
  }

  const EventOutcome outcome = system.handle_events(t, N_VGetArrayPointer(y), found);
  driver::act_on_outcome(*this, outcome, "CvodeIntegrator");
}

bool CvodeIntegrator::Impl::check_roots_at_restart() {
  // CVODE deactivates a root function that is exactly zero at its start and reactivates it,
  // silently, once it is non-zero: a crossing that begins exactly here would never be reported.
  // So look here first. Returns whether an event was handled.
  restart_pending = false;
  if (registered_roots == 0) return false;
  const double* values = N_VGetArrayPointer(y);
  std::vector<double> g(registered_roots);
  system.roots(t, values, g.data());
  ++banked.root_function_evaluations;
  if (std::none_of(g.begin(), g.end(), [](double v) { return v == 0.0; })) return false;

  // Which way does each zero root leave zero? An explicit Euler probe along the motion
  // (driver::probe_zero_roots): below anything the integrator resolves, yet above rounding in g
  // for states well above their rounding level.
  std::vector<double> ydot(size);
  ++banked.rhs_evaluations;
  if (system.rhs(t, values, ydot.data()) != 0) return false;  // CVODE will report the failure
  const std::vector<int> found = driver::probe_zero_roots(system, t, target, options.rtol, size, values, ydot.data(),
                                                          nullptr, g, root_directions, banked.root_function_evaluations);
  if (found.empty()) return false;
  handle_event(found.data());
  return true;
}

AdvanceResult CvodeIntegrator::Impl::advance_to(double t_out) {
  WallClock clock(banked.wall_seconds);
  if (!std::isfinite(t_out) || t_out < t) {
    std::ostringstream msg;
    msg.precision(15);
    msg << "CvodeIntegrator::advance_to(" << t_out << "): the integrator is at t = " << t
        << " and only goes forward";
    throw std::invalid_argument(msg.str());
  }
  target = t_out;
  call_start = t;
  stop_requested = false;
  driver::reinitialise_after_interrupt(*this);
  while (!stop_requested) {
    if (restart_pending && check_roots_at_restart()) continue;
    if (t >= t_out) break;
    if (!session_has_stepped && t_out - t <= 4.0 * machine_epsilon * std::max(std::abs(t), std::abs(t_out))) {
      // CVODE refuses to start over an interval of a few ulps (CV_TOO_CLOSE); nothing can change
      // measurably in it, so the state is taken as it is.
      t = t_out;
      break;
    }
    realtype internal_time = t;
    check(CVodeGetCurrentTime(cvode, &internal_time), "CVodeGetCurrentTime");
    // SUNDIALS 6.4.1 clears the stop time once it is reached, so it is set for every call. After a
    // root return CVODE's own time may already lie past t_out: it then interpolates, and would
    // refuse a stop time behind it.
    if (!session_has_stepped || t_out > internal_time) check(CVodeSetStopTime(cvode, t_out), "CVodeSetStopTime");
    session_has_stepped = true;
    realtype reached = t;
    const int flag = CVode(cvode, t_out, y, &reached, CV_NORMAL);
    // A callback refused on purpose: CVODE restored its history and returned the last completed step.
    if (flag < 0 && interrupt.happened) return driver::interrupted_at(*this, reached, cvode_message);
    if (flag < 0) {
      std::ostringstream call;
      call.precision(15);
      call << "CVode (advancing from t = " << t << " to " << t_out << ")";
      fail(call.str(), flag, owned_name(CVodeGetReturnFlagName(flag), flag), reached);
    }
    if (flag == CV_ROOT_RETURN) {
      t = reached;
      check(CVodeGetRootInfo(cvode, root_info.data()), "CVodeGetRootInfo");
      handle_event(root_info.data());
      continue;
    }
    t = t_out;  // CV_SUCCESS or CV_TSTOP_RETURN: y holds y(t_out), and CVODE returns t_out exactly
  }
  system.observe(t, N_VGetArrayPointer(y));
  return stop_requested ? AdvanceResult::stopped_by_event : AdvanceResult::reached_output_time;
}

void CvodeIntegrator::Impl::fail(const std::string& call, long flag, const std::string& flag_name,
                                 double at) const {
  std::ostringstream msg;
  msg.precision(15);
  msg << "CVODE: " << call << " failed with " << flag_name << " (" << flag << ") at t = " << at;
  if (!cvode_message.empty()) msg << ": " << cvode_message;
  cvode_message.clear();
  driver::throw_failure(msg.str(), callback_error);
}

void CvodeIntegrator::Impl::check(int flag, const char* call) const {
  if (flag < 0) fail(call, flag, owned_name(CVodeGetReturnFlagName(flag), flag), t);
}

void CvodeIntegrator::Impl::check_linear(int flag, const char* call) const {
  if (flag != CVLS_SUCCESS) fail(call, flag, owned_name(CVodeGetLinReturnFlagName(flag), flag), t);
}

void CvodeIntegrator::Impl::check_solver(int flag, const char* call) const {
  if (flag != SUNLS_SUCCESS) fail(call, flag, "SUNLinearSolver error", t);
}

int CvodeIntegrator::Impl::rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* self = static_cast<Impl*>(data);
  // No exception may cross CVODE's C frames: keep it and fail the call instead.
  try {
    if (self->interrupt.ask()) {
      return -1;  // unrecoverable: CVode returns at once with the last completed step
    }
    return self->system.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (...) {
    self->callback_error = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Impl::jacobian_callback(realtype t, N_Vector y, N_Vector, SUNMatrix jacobian, void* data,
                                             N_Vector, N_Vector, N_Vector) {
  auto* self = static_cast<Impl*>(data);
  try {
    if (self->interrupt.ask()) return -1;  // unrecoverable, as in the rhs callback
    double* values = driver::write_pattern(self->system.pattern(), self->analysed_pattern, jacobian);
    return self->system.jacobian(t, N_VGetArrayPointer(y), values);
  } catch (...) {
    self->callback_error = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Impl::root_callback(realtype t, N_Vector y, realtype* g, void* data) {
  auto* self = static_cast<Impl*>(data);
  try {
    self->system.roots(t, N_VGetArrayPointer(y), g);
    return 0;
  } catch (...) {
    self->callback_error = std::current_exception();
    return -1;
  }
}

void CvodeIntegrator::Impl::error_callback(int code, const char* module, const char* function, char* message,
                                           void* data) {
  auto* self = static_cast<Impl*>(data);
  driver::note_message(code == CV_WARNING, module, function, message, "CVODE", self->banked.warnings, self->cvode_message);
}

CvodeIntegrator::CvodeIntegrator(System& system, const CvodeOptions& options, double initial_time)
    : impl_(std::make_unique<Impl>(system, options, initial_time)) {
  impl_->build();
}

CvodeIntegrator::~CvodeIntegrator() = default;

double CvodeIntegrator::time() const { return impl_->t; }

AdvanceResult CvodeIntegrator::advance_to(double t_out) { return impl_->advance_to(t_out); }

const CvodeStats& CvodeIntegrator::stats() const {
  const Impl& m = *impl_;
  driver::total_stats(m.totals, m.banked, m.read_session(), m.klu_counters);
  return m.totals;
}

CvodeStats CvodeIntegrator::session_stats() const { return impl_->read_session(); }

std::vector<double> CvodeIntegrator::state() const {
  const double* values = N_VGetArrayPointer(impl_->y);
  return std::vector<double>(values, values + impl_->size);
}

void CvodeIntegrator::set_interrupt(std::function<bool()> asked) { impl_->interrupt.asked = std::move(asked); }

}  // namespace wetgrain
