// The Newton solver of the CVODE driver: SUNDIALS' KLU solver behind a counting wrapper, or the
// Schur complement on the non-position entries factored by KLU directly (klu_schur_solver.hpp).
#include "klu_schur_solver.hpp"

#include <umfpack.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace wetgrain {

namespace {

KluCounters* counters_of(SUNLinearSolver solver) { return static_cast<KluCounters*>(solver->content); }

SUNLinearSolver_Type counting_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID counting_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int counting_initialize(SUNLinearSolver solver) {
  KluCounters* counters = counters_of(solver);
  if (counters->initialised && counters->keep_analysis) {
    counters->keep_analysis = false;
    return SUNLS_SUCCESS;
  }
  counters->keep_analysis = false;
  counters->initialised = true;
  counters->schur.needs_analysis = true;
  counters->umfpack.needs_symbolic = true;
  return SUNLinSolInitialize(counters->klu);
}
// Lays S out from M's pattern: which entries go where, and which must be zero.
void analyse_schur(SchurReduction& r, SUNMatrix matrix) {
  const sunindextype n = SUNSparseMatrix_NP(matrix);
  const sunindextype* p = SUNSparseMatrix_IndexPointers(matrix);
  const sunindextype* c = SUNSparseMatrix_IndexValues(matrix);
  const std::int64_t nnz = p[n];
  r.target.assign(static_cast<std::size_t>(nnz), -1);
  r.folded.assign(static_cast<std::size_t>(nnz), 0);
  r.check_entries.clear();
  r.gamma_entry = -1;
  r.s_row_start.assign(1, 0);
  r.s_columns.clear();
  std::vector<std::pair<std::int64_t, std::int64_t>> row;  // (S column, M entry)
  for (sunindextype i = 0; i < n; ++i) {
    if (r.reduced[i] < 0) {  // a position row: 1 at itself, -gamma at its velocity, zeros elsewhere
      for (sunindextype k = p[i]; k < p[i + 1]; ++k) {
        if (c[k] == r.velocity_of[i]) {
          if (r.gamma_entry < 0) r.gamma_entry = k;
        } else if (c[k] != i) {
          r.check_entries.push_back(k);
        }
      }
      continue;
    }
    row.clear();
    for (sunindextype k = p[i]; k < p[i + 1]; ++k) {
      const bool position = r.reduced[c[k]] < 0;
      r.folded[k] = position;
      row.emplace_back(r.reduced[position ? r.velocity_of[c[k]] : c[k]], k);
    }
    std::sort(row.begin(), row.end());
    for (std::size_t a = 0; a < row.size(); ++a) {
      if (a == 0 || row[a].first != row[a - 1].first) r.s_columns.push_back(row[a].first);
      r.target[row[a].second] = static_cast<std::int64_t>(r.s_columns.size()) - 1;
    }
    r.s_row_start.push_back(static_cast<std::int64_t>(r.s_columns.size()));
  }
  if (r.gamma_entry < 0) throw std::logic_error("CvodeIntegrator: no position row couples to its velocity in the pattern");
  r.s_values.assign(r.s_columns.size(), 0.0);
  r.work.assign(r.s_row_start.size() - 1, 0.0);
  r.release();
}

int schur_setup(KluCounters* counters, SUNMatrix matrix) {
  SchurReduction& r = counters->schur;
  if (r.needs_analysis) analyse_schur(r, matrix);
  const double* m = SUNSparseMatrix_Data(matrix);
  for (std::int64_t k : r.check_entries) {
    if (m[k] != 0.0) throw std::logic_error("CvodeIntegrator: a declared kinematic row x' = v has other terms");
  }
  r.gamma = -m[r.gamma_entry];
  std::fill(r.s_values.begin(), r.s_values.end(), 0.0);
  for (std::size_t k = 0; k < r.target.size(); ++k) {
    if (r.target[k] >= 0) r.s_values[r.target[k]] += r.folded[k] ? r.gamma * m[k] : m[k];
  }
  const std::int64_t ns = static_cast<std::int64_t>(r.s_row_start.size()) - 1;
  // S is in CSR: for KLU, the CSC of its transpose (solved with klu_l_tsolve), as SUNDIALS does;
  // for UMFPACK likewise (solved with UMFPACK_At).
  std::int64_t* sp = r.s_row_start.data();
  std::int64_t* si = r.s_columns.data();
  double* sx = r.s_values.data();
  if (r.umfpack) {
    bool analysed = false;
    const int flag = r.umfpack_lu.factor(ns, sp, si, sx, r.needs_analysis, analysed);
    if (analysed) {
      ++counters->analyses;
      ++counters->full_factorisations;
      r.needs_analysis = false;
    }
    return flag;
  }
  if (r.needs_analysis || r.symbolic == nullptr) {
    r.release();
    r.symbolic = klu_l_analyze(ns, sp, si, &r.common);
    if (r.symbolic == nullptr) return SUNLS_PACKAGE_FAIL_UNREC;
    ++counters->analyses;
    r.needs_analysis = false;
  }
  bool ok = r.numeric != nullptr && klu_l_refactor(sp, si, sx, r.symbolic, r.numeric, &r.common) != 0;
  ok = ok && klu_l_rgrowth(sp, si, sx, r.symbolic, r.numeric, &r.common) != 0 && r.common.rgrowth >= counters->min_rgrowth;
  if (!ok) {
    ++counters->full_factorisations;
    if (r.numeric != nullptr) klu_l_free_numeric(&r.numeric, &r.common);
    r.numeric = klu_l_factor(sp, si, sx, r.symbolic, &r.common);
    if (r.numeric == nullptr) return SUNLS_PACKAGE_FAIL_REC;  // singular: CVODE retries smaller
  }
  return SUNLS_SUCCESS;
}

// x = M^-1 b through the Schur complement (positions eliminated). Arrays of size n.
bool schur_apply(SchurReduction& r, SUNMatrix matrix, const double* bb, double* xx) {
  const sunindextype n = SUNSparseMatrix_NP(matrix);
  const sunindextype* p = SUNSparseMatrix_IndexPointers(matrix);
  const sunindextype* c = SUNSparseMatrix_IndexValues(matrix);
  const double* m = SUNSparseMatrix_Data(matrix);
  for (sunindextype i = 0; i < n; ++i) {
    const int row = r.reduced[i];
    if (row < 0) continue;
    double v = bb[i];
    for (sunindextype k = p[i]; k < p[i + 1]; ++k) {
      if (r.folded[k]) v -= m[k] * bb[c[k]];
    }
    r.work[row] = v;
  }
  const std::int64_t ns = static_cast<std::int64_t>(r.work.size());
  if (r.umfpack) {
    // Refinement, where asked for, is on the whole M (schur_solve).
    if (!r.umfpack_lu.solve(r.s_row_start.data(), r.s_columns.data(), r.s_values.data(), r.work.data(), r.work.data())) {
      return false;
    }
  } else if (klu_l_tsolve(r.symbolic, r.numeric, ns, 1, r.work.data(), &r.common) == 0) {
    return false;
  }
  for (sunindextype i = 0; i < n; ++i) {
    if (r.reduced[i] >= 0) xx[i] = r.work[r.reduced[i]];
  }
  for (sunindextype i = 0; i < n; ++i) {
    if (r.reduced[i] < 0) xx[i] = bb[i] + r.gamma * xx[r.velocity_of[i]];
  }
  return true;
}

int schur_solve(KluCounters* counters, SUNMatrix matrix, N_Vector x, N_Vector b) {
  SchurReduction& r = counters->schur;
  const double* bb = N_VGetArrayPointer(b);
  double* xx = N_VGetArrayPointer(x);
  if (!schur_apply(r, matrix, bb, xx)) return SUNLS_PACKAGE_FAIL_REC;
  if (!r.refine) return SUNLS_SUCCESS;
  // One step of iterative refinement on the whole M: the Newton matrix mixes metres, m/s, m^3
  // and kg, and the solve's rounding, amplified by its conditioning, otherwise breaks the linear
  // invariants (the water and the air) that each exact Newton correction keeps.
  const sunindextype n = SUNSparseMatrix_NP(matrix);
  const sunindextype* p = SUNSparseMatrix_IndexPointers(matrix);
  const sunindextype* c = SUNSparseMatrix_IndexValues(matrix);
  const double* m = SUNSparseMatrix_Data(matrix);
  r.residual.resize(static_cast<std::size_t>(n));
  r.correction.resize(static_cast<std::size_t>(n));
  for (sunindextype i = 0; i < n; ++i) {
    double v = bb[i];
    for (sunindextype k = p[i]; k < p[i + 1]; ++k) v -= m[k] * xx[c[k]];
    r.residual[static_cast<std::size_t>(i)] = v;
  }
  if (!schur_apply(r, matrix, r.residual.data(), r.correction.data())) return SUNLS_PACKAGE_FAIL_REC;
  for (sunindextype i = 0; i < n; ++i) xx[i] += r.correction[static_cast<std::size_t>(i)];
  return SUNLS_SUCCESS;
}

// UMFPACK on the whole Newton matrix.
int umfpack_setup(KluCounters* counters, SUNMatrix matrix) {
  KluCounters::Umfpack& u = counters->umfpack;
  ++counters->factorisations;
  bool analysed = false;
  u.last_flag = u.lu.factor(SUNSparseMatrix_NP(matrix), SUNSparseMatrix_IndexPointers(matrix),
                            SUNSparseMatrix_IndexValues(matrix), SUNSparseMatrix_Data(matrix), u.needs_symbolic, analysed);
  if (analysed) {
    ++counters->analyses;
    ++counters->full_factorisations;
    u.needs_symbolic = false;
  }
  return u.last_flag;
}

int counting_setup(SUNLinearSolver solver, SUNMatrix matrix) {
  KluCounters* counters = counters_of(solver);
  // Unrecoverable: the integrator returns at once with its last completed step.
  if (counters->interrupt != nullptr && counters->interrupt->ask()) return SUNLS_PACKAGE_FAIL_UNREC;
  if (counters->umfpack.enabled) return umfpack_setup(counters, matrix);
  if (counters->schur.enabled) {
    ++counters->factorisations;
    try {
      return schur_setup(counters, matrix);
    } catch (const std::exception&) {
      return SUNLS_PACKAGE_FAIL_UNREC;
    }
  }
  // sunlinsol_klu.h publishes the content struct: its flag says whether this setup analyses.
  auto* klu = static_cast<SUNLinearSolverContent_KLU>(counters->klu->content);
  ++counters->factorisations;
  if (klu->first_factorize || klu->symbolic == nullptr || klu->numeric == nullptr) {
    ++counters->analyses;
    ++counters->full_factorisations;
    return SUNLinSolSetup(counters->klu, matrix);
  }
  // Refactor with the kept pivot order. SUNDIALS' own setup tests the result with KLU's cheap
  // condition estimate and factors afresh (with a pivot search, ~4x the cost) when it looks poor.
  // The Newton matrix I - gamma J of this state (metres, m/s and m^3 side by side) is badly
  // scaled by construction, so that test fails nearly every time while the factors are fine.
  // The test here is the one that measures what can go wrong with a kept pivot order: the
  // reciprocal pivot growth (column-scaled, so blind to the units). A refactorisation is redone
  // with a pivot search when it fails outright or when the growth passes 1 / min_rgrowth.
  sunindextype* p = SUNSparseMatrix_IndexPointers(matrix);
  sunindextype* i = SUNSparseMatrix_IndexValues(matrix);
  double* x = SUNSparseMatrix_Data(matrix);
  bool ok = klu_l_refactor(p, i, x, klu->symbolic, klu->numeric, &klu->common) != 0;
  ok = ok && klu_l_rgrowth(p, i, x, klu->symbolic, klu->numeric, &klu->common) != 0 &&
       klu->common.rgrowth >= counters->min_rgrowth;
  if (!ok) {
    ++counters->full_factorisations;
    klu_l_free_numeric(&klu->numeric, &klu->common);
    klu->numeric = klu_l_factor(p, i, x, klu->symbolic, &klu->common);
    if (klu->numeric == nullptr) {
      klu->last_flag = SUNLS_PACKAGE_FAIL_REC;
      return klu->last_flag;
    }
  }
  klu->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}
int counting_solve(SUNLinearSolver solver, SUNMatrix matrix, N_Vector x, N_Vector b, realtype tol) {
  KluCounters* counters = counters_of(solver);
  if (!counters->scaled_rows.empty() && counters->rhs_row_scale != 1.0) {
    double* bb = N_VGetArrayPointer(b);
    for (const int row : counters->scaled_rows) bb[row] *= counters->rhs_row_scale;
  }
  if (counters->schur.enabled) return schur_solve(counters, matrix, x, b);
  if (counters->umfpack.enabled) {
    KluCounters::Umfpack& u = counters->umfpack;
    const bool ok = u.lu.solve(SUNSparseMatrix_IndexPointers(matrix), SUNSparseMatrix_IndexValues(matrix),
                               SUNSparseMatrix_Data(matrix), N_VGetArrayPointer(b), N_VGetArrayPointer(x));
    return u.last_flag = ok ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
  }
  return SUNLinSolSolve(counters->klu, matrix, x, b, tol);
}
sunindextype counting_last_flag(SUNLinearSolver solver) {
  const KluCounters* counters = counters_of(solver);
  return counters->umfpack.enabled ? counters->umfpack.last_flag : SUNLinSolLastFlag(counters->klu);
}
int counting_space(SUNLinearSolver solver, long* real_words, long* integer_words) {
  return SUNLinSolSpace(counters_of(solver)->klu, real_words, integer_words);
}
int counting_free(SUNLinearSolver solver) {
  // The content is owned by the integrator and the KLU solver is freed separately.
  if (solver == nullptr) return SUNLS_SUCCESS;
  solver->content = nullptr;
  SUNLinSolFreeEmpty(solver);
  return SUNLS_SUCCESS;
}

}  // namespace

std::string lu_status(const KluCounters& counters) {
  if (counters.umfpack.enabled || (counters.schur.enabled && counters.schur.umfpack)) {
    const long status = counters.umfpack.enabled ? counters.umfpack.lu.status : counters.schur.umfpack_lu.status;
    const char* meaning = status == UMFPACK_OK                        ? "ok"
                          : status == UMFPACK_WARNING_singular_matrix ? "singular matrix"
                          : status == UMFPACK_ERROR_out_of_memory     ? "out of memory"
                          : status == UMFPACK_ERROR_invalid_matrix    ? "invalid matrix"
                                                                      : "see umfpack.h";
    return "UMFPACK status " + std::to_string(status) + " (" + meaning + ")";
  }
  if (counters.klu == nullptr) return "KLU";
  const klu_l_common* common = SUNLinSol_KLUGetCommon(counters.klu);
  const int status = static_cast<int>(common->status);
  const char* meaning = status == KLU_OK              ? "ok"
                        : status == KLU_SINGULAR      ? "singular matrix"
                        : status == KLU_OUT_OF_MEMORY ? "out of memory"
                        : status == KLU_INVALID       ? "invalid matrix"
                        : status == KLU_TOO_LARGE     ? "too large"
                                                      : "see klu.h";
  return "KLU status " + std::to_string(status) + " (" + meaning + ")";
}

void SchurReduction::release() {
  if (numeric != nullptr) klu_l_free_numeric(&numeric, &common);
  if (symbolic != nullptr) klu_l_free_symbolic(&symbolic, &common);
  umfpack_lu.release();
}

int UmfpackLu::factor(std::int64_t n, const std::int64_t* row_start, const std::int64_t* columns, const double* values,
                      bool analyse, bool& analysed) {
  double control[UMFPACK_CONTROL];
  umfpack_dl_defaults(control);
  control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
  analysed = analyse || symbolic == nullptr || n != size;
  size = n;
  if (analysed) {
    release();
    status = umfpack_dl_symbolic(n, n, row_start, columns, values, &symbolic, control, nullptr);
    if (status != UMFPACK_OK) return SUNLS_PACKAGE_FAIL_UNREC;
  }
  if (numeric != nullptr) umfpack_dl_free_numeric(&numeric);
  status = umfpack_dl_numeric(row_start, columns, values, symbolic, &numeric, control, nullptr);
  return status == UMFPACK_OK ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
}

bool UmfpackLu::solve(const std::int64_t* row_start, const std::int64_t* columns, const double* values, const double* b,
                      double* out) {
  double control[UMFPACK_CONTROL];
  umfpack_dl_defaults(control);
  control[UMFPACK_IRSTEP] = 0;
  x.resize(static_cast<std::size_t>(size));
  status = umfpack_dl_solve(UMFPACK_At, row_start, columns, values, x.data(), b, numeric, control, nullptr);
  if (status != UMFPACK_OK) return false;
  std::copy(x.begin(), x.end(), out);
  return true;
}

void UmfpackLu::release() {
  if (numeric != nullptr) umfpack_dl_free_numeric(&numeric);
  if (symbolic != nullptr) umfpack_dl_free_symbolic(&symbolic);
}

void configure_schur(SchurReduction& r, const std::vector<std::pair<int, int>>& pairs, int size, bool refine,
                     double pivot_tolerance, bool umfpack) {
  r.enabled = !pairs.empty();
  r.refine = refine;
  r.umfpack = umfpack;
  r.needs_analysis = true;
  r.release();
  if (r.enabled) {
    r.velocity_of.assign(size, -1);
    for (const auto& [position, velocity] : pairs) r.velocity_of[position] = velocity;
    r.reduced.assign(size, -1);
    int next = 0;
    for (int i = 0; i < size; ++i) {
      if (r.velocity_of[i] < 0) r.reduced[i] = next++;
    }
    klu_l_defaults(&r.common);
    r.common.ordering = 0;  // AMD
    r.common.tol = pivot_tolerance;
  }
}

SUNLinearSolver make_counting_solver(SUNContext context, KluCounters& counters) {
  SUNLinearSolver solver = SUNLinSolNewEmpty(context);
  if (solver == nullptr) throw std::runtime_error("CvodeIntegrator: SUNLinSolNewEmpty failed");
  solver->content = &counters;
  solver->ops->gettype = counting_type;
  solver->ops->getid = counting_id;
  solver->ops->initialize = counting_initialize;
  solver->ops->setup = counting_setup;
  solver->ops->solve = counting_solve;
  solver->ops->lastflag = counting_last_flag;
  solver->ops->space = counting_space;
  solver->ops->free = counting_free;
  return solver;
}

}  // namespace wetgrain
