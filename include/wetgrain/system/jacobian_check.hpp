#pragma once
// The finite-difference twin of every analytic Jacobian (docs/develop/architecture.md, rule 5): a central-
// difference d(ydot)/dy of a System, compared entry by entry with System::jacobian, with the
// finite difference's own error estimated (steps h and h/2) so that the comparison does not
// blame the analytic derivative for truncation or rounding in its twin. Every component's
// Jacobian test calls compare_jacobian; the CVODE driver calls pattern_defect.
#include <string>
#include <vector>

#include "wetgrain/system/system.hpp"

namespace wetgrain {

// Empty when `pattern` is a valid structure for an n x n Jacobian (row_start of size n + 1 from 0
// to nonzeros(), columns strictly increasing and in range within each row, every diagonal entry
// stored); otherwise a sentence saying what is wrong and where.
std::string pattern_defect(const SparsityPattern& pattern, int n);

struct FiniteDifferenceOptions {
  // Central differences err by ~h^2 |f'''| (truncation) plus ~eps |f| / h (rounding); the sum is
  // smallest at h ~ cbrt(eps) of the variable's scale (6.06e-6), not at sqrt(eps) which is the
  // optimum of one-sided differences. The step of column j is relative_step * typical scale s_j.
  double relative_step = 6.0e-6;
  // s_j = max(|y_j|, atol_j / reference_rtol): a state entry near zero still has the size its
  // tolerance implies (atol ~ rtol x typical magnitude), so that y_j = 0 gets a sensible step.
  double reference_rtol = 1e-6;
  // Overrides s_j when not empty (one value per state entry, in the entry's unit). Give it when
  // atol_j / reference_rtol misjudges an entry that sits at zero (velocities at rest): a step far
  // below the natural scale inflates the rounding bound and so blunts the check on that column.
  std::vector<double> typical_scale;
  // A finite-difference entry outside the pattern is reported when it is distinguishable from its
  // own error (above 4 x the estimate) and larger, scaled by s_j, than this fraction of its row's
  // largest scaled entry max_l |J_il| s_l: smaller couplings cannot matter to Newton's iteration.
  double outside_pattern_threshold = 1e-8;
};

struct OutsidePatternEntry {
  int row = -1;
  int column = -1;
  double value = 0.0;           // the central difference
  double error_estimate = 0.0;  // its estimated error
};

struct FiniteDifferenceJacobian {
  SparsityPattern pattern;             // the system's, copied
  std::vector<double> values;          // central difference (step h) at each pattern position
  std::vector<double> error_estimate;  // same order: 4/3 |D(h) - D(h/2)| + a rounding bound
  std::vector<double> typical_scale;   // s_j of each column
  std::vector<double> steps;           // h_j actually used (exactly representable)
  std::vector<double> row_scale;       // max over the row's entries, in or out, of |D_ij| s_j
  std::vector<OutsidePatternEntry> outside_pattern;  // significant entries missing, largest first
  long rhs_evaluations = 0;
};

// Four rhs evaluations per column (y_j +- h_j, y_j +- h_j / 2) at fixed t. Throws
// std::runtime_error naming the entry when rhs fails or y has the wrong size.
FiniteDifferenceJacobian finite_difference_jacobian(System& system, double t,
                                                    const std::vector<double>& y,
                                                    const FiniteDifferenceOptions& options = {});

struct JacobianEntryComparison {
  int row = -1;
  int column = -1;
  double analytic = 0.0;
  double finite_difference = 0.0;
  double error_estimate = 0.0;  // of the finite difference
  // The part of |analytic - finite_difference| that the finite difference's own error cannot
  // explain, relative to |analytic| + negligible_relative_to_row x row scale / s_j.
  double relative_error = 0.0;
};

struct JacobianCheckOptions {
  FiniteDifferenceOptions finite_difference;
  // Entries below this fraction of their row's largest scaled entry are judged against that
  // floor rather than against their own size (a stored zero whose twin is rounding noise passes).
  double negligible_relative_to_row = 1e-10;
  int entries_listed = 10;  // how many of the worst entries the comparison keeps
};

struct JacobianComparison {
  double max_relative_error = 0.0;  // over pattern entries, see JacobianEntryComparison
  JacobianEntryComparison worst;
  std::vector<JacobianEntryComparison> largest_errors;  // worst first, only relative_error > 0
  // How good the twin itself was: max over pattern entries of its error estimate relative to
  // |J_fd| + row scale / s_j, i.e. to the entry or, for an entry small in its row, to the row.
  // Rounding alone gives ~1e-10. A check whose twin is poor (a kink within h of y, a step far
  // from the entry's natural scale) proves little even when it passes: look at this number.
  double max_finite_difference_relative_error = 0.0;
  std::vector<OutsidePatternEntry> outside_pattern;
  FiniteDifferenceJacobian finite_difference;

  bool passes(double tolerance) const {
    return max_relative_error <= tolerance && outside_pattern.empty();
  }
  // Several lines naming the worst entries and the missing ones by System::entry_name.
  std::string report(const System& system) const;
};

// Evaluates System::jacobian at (t, y), its finite-difference twin, and compares them.
JacobianComparison compare_jacobian(System& system, double t, const std::vector<double>& y,
                                    const JacobianCheckOptions& options = {});

}  // namespace wetgrain
