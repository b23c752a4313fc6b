#pragma once
// What an integrator sees of a model (docs/develop/architecture.md, rule 2): a state vector, its
// right-hand side, a sparse Jacobian with a fixed pattern, root functions for events, and the
// event handler. Integrators never see physics; only cvode_integrator.cpp includes SUNDIALS.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace wetgrain {

// Compressed sparse row structure of the Jacobian d(ydot)/dy. Every diagonal entry is stored,
// even where it is zero (SUNDIALS 6.4.1 is O(M N) without it: docs/theory/integration.md, "SUNDIALS 6.4.1 and KLU: what the driver relies on", item 4). Columns sorted.
struct SparsityPattern {
  std::vector<std::int64_t> row_start;  // size n + 1
  std::vector<std::int64_t> columns;    // size nnz
  int size() const { return row_start.empty() ? 0 : static_cast<int>(row_start.size()) - 1; }
  std::int64_t nonzeros() const { return static_cast<std::int64_t>(columns.size()); }
  // Position of (row, column) in `columns`, or -1 when not in the pattern.
  std::int64_t find(int row, int column) const;
  bool operator==(const SparsityPattern& o) const { return row_start == o.row_start && columns == o.columns; }
};

// What an event did to the system, so that the integrator knows what to redo.
struct EventOutcome {
  bool state_changed = false;    // y was modified (a re-initialisation is needed)
  bool modes_changed = false;    // rhs changed discontinuously (a re-initialisation is needed)
  // Only modes changed, the state is untouched and the system asks to carry on without a
  // re-initialisation: the integrator keeps its history and lets its error control (and its
  // Newton failures, which refresh the Jacobian) absorb the switch. Ignored when anything else
  // changed.
  bool keep_history = false;
  bool layout_changed = false;   // size() and the meaning of entries changed: reallocate
  bool pattern_changed = false;  // pattern() changed: KLU must analyse again
  bool stop = false;             // the system asks the integration to stop here
};

class System {
 public:
  virtual ~System() = default;

  virtual int size() const = 0;
  // Current state (initial, or as left by the last event).
  virtual void state(double* y) const = 0;
  // dy/dt. A pure function of (t, y) and the discrete modes (changed only by handle_events):
  // CVODE calls it at trial states. Returns 0 on success, > 0 for a recoverable failure (the
  // integrator retries with a smaller step), < 0 for an unrecoverable one.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  virtual const SparsityPattern& pattern() const = 0;
  // Values of d(ydot)/dy in pattern order (values has pattern().nonzeros() entries).
  virtual int jacobian(double t, const double* y, double* values) = 0;
  // Absolute tolerance of each entry, in its own unit (m, m/s, m^3, Pa do not share one).
  virtual void absolute_tolerances(double* atol) const = 0;
  // "grain 12: x [m]"
  virtual std::string entry_name(int i) const = 0;

  // (position, velocity) entry pairs whose equations are exactly position' = velocity, with no
  // other term (their Jacobian rows hold a single 1). The implicit integrator may eliminate those
  // rows from its Newton systems (a Schur complement); none by default.
  virtual std::vector<std::pair<int, int>> kinematic_pairs() const { return {}; }

  // Root functions whose sign changes are events.
  virtual int root_count() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) {}
  // +1: only rising crossings count, -1 only falling, 0 both (CVodeSetRootDirection).
  virtual void root_directions(int* direction) const {
    for (int k = 0; k < root_count(); ++k) direction[k] = 0;
  }
  // Called when roots were found at time t (found[k] = +1 or -1 for the roots that crossed, 0
  // otherwise) with the state y there. May change modes, the state and the layout; afterwards
  // state() returns the state to restart from.
  virtual EventOutcome handle_events(double t, const double* y, const int* found) = 0;
  // Called at every accepted output/stop time with the state there (no change allowed).
  virtual void observe(double /*t*/, const double* /*y*/) {}
};

}  // namespace wetgrain
