#pragma once
// The grains, their contacts and their menisci as one ODE system for the implicit integrator
// (MODEL.md section 7), in water modes dry, uniform (menisci at the path's suction) and liquid
// (every meniscus's water volume a state, film flow by eq 13 between the menisci of each grain
// and with the boundary grains' films):
//   state: per grain (x, y, theta, vx, vy, omega); per neighbour-list pair (xi, delta_max), the
//   tangential spring and the largest overlap, as states with their own equations, and in liquid
//   mode its meniscus volume V; in liquid mode one last entry, the cumulative boundary inflow
//   (so that sum V - inflow is a linear invariant of the ODE, which BDF keeps to rounding);
//   modes (changed only by events): solids touching, loading/unloading of the normal law,
//   stick/slip, meniscus present, and the boundary walk that follows from the bonds.
// The pair list is the neighbour list (a superset of the interacting pairs), so the state layout
// and the Jacobian pattern only change when the list is rebuilt (a neighbour-expiry event).
#include <functional>
#include <map>
#include <tuple>
#include <vector>

#include "wetgrain/capillary/bridge.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/system/state_layout.hpp"
#include "wetgrain/system/system.hpp"

namespace wetgrain {

struct MechanicsEventCounts {
  long contact_onsets = 0, contact_losses = 0, unloadings = 0, reloadings = 0;
  long slips = 0, sticks = 0, menisci_formed = 0, menisci_ruptured = 0, neighbour_rebuilds = 0;
  long closest_approaches = 0;  // events that only split a step (no restart)
  long water_settlements = 0;   // liquid mode: events at which pending menisci or grain films got water
  long pore_changes = 0;        // liquid mode with pores: floods, drains and submerged menisci at events
  // Time of the latest event of each kind [s] (-1: none yet), for tests and diagnostics.
  double last_onset = -1, last_loss = -1, last_unloading = -1, last_reloading = -1, last_slip = -1,
         last_stick = -1, last_rupture = -1;
  double last_rupture_gap = 0.0;  // [m]
};

class MechanicsSystem : public System {
 public:
  // `controls(t)` gives p, phi_mob, s and mu at time t (the loading path within one segment).
  MechanicsSystem(GranularModel& model, std::function<Controls(double)> controls, double position_tolerance);

  int size() const override { return layout_.size(); }
  void state(double* y) const override;
  int rhs(double t, const double* y, double* ydot) override;
  const SparsityPattern& pattern() const override { return pattern_; }
  int jacobian(double t, const double* y, double* values) override;
  void absolute_tolerances(double* atol) const override;
  std::string entry_name(int i) const override { return layout_.name(i); }
  int root_count() const override;
  void roots(double t, const double* y, double* g) override;
  void root_directions(int* direction) const override;  // all events are falling crossings
  EventOutcome handle_events(double t, const double* y, const int* found) override;
  void observe(double t, const double* y) override;
  // x' = vx, y' = vy, theta' = omega of every grain.
  std::vector<std::pair<int, int>> kinematic_pairs() const override;

  const StateLayout& layout() const { return layout_; }
  // Liquid mode: what the Newton matrix keeps of the film flow's derivatives. `exact`: all of them
  // (the analytic Jacobian). `volumes`: only those with respect to the meniscus volumes, not to
  // the grain positions: the film-flow rows then couple only the menisci of one grain, which cuts
  // KLU's fill. Newton converges to the same BDF solution with either (a modified Newton
  // iteration); the difference is cost, measured in docs/benchmarks.md.
  enum class WaterJacobian { exact, volumes };
  void set_water_jacobian(WaterJacobian choice);
  // Friction as modes switched by stick/slip events (0, the default), or regularised: a
  // viscoplastic return of the tangential spring to mu N_delta in this time [s], no events. A
  // point on the speed/accuracy chart (docs/benchmarks.md), not the model.
  void set_friction_relaxation(double seconds);
  // The normal law's loading/unloading branch as a mode switched by events (false, the default),
  // or read from the state (delta < delta_max: unloading), its kink left to error control, with
  // delta_max pulled up to delta in tau_p = 1e-3 sqrt(m_min / 2 K_D) while loading.
  void set_normal_branch_by_state(bool by_state);
  const MechanicsEventCounts& event_counts() const { return counts_; }
  // Copies y into the model's grains and refreshes the contacts' force records and the grains'
  // unbalanced forces (for outputs and the equilibrium test).
  void sync_model(double t, const double* y);
  // At the start of an integration session (a path breakpoint): sticking contacts beyond the
  // Coulomb limit of the controls at t are switched to sliding. Returns how many.
  long refresh_friction_modes(double t);
  // Restart point (e.g. at a path breakpoint): the state to give the next integrator.
  void set_state(double t, const std::vector<double>& y);

 private:
  void build_layout();
  void build_pattern();
  void initialise_modes();
  // Liquid mode (mechanics_water.cpp). The menisci holding water, per grain, the boundary
  // grains and the walk's centre are modes, refreshed at events.
  void refresh_water_topology();
  // Solves every wet meniscus from its volume in y (with derivatives if asked) into bridge_;
  // false where one has no bridge (a trial state past rupture).
  bool solve_menisci(const double* y, bool derivatives);
  void water_rhs(const double* y, double boundary_suction, double* ydot) const;
  void water_jacobian(const double* y, double boundary_suction, const std::function<void(int, int, double)>& add) const;
  void water_pattern(std::vector<std::vector<std::int64_t>>& rows) const;
  int volume_index(std::size_t pair) const { return pair_offset_ + pair_entries_ * static_cast<int>(pair) + 2; }
  Vec2 position(const double* y, int grain) const;
  // Liquid mode, gap > 0: (1 - 1e-3) D_rupt(volume) / gap - 1, the rupture root (0.1 % before
  // the rupture distance of the meniscus's own water: Lian's, or where the neck closes first);
  // -1 for an empty meniscus.
  double liquid_rupture_margin(const Contact& k, double gap, double volume) const;
  // The path's suction, as the boundary suction in liquid mode.
  double boundary_suction(double t) const;
  // Largest suction a meniscus can hold at `gap` between radii (r1, r2), from a table built
  // once per radius pair (log-log interpolation; 400 points over six decades of gap).
  double max_suction(double r1, double r2, double gap);

  GranularModel& model_;
  std::function<Controls(double)> controls_;
  double position_tolerance_;
  StateLayout layout_;
  SparsityPattern pattern_;
  int pair_offset_ = 0;
  int pair_entries_ = 2;   // xi, delta_max (+ V in liquid mode)
  bool liquid_ = false;
  bool flooding_ = false;  // liquid mode with the model's pore field built (initialise_pores)
  double friction_relaxation_ = 0.0;
  double plastic_relaxation_ = 0.0;  // 0: the branch is a mode; else tau_p [s] (see pair_dynamics)
  WaterJacobian water_jacobian_ = WaterJacobian::exact;
  int inflow_index_ = -1;  // liquid mode: the cumulative boundary inflow entry
  double water_tolerance_ = 0.0;  // absolute tolerance of a meniscus volume [m^3]
  std::vector<char> wet_;                       // per pair: a meniscus holding water (liquid)
  std::vector<std::vector<int>> menisci_of_;    // per grain: its wet pairs
  std::vector<char> on_boundary_;
  Vec2 walk_centre_;
  std::vector<capillary::BridgeState> bridge_;       // per pair, last solve (liquid)
  std::vector<capillary::BridgeDerivatives> bridge_d_;
  std::vector<Vec2> reference_;  // positions at the last neighbour-list build
  std::vector<double> saved_state_;
  MechanicsEventCounts counts_;
  std::map<std::tuple<double, double, double>, std::vector<std::pair<double, double>>> max_suction_tables_;
};

}  // namespace wetgrain
