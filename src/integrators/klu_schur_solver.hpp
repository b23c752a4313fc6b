#pragma once
// The Newton solver of the CVODE driver (internal to src/integrators; it includes SUNDIALS and KLU
// headers, which no public header does): a SUNLinearSolver that forwards to SUNDIALS' KLU solver
// and counts its analyses and factorisations, or solves by the Schur complement on the
// non-position entries with KLU directly (docs/theory/integration.md).
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <klu.h>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace wetgrain {

// UMFPACK (multifrontal, its dense fronts through BLAS) on a CSR matrix, which it reads as the CSC
// matrix of the transpose: it factors A^T and solves with UMFPACK_At, so the solution is A's.
// Used for CVODE's and IDA's whole Newton matrix (KluCounters::umfpack) and for its Schur
// complement (SchurReduction::umfpack_lu).
struct UmfpackLu {
  void* symbolic = nullptr;
  void* numeric = nullptr;
  long status = 0;  // UMFPACK's status of the last symbolic, numeric or solve call (UMFPACK_OK = 0)
  std::int64_t size = 0;  // of the matrix factored last
  std::vector<double> x;
  // Factors the n x n CSR matrix (row_start, columns, values) with a pivot search, after a
  // symbolic analysis when `analyse` or when there is none yet (`analysed` says which). Returns
  // SUNLS_SUCCESS, SUNLS_PACKAGE_FAIL_UNREC if the analysis failed, or SUNLS_PACKAGE_FAIL_REC if
  // the numeric factorisation did (a singular matrix: the integrator retries with a smaller step).
  int factor(std::int64_t n, const std::int64_t* row_start, const std::int64_t* columns, const double* values,
             bool analyse, bool& analysed);
  // Solves A out = b with the factors of the last factor() of this matrix, without iterative
  // refinement; `out` may be `b`. False if UMFPACK failed (status says why).
  bool solve(const std::int64_t* row_start, const std::int64_t* columns, const double* values, const double* b,
             double* out);
  void release();
  UmfpackLu() = default;
  UmfpackLu(const UmfpackLu&) = delete;
  UmfpackLu& operator=(const UmfpackLu&) = delete;
  ~UmfpackLu() { release(); }
};

// The Newton matrix M = I - gamma J of a system whose position rows are exactly x' = v (declared by
// System::kinematic_pairs) has position rows [1 at x, -gamma at v] and nothing else. Eliminating
// them leaves the Schur complement on the other entries,
//   S = M_oo + gamma M_op E_pv   (each position column folded into its velocity's, times gamma),
// about half the unknowns and a third of the entries: on the 592-grain sample KLU refactors S in
// 2.4 ms against 14.7 ms for M (uniform water), 13 ms against 55 ms (liquid water). A solve is
//   S z = b_o - M_op b_p,  x_o = z,  x_p = b_p + gamma x_v(p).
struct SchurReduction {
  bool enabled = false;
  std::vector<int> reduced;         // per state entry: its index in S, -1 for an eliminated position
  std::vector<int> velocity_of;     // per state entry: its velocity's entry for a position, else -1
  bool needs_analysis = true;       // the pattern of M (hence of S) changed
  std::int64_t gamma_entry = -1;    // M's entry at (first position row, its velocity): -gamma
  std::vector<std::int64_t> s_row_start, s_columns;
  std::vector<double> s_values;
  std::vector<std::int64_t> target;  // per M entry: its S entry, -1 in an eliminated row
  std::vector<char> folded;          // per M entry: in a position column (times gamma into S)
  std::vector<std::int64_t> check_entries;  // M entries of position rows that must be zero
  double gamma = 0.0;
  std::vector<double> work;
  bool refine = false;                       // one step of iterative refinement per solve
  std::vector<double> residual, correction;  // its work space (size n)
  klu_l_common common;
  klu_l_symbolic* symbolic = nullptr;
  klu_l_numeric* numeric = nullptr;
  // S factorised by UMFPACK instead of KLU (CvodeOptions::umfpack): every setup a numeric
  // factorisation with its own pivot search, the symbolic analysis redone where KLU's would be.
  bool umfpack = false;
  UmfpackLu umfpack_lu;
  ~SchurReduction() { release(); }
  void release();
};

// Forwards every operation to SUNDIALS' KLU solver (or solves by the Schur reduction above with
// KLU directly) and counts what CVODE cannot tell: how many setups were symbolic analyses and how
// many numeric factorisations there were in all.
// A driver's interrupt test (ImplicitIntegrator::set_interrupt), asked by its callbacks and by the
// Newton solver's setup before each factorisation (on a large sample the longest stretch of work
// between two evaluations of the right-hand side); `happened` once it answered true.
struct InterruptTest {
  std::function<bool()> asked;
  bool happened = false;
  bool ask() {
    if (asked && asked()) happened = true;
    return happened;
  }
};

struct KluCounters {
  SUNLinearSolver klu = nullptr;
  InterruptTest* interrupt = nullptr;  // the driver's, or none (KINSOL)
  long analyses = 0;
  long factorisations = 0;
  long full_factorisations = 0;  // klu_factor calls: after an analysis, or when refactoring was unsafe
  double min_rgrowth = 0.0;      // reciprocal pivot growth below which a refactorisation is redone
  bool initialised = false;
  // Set before a CVodeReInit whose pattern is unchanged: the initialisation CVODE then asks for
  // is not passed on, so KLU refactors with its symbolic analysis and pivot order instead of
  // analysing and factoring afresh (SUNDIALS 6.4.1 re-analyses at every re-initialisation). KLU's
  // setup still factors afresh when the refactorisation's condition estimate is poor.
  bool keep_analysis = false;
  SchurReduction schur;
  // UMFPACK (multifrontal, its dense fronts through BLAS) instead of KLU (NewtonSolver's
  // linear_solver = umfpack; not with the Schur reduction). Its symbolic analysis is redone
  // whenever KLU's would be; every setup is a numeric factorisation with a pivot search.
  struct Umfpack {
    bool enabled = false;
    bool needs_symbolic = true;
    UmfpackLu lu;
    int last_flag = 0;  // the SUNLinearSolver flag of the last setup or solve
  } umfpack;
  // IDA's Newton matrix cj dF/dy' + dF/dy has position rows [cj at x, -1 at v]. Its driver writes
  // them divided by cj -- the form [1, -gamma] of CVODE's I - gamma J, with gamma = 1/cj, which
  // the Schur reduction and KLU's diagonal pivots expect -- and sets rhs_row_scale = 1/cj, so that
  // every solve divides the same rows of b alike (the solution is unchanged). Empty for CVODE.
  std::vector<int> scaled_rows;
  double rhs_row_scale = 1.0;
};

// Sets the Schur reduction up for a system of `size` entries whose kinematic pairs (position,
// velocity) are `pairs` (none: KLU on the whole matrix), with KLU's pivot tolerance.
// `umfpack`: S is factorised by UMFPACK, not KLU.
void configure_schur(SchurReduction& r, const std::vector<std::pair<int, int>>& pairs, int size, bool refine,
                     double pivot_tolerance, bool umfpack = false);

// A SUNLinearSolver whose content is `counters` (which must outlive it) and whose operations
// forward to counters.klu or solve by counters.schur. Freeing it leaves counters.klu alone.
SUNLinearSolver make_counting_solver(SUNContext context, KluCounters& counters);
// The LU in use and the status of its last call, for a failure message: "UMFPACK status 1
// (singular matrix)", "KLU status 1 (singular matrix)".
std::string lu_status(const KluCounters& counters);

}  // namespace wetgrain
