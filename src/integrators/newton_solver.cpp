// KINSOL + KLU for NonlinearSystem (newton_solver.hpp). The Jacobian is a CSR SUNSparseMatrix laid
// out from the system's pattern at every evaluation (cheap next to the values) and factorised by
// SUNDIALS' KLU solver, which analyses the pattern once and refactorises with the kept pivot order
// afterwards; pattern_changed() asks it to analyse again.
#include "wetgrain/integrators/newton_solver.hpp"

#include "klu_schur_solver.hpp"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <stdexcept>

namespace wetgrain {

void NonlinearSystem::scales(double* solution_scale, double* residual_scale) const {
  std::fill(solution_scale, solution_scale + size(), 1.0);
  std::fill(residual_scale, residual_scale + size(), 1.0);
}

std::string NewtonStats::to_json() const {
  std::ostringstream o;
  o.precision(10);
  o << "{\"solves\": " << solves << ", \"converged\": " << converged << ", \"stalled\": " << stalled
    << ", \"failed\": " << failed << ", \"iterations\": " << iterations
    << ", \"residual_evaluations\": " << residual_evaluations
    << ", \"jacobian_evaluations\": " << jacobian_evaluations << ", \"backtracks\": " << backtracks
    << ", \"klu_analyses\": " << klu_analyses << ", \"klu_factorisations\": " << klu_factorisations
    << ", \"klu_full_factorisations\": " << klu_full_factorisations
    << ", \"wall_seconds\": " << wall_seconds << "}";
  return o.str();
}

namespace {
// What a KINSOL failure means, in a user's words (the flag's name alone says little).
const char* failure_meaning(int flag) {
  switch (flag) {
    case KIN_LINESEARCH_NONCONV: return "the line search could not reduce the residual enough";
    case KIN_MAXITER_REACHED: return "the iteration limit was reached";
    case KIN_MXNEWT_5X_EXCEEDED: return "five successive steps were as long as the largest allowed (divergence?)";
    case KIN_LINESEARCH_BCFAIL: return "the line search's second condition failed repeatedly";
    case KIN_LINSOLV_NO_RECOVERY: return "the linear solve failed after a fresh Jacobian (singular matrix?)";
    case KIN_LSETUP_FAIL: return "the Jacobian evaluation or its LU factorisation failed (singular matrix?)";
    case KIN_LSOLVE_FAIL: return "the LU solve failed";
    case KIN_SYSFUNC_FAIL: return "the residual failed unrecoverably";
    case KIN_FIRST_SYSFUNC_ERR: return "the residual failed at the initial guess";
    case KIN_REPTD_SYSFUNC_ERR: return "the residual failed recoverably too often";
    default: return "KINSOL failed";
  }
}
}  // namespace

struct NewtonSolver::Impl {
  NonlinearSystem& system;
  NewtonOptions options;
  NewtonStats stats;
  SUNContext context = nullptr;
  N_Vector u = nullptr, u_scale = nullptr, f_scale = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver klu = nullptr;
  // KINSOL initialises its linear solver at every KINSol call, and SUNDIALS' KLU then analyses
  // and factors afresh; the counting wrapper (klu_schur_solver.hpp) keeps the analysis and pivot
  // order while the pattern is unchanged, and refactors (redone with a pivot search when the
  // pivot growth is poor).
  KluCounters counters;
  SUNLinearSolver counting = nullptr;
  bool pattern_dirty = false;
  void* kinsol = nullptr;
  int n = 0;
  std::exception_ptr callback_error;
  // The last residual KINSOL asked for and where (its accepted iterate's, as a rule), so that the
  // result's norm does not cost a second evaluation at the same point.
  std::vector<double> last_u, last_f;
  bool last_ok = false;
  // KINSOL and KLU work on scaled variables u' = u / su and f' = f / sf (the system's scales()),
  // so that the matrix KLU factorises is J' = diag(1/sf) J diag(su): rows of forces and moments,
  // columns of lengths and angles, all of one order. (Left unscaled, a matrix with moment rows
  // K R^2 ~ 1e-6 against force rows K ~ 1e4 has a condition number above SUNDIALS KLU's limit,
  // 1/uround^(2/3), and every setup becomes a full factorisation.) The iteration is the same:
  // KINSOL's own scalings were these, and are 1 on the scaled variables.
  std::vector<double> su, sf, physical_u;
  void to_physical(const double* scaled) {
    for (int i = 0; i < n; ++i) physical_u[static_cast<std::size_t>(i)] = scaled[i] * su[static_cast<std::size_t>(i)];
  }

  Impl(NonlinearSystem& s, const NewtonOptions& o) : system(s), options(o) {}
  ~Impl() { release(); }
  void release() {
    if (kinsol != nullptr) KINFree(&kinsol);
    if (counting != nullptr) SUNLinSolFree(counting);
    counting = nullptr;
    if (klu != nullptr) SUNLinSolFree(klu);
    if (matrix != nullptr) SUNMatDestroy(matrix);
    for (N_Vector* v : {&u, &u_scale, &f_scale})
      if (*v != nullptr) {
        N_VDestroy(*v);
        *v = nullptr;
      }
    if (context != nullptr) SUNContext_Free(&context);
    klu = nullptr;
    matrix = nullptr;
  }
  void check(int flag, const char* call) const {
    if (flag < 0) {
      std::ostringstream o;
      o << "NewtonSolver: " << call << " failed (" << flag << ")";
      throw std::runtime_error(o.str());
    }
  }
  void setup();
  void fill_structure();

  static int residual_callback(N_Vector uu, N_Vector fu, void* data) {
    auto* self = static_cast<Impl*>(data);
    try {
      ++self->stats.residual_evaluations;
      const double* u = N_VGetArrayPointer(uu);
      double* f = N_VGetArrayPointer(fu);
      self->to_physical(u);
      const int rc = self->system.residual(self->physical_u.data(), f);
      for (int i = 0; i < self->n; ++i) f[i] /= self->sf[static_cast<std::size_t>(i)];
      self->last_ok = rc == 0;
      if (self->last_ok) {
        std::copy(u, u + self->n, self->last_u.begin());
        std::copy(f, f + self->n, self->last_f.begin());
      }
      return rc;
    } catch (...) {
      self->callback_error = std::current_exception();
      return -1;
    }
  }
  static int jacobian_callback(N_Vector uu, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    try {
      ++self->stats.jacobian_evaluations;
      self->fill_structure();
      self->to_physical(N_VGetArrayPointer(uu));
      double* values = SUNSparseMatrix_Data(J);
      const int rc = self->system.jacobian(self->physical_u.data(), values);
      const SparsityPattern& p = self->system.pattern();
      for (int r = 0; r < self->n; ++r) {
        const double row = 1.0 / self->sf[static_cast<std::size_t>(r)];
        for (std::int64_t e = p.row_start[static_cast<std::size_t>(r)]; e < p.row_start[static_cast<std::size_t>(r) + 1]; ++e)
          values[e] *= row * self->su[static_cast<std::size_t>(p.columns[static_cast<std::size_t>(e)])];
      }
      return rc;
    } catch (...) {
      self->callback_error = std::current_exception();
      return -1;
    }
  }
  // KINSOL reports errors through this instead of printing them; the solve's result carries them.
  static void error_callback(int, const char*, const char*, char*, void*) {}
};

void NewtonSolver::Impl::fill_structure() {
  const SparsityPattern& p = system.pattern();
  const std::int64_t nnz = p.nonzeros();
  if (SUNSparseMatrix_NNZ(matrix) < nnz && SUNSparseMatrix_Reallocate(matrix, nnz) != 0)
    throw std::runtime_error("NewtonSolver: SUNSparseMatrix_Reallocate failed");
  sunindextype* starts = SUNSparseMatrix_IndexPointers(matrix);
  sunindextype* columns = SUNSparseMatrix_IndexValues(matrix);
  for (int r = 0; r <= n; ++r) starts[r] = static_cast<sunindextype>(p.row_start[r]);
  for (std::int64_t k = 0; k < nnz; ++k) columns[k] = static_cast<sunindextype>(p.columns[k]);
}

void NewtonSolver::Impl::setup() {
  n = system.size();
  const SparsityPattern& p = system.pattern();
  if (n <= 0) throw std::invalid_argument("NewtonSolver: the system has no unknowns");
  if (p.size() != n) throw std::invalid_argument("NewtonSolver: the pattern's size differs from the system's");
  for (int r = 0; r < n; ++r)
    if (p.find(r, r) < 0) throw std::invalid_argument("NewtonSolver: the pattern lacks a diagonal entry");
  if (!(options.residual_tolerance > 0) || !(options.step_tolerance > 0) || options.max_iterations < 1 ||
      options.jacobian_refresh < 1 || !(options.max_step >= 0))
    throw std::invalid_argument("NewtonSolver: tolerances must be > 0, max_iterations and jacobian_refresh >= 1");
  if (SUNContext_Create(nullptr, &context) != 0) throw std::runtime_error("NewtonSolver: SUNContext_Create failed");
  u = N_VNew_Serial(n, context);
  u_scale = N_VNew_Serial(n, context);
  f_scale = N_VNew_Serial(n, context);
  if (u == nullptr || u_scale == nullptr || f_scale == nullptr)
    throw std::runtime_error("NewtonSolver: N_VNew_Serial failed");
  matrix = SUNSparseMatrix(n, n, std::max<std::int64_t>(p.nonzeros(), 1), CSR_MAT, context);
  if (matrix == nullptr) throw std::runtime_error("NewtonSolver: SUNSparseMatrix failed");
  fill_structure();
  klu = SUNLinSol_KLU(u, matrix, context);
  if (klu == nullptr) throw std::runtime_error("NewtonSolver: SUNLinSol_KLU failed");
  // AMD by default, as CVODE's and IDA's drivers: SUNDIALS' default COLAMD orders for A^T A and
  // fills far more on these structurally symmetric matrices (benchmarks.md, "Session 12").
  check(SUNLinSol_KLUSetOrdering(klu, options.ordering == NewtonOptions::Ordering::colamd ? 1 : 0),
        "SUNLinSol_KLUSetOrdering");
  counters.klu = klu;
  counters.min_rgrowth = 1e-8;  // as CVODE's driver (cvode_integrator.hpp, klu_min_rgrowth)
  counters.umfpack.enabled = uses_umfpack(options.linear_solver, n);
  configure_schur(counters.schur, {}, n, false, SUNLinSol_KLUGetCommon(klu)->tol);
  counting = make_counting_solver(context, counters);
  if (counting == nullptr) throw std::runtime_error("NewtonSolver: the counting linear solver failed");
  kinsol = KINCreate(context);
  if (kinsol == nullptr) throw std::runtime_error("NewtonSolver: KINCreate failed");
  check(KINInit(kinsol, &Impl::residual_callback, u), "KINInit");
  check(KINSetUserData(kinsol, this), "KINSetUserData");
  check(KINSetErrHandlerFn(kinsol, &Impl::error_callback, nullptr), "KINSetErrHandlerFn");
  check(KINSetLinearSolver(kinsol, counting, matrix), "KINSetLinearSolver");
  check(KINSetJacFn(kinsol, &Impl::jacobian_callback), "KINSetJacFn");
  check(KINSetFuncNormTol(kinsol, options.residual_tolerance), "KINSetFuncNormTol");
  check(KINSetScaledStepTol(kinsol, options.step_tolerance), "KINSetScaledStepTol");
  check(KINSetNumMaxIters(kinsol, options.max_iterations), "KINSetNumMaxIters");
  check(KINSetMaxSetupCalls(kinsol, options.jacobian_refresh), "KINSetMaxSetupCalls");
  check(KINSetMaxNewtonStep(kinsol, options.max_step > 0 ? options.max_step : 1e300), "KINSetMaxNewtonStep");
  last_u.assign(static_cast<std::size_t>(n), 0.0);
  last_f.assign(static_cast<std::size_t>(n), 0.0);
  su.assign(static_cast<std::size_t>(n), 1.0);
  sf.assign(static_cast<std::size_t>(n), 1.0);
  physical_u.assign(static_cast<std::size_t>(n), 0.0);
}

NewtonOptions::Ordering ordering_named(const std::string& name) {
  if (name == "amd") return NewtonOptions::Ordering::amd;
  if (name == "colamd") return NewtonOptions::Ordering::colamd;
  throw std::invalid_argument("'" + name + "': expected amd or colamd");
}
NewtonOptions::LinearSolver linear_solver_named(const std::string& name) {
  if (name == "auto") return NewtonOptions::LinearSolver::automatic;
  if (name == "klu") return NewtonOptions::LinearSolver::klu;
  if (name == "umfpack") return NewtonOptions::LinearSolver::umfpack;
  throw std::invalid_argument("'" + name + "': expected auto, klu or umfpack");
}
bool uses_umfpack(NewtonOptions::LinearSolver choice, int unknowns) {
  return choice == NewtonOptions::LinearSolver::umfpack ||
         (choice == NewtonOptions::LinearSolver::automatic && unknowns > NewtonOptions::umfpack_above_unknowns);
}

NewtonSolver::NewtonSolver(NonlinearSystem& system, const NewtonOptions& options)
    : impl_(std::make_unique<Impl>(system, options)) {
  impl_->setup();
}

NewtonSolver::~NewtonSolver() = default;

void NewtonSolver::pattern_changed() {
  Impl& s = *impl_;
  if (s.system.size() != s.n) throw std::invalid_argument("NewtonSolver: the system changed size");
  s.fill_structure();
  s.check(SUNLinSol_KLUReInit(s.klu, s.matrix, std::max<std::int64_t>(s.system.pattern().nonzeros(), 1),
                              SUNKLU_REINIT_FULL),
          "SUNLinSol_KLUReInit");
  s.pattern_dirty = true;
}

const NewtonStats& NewtonSolver::stats() const { return impl_->stats; }
const NewtonOptions& NewtonSolver::options() const { return impl_->options; }
const char* NewtonSolver::linear_solver_name() const { return impl_->counters.umfpack.enabled ? "umfpack" : "klu"; }

NewtonResult NewtonSolver::solve(std::vector<double>& guess) {
  Impl& s = *impl_;
  if (static_cast<int>(guess.size()) != s.n) throw std::invalid_argument("NewtonSolver::solve: wrong guess size");
  const auto start = std::chrono::steady_clock::now();
  double* u = N_VGetArrayPointer(s.u);
  s.system.scales(s.su.data(), s.sf.data());
  double* us = N_VGetArrayPointer(s.u_scale);
  double* fs = N_VGetArrayPointer(s.f_scale);
  for (int i = 0; i < s.n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (!(s.su[k] > 0) || !(s.sf[k] > 0)) throw std::invalid_argument("NewtonSolver: scales must be positive");
    u[i] = guess[k] / s.su[k];
    us[i] = 1.0;  // the variables are scaled already
    fs[i] = 1.0;
  }
  s.last_ok = false;
  s.counters.keep_analysis = !s.pattern_dirty;  // the first solve, or a new pattern: analysed
  s.pattern_dirty = false;
  s.callback_error = nullptr;
  const int flag = KINSol(s.kinsol, s.u, s.options.line_search ? KIN_LINESEARCH : KIN_NONE, s.u_scale, s.f_scale);
  if (s.callback_error) std::rethrow_exception(s.callback_error);

  NewtonResult result;
  result.flag = flag;
  long iterations = 0, backtracks = 0;
  KINGetNumNonlinSolvIters(s.kinsol, &iterations);
  KINGetNumBacktrackOps(s.kinsol, &backtracks);
  result.iterations = iterations;
  for (int i = 0; i < s.n; ++i) guess[static_cast<std::size_t>(i)] = u[i] * s.su[static_cast<std::size_t>(i)];
  // The scaled max norm at the returned iterate, the quantity the tolerance is stated on.
  double norm = HUGE_VAL;
  if (!(s.last_ok && std::equal(u, u + s.n, s.last_u.begin()))) {
    ++s.stats.residual_evaluations;
    try {
      s.to_physical(u);
      s.last_ok = s.system.residual(s.physical_u.data(), s.last_f.data()) == 0;
      for (int i = 0; i < s.n; ++i) s.last_f[static_cast<std::size_t>(i)] /= s.sf[static_cast<std::size_t>(i)];
    } catch (...) {
      s.callback_error = std::current_exception();
    }
  }
  if (!s.callback_error && s.last_ok) {
    norm = 0;
    for (int i = 0; i < s.n; ++i) norm = std::max(norm, std::fabs(s.last_f[i]) * fs[i]);
  }
  if (s.callback_error) std::rethrow_exception(s.callback_error);
  result.residual_norm = norm;
  const char* name = KINGetReturnFlagName(flag);
  std::string flag_name = name != nullptr ? name : "unknown flag";
  free(const_cast<char*>(name));
  if (flag >= 0 && norm <= s.options.residual_tolerance) {
    result.status = NewtonStatus::converged;
    result.message = flag_name;
  } else if (flag == KIN_STEP_LT_STPTOL) {
    result.status = NewtonStatus::stalled;
    result.message = flag_name + ": the step fell below the step tolerance with the residual above its tolerance";
  } else {
    result.status = NewtonStatus::failed;
    result.message = flag_name + ": " + (flag >= 0 ? "the residual is above its tolerance" : failure_meaning(flag));
    if (flag == KIN_LSETUP_FAIL || flag == KIN_LSOLVE_FAIL || flag == KIN_LINSOLV_NO_RECOVERY)
      result.message += " [" + lu_status(s.counters) + "]";
  }
  ++s.stats.solves;
  s.stats.klu_analyses = s.counters.analyses;
  s.stats.klu_factorisations = s.counters.factorisations;
  s.stats.klu_full_factorisations = s.counters.full_factorisations;
  s.stats.iterations += iterations;
  s.stats.backtracks += backtracks;
  if (result.status == NewtonStatus::converged) ++s.stats.converged;
  else if (result.status == NewtonStatus::stalled) ++s.stats.stalled;
  else ++s.stats.failed;
  s.stats.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace wetgrain
