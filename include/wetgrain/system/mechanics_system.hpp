#pragma once
// The grains, their contacts and their menisci as one ODE system for the implicit integrator
// (docs/theory/integration.md), in water modes dry, uniform (menisci at the path's suction) and liquid
// (every meniscus's water volume a state, film flow by eq 13 between the menisci of each grain
// and with the boundary grains' films):
//   state: per grain (x, y, theta, vx, vy, omega); per neighbour-list pair (xi, delta_max), the
//   tangential spring and the largest overlap, as states with their own equations, and in liquid
//   mode its meniscus volume V; in liquid mode one last entry, the cumulative boundary inflow
//   (so that sum V - inflow is a linear invariant of the ODE, which BDF keeps to rounding);
//   modes (changed only by events): solids touching, loading/unloading of the normal law,
//   stick/slip, meniscus present, and the boundary walk that follows from the bonds.
// In full mode (water.mode = full) the pores' gas and the menisci's dissolved air join the state
// (mechanics_gas.cpp): per pair a fourth entry, its meniscus's dissolved air; per closed, unflooded
// pore its vapour and dry-air masses; and a last entry, the cumulative air inflow (so that
// sum(dissolved air) + sum(pore air) - air inflow is a second linear invariant, and the vapour
// counts in the water's). The pore network follows the bonds, which change only at events; the
// pores' gas volumes, free areas and centroids are refreshed at every event and at a pore-geometry
// root (grains moved cvode.pore_refresh_distance, or a meniscus's water changed by 10 %, since the
// last refresh), the contents carried over exactly (water::PoreField::rebuild).
// The pair list is the neighbour list (a superset of the interacting pairs), so the state layout
// and the Jacobian pattern only change when the list is rebuilt (a neighbour-expiry event).
#include <array>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "wetgrain/capillary/bridge.hpp"
#include "wetgrain/model/contact_law.hpp"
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
  long switches_without_restart = 0;  // mode switches carried on without a restart (set_continue_after_switches)
  // Sticking contacts found beyond their Coulomb limit at a restart (a stick -> slip crossing
  // CVODE's root finding did not see) and put to slide there: 0 when every crossing is located.
  long friction_corrections = 0;
  // Largest change an event made to (water - inflow) and to (air - air inflow), relative to the
  // larger of the totals before and after it: 0 to rounding when every carry is exact.
  double worst_event_water_change = 0.0, worst_event_air_change = 0.0;
  // Time of the latest event of each kind [s] (-1: none yet), for tests and diagnostics.
  double last_onset = -1, last_loss = -1, last_unloading = -1, last_reloading = -1, last_slip = -1,
         last_stick = -1, last_rupture = -1;
  double last_rupture_gap = 0.0;  // [m]
};

class MechanicsSystem : public System {
 public:
  // `controls(t)` gives p, phi_mob, s and mu at time t (the loading path within one segment).
  // `grains_frozen`: the water alone (see grains_frozen()).
  MechanicsSystem(GranularModel& model, std::function<Controls(double)> controls, double position_tolerance,
                  bool grains_frozen = false);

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
  bool branch_read_from_state() const { return plastic_relaxation_ > 0.0; }
  // The scene's cvode.normal_branch for a sample of `grains`: "events" or "error_control" as
  // given; "auto" is error_control with CVODE from normal_branch_by_state_from grains on. There
  // the branch switches of a loaded sample grow with N, each a restart with a new factorisation,
  // so that located one by one they cost N^2.5 per simulated second, while the kink under error
  // control costs what the steps cost (docs/benchmarks.md, "Session 15"). With IDA
  // (inertia_free) auto is events at every size: its Newton iteration on the algebraic force
  // balance fails at a kink read from the state (639 convergence failures on the 1 000-grain
  // cost-scaling ramp, 3.5 times the event mode's CPU: measured).
  static constexpr int normal_branch_by_state_from = 1000;
  static bool normal_branch_by_state(const std::string& choice, int grains, bool inertia_free);
  // Stick <-> slip and loading <-> unloading events with nothing else: the modes switch at the
  // root-found time as always, but the state is left as it is and CVODE carries on without a
  // re-initialisation (true), or restarts as after any event (false, the default). A point on
  // the speed/accuracy chart (docs/benchmarks.md).
  void set_continue_after_switches(bool carry_on);
  const MechanicsEventCounts& event_counts() const { return counts_; }
  // Copies y into the model's grains and refreshes the contacts' force records and the grains'
  // unbalanced forces (for outputs and the equilibrium test).
  void sync_model(double t, const double* y);
  // At the start of an integration session (a path breakpoint): sticking contacts beyond the
  // Coulomb limit of the controls at t are switched to sliding. Returns how many.
  long refresh_friction_modes(double t);
  long refresh_friction_modes(double t, std::vector<double>& state);
  // Full mode: the pore geometry is refreshed when some grain has moved this far [m] (or a
  // meniscus's water changed by 10 %) since the last refresh. Default: 1 % of the mean radius.
  void set_pore_refresh_distance(double metres);
  // ... or when a meniscus's water changed by this fraction (default 0.1).
  void set_pore_refresh_water_fraction(double fraction);
  long pore_refreshes() const { return pore_refreshes_; }
  // Restart point (e.g. at a path breakpoint): the state to give the next integrator.
  void set_state(double t, const std::vector<double>& y);
  // The water alone, at fixed geometry (the quasi-static integrator's staggered liquid water,
  // quasistatic.water = cvode): the grains, their velocities and the contact histories keep zero
  // derivatives, so that CVODE moves only the menisci's water (and in full mode the gases) with
  // their own events (rupture as a meniscus drains, flooding, draining); the mechanical roots
  // (contact, branch, stick/slip) are off, the Jacobian pattern is the water's plus the diagonal
  // (the position columns of the water rows cost no fill: the positions' own rows are diagonal),
  // and no positions are eliminated. sync_model leaves the model's grain forces alone. Chosen at construction.
  bool grains_frozen() const { return frozen_; }

 private:
  void build_layout();
  void build_pattern();
  // Each pair's tangential spring and largest overlap from `state` into the contacts, before a
  // new layout is laid out from the model.
  void store_histories(const std::vector<double>& state);
  void initialise_modes();
  // Adds a Jacobian entry at (row, column) of the pattern (a logic error outside it).
  struct EntryAdder {
    const SparsityPattern& pattern;
    double* values;
    void operator()(int row, int column, double value) const;
  };
  // The components' Jacobian entries (jacobian sums them).
  void grain_jacobian(const EntryAdder& add) const;
  void pair_jacobian(const Controls& c, const double* y, const EntryAdder& add) const;
  void boundary_jacobian(const Controls& c, const EntryAdder& add) const;
  // The components' root functions (roots assembles them).
  void pair_roots(const Controls& c, const double* y, double* g);
  double neighbour_root(const double* y) const;
  // A pair's kinematics from the state y (its grains' displacements from the reference, velocities, spins).
  contact_law::PairKinematics pair_kinematics_of(const Contact& k, const double* y) const;
  // A touching contact's friction mode from its elongation, sliding velocity and normal spring:
  // sliding (slip_sign +-1) where the sticking force exceeds the Coulomb limit (or at zero
  // friction), else sticking; sliding without a tangential dashpot puts xi on the limit.
  void decide_friction_mode(Contact& k, double friction, double spring, double sliding_velocity, double& xi) const;
  // Puts a touching contact to slide in the direction of its sticking force trial; without a
  // tangential dashpot xi goes onto the limit (with one, xi is continuous).
  void start_sliding(Contact& k, double trial, double limit, double& xi) const;
  // The normal spring force N_delta of a touching contact's mode (its branch, as the right-hand
  // side and the roots use it; the history's own rule differs at delta = delta_max): the Coulomb
  // limit a mode decision must use, or a contact inside its limit is put to slide backwards.
  double mode_spring(const Contact& k, double overlap, double max_overlap) const;
  // The components' parts of the right-hand side (rhs sums them).
  bool pair_rhs(const Controls& c, const double* y, double* ydot, std::vector<Vec2>& force,
                std::vector<double>& torque) const;
  void boundary_forces(const Controls& c, const double* y, std::vector<Vec2>& force) const;
  void grain_rhs(const double* y, const std::vector<Vec2>& force, const std::vector<double>& torque,
                 double* ydot) const;
  // Event handling (handle_events), by responsibility.
  struct FiredRoots {
    bool neighbours = false, pores = false;  // the neighbour-list expiry, the pore refresh
    bool only_closest_approaches = false;    // nothing changes
    bool only_switches = false;              // friction and normal-branch switches only
  };
  FiredRoots classify_roots(const int* found) const;
  bool pair_events(double t, const int* found, double friction, bool capillarity, std::vector<double>& state);
  void contact_event(double t, std::size_t pair, double friction, bool capillarity, std::vector<double>& state);
  void branch_event(double t, std::size_t pair, std::vector<double>& state);
  void friction_event(double t, std::size_t pair, double friction, std::vector<double>& state);
  bool rupture_event(double t, std::size_t pair, std::vector<double>& state);
  void carry_water(double suction, bool bonds_changed, std::vector<double>& state);
  void rebuild_neighbours(const std::vector<double>& state, EventOutcome& out);
  void refresh_topology(const std::vector<double>& state, bool water_unchanged, EventOutcome& out);
  // Liquid mode (mechanics_water.cpp). The menisci holding water, per grain, the boundary
  // grains and the walk's centre are modes, refreshed at events.
  void refresh_water_topology();
  // Solves every wet meniscus from its volume in y (with derivatives if asked) into bridge_;
  // false where one has no bridge (a trial state past rupture).
  bool solve_menisci(const double* y, bool derivatives);
  void water_rhs(const double* y, double boundary_suction, double* ydot) const;
  void water_jacobian(const double* y, double boundary_suction, const std::function<void(int, int, double)>& add) const;
  void water_pattern(std::vector<std::vector<std::int64_t>>& rows) const;
  int volume_index(std::size_t pair) const { return pairs_.index(pair, 2); }
  // Full mode (mechanics_gas.cpp).
  int air_index(std::size_t pair) const { return pairs_.index(pair, 3); }
  int gas_index(int slot, int species) const { return pores_.index(slot, species); }  // 0 vapour, 1 air
  // The gas slots, conduits and meniscus sides of the model's pore field (after pore_water_step).
  void refresh_gas_topology();
  // State <-> model for the full mode's entries: dissolved air, pore contents, air inflow.
  void read_gas_state(const double* y);
  void write_gas_state(double* y) const;
  void gas_rhs(double t, const double* y, double* ydot) const;
  void gas_jacobian(double t, const double* y, const std::function<void(int, int, double)>& add) const;
  double pore_refresh_root(const double* y) const;
  Vec2 position(const double* y, int grain) const;
  // Liquid mode, gap > 0: (1 - 1e-3) D_rupt(volume) / gap - 1, the rupture root (0.1 % before
  // the rupture distance of the meniscus's own water: Lian's, or where the neck closes first);
  // -1 for an empty meniscus.
  double liquid_rupture_margin(const Contact& k, double gap, double volume) const;
  // The liquid mode's root of a wet pair into `root`: the rupture margin where the grains are
  // apart, and the suction's approach to s_sat where flooding can happen (not for a meniscus
  // `saturated` at the last event).
  void liquid_roots(const Controls& c, const Contact& k, double gap, double volume, bool saturated, double& root) const;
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
  // The components' slices of the state: per grain x, y, theta, vx, vy, omega; per pair xi,
  // delta_max (+ V in liquid mode, + its dissolved air in full mode); per closed pore holding gas
  // its vapour and dry air.
  StateLayout::Slices grains_, pairs_, pores_;
  int pair_entries_ = 2;   // the pair's block size: xi, delta_max (+ V in liquid mode, + air in full)
  bool liquid_ = false;
  bool frozen_ = false;    // grains_frozen()
  bool flooding_ = false;  // liquid mode with the model's pore field built (initialise_pores)
  double friction_relaxation_ = 0.0;
  bool continue_after_switches_ = false;
  double plastic_relaxation_ = 0.0;  // 0: the branch is a mode; else tau_p [s] (see pair_dynamics)
  WaterJacobian water_jacobian_ = WaterJacobian::exact;
  int inflow_index_ = -1;  // liquid mode: the cumulative boundary inflow entry
  // Full mode.
  bool full_ = false;
  int air_inflow_index_ = -1;
  struct GasConduit {
    int slot_i = 0, slot_j = -1;  // slot_j = -1: the exterior
    double air_conductance = 0.0;     // eqs 4-6 [kg/(Pa s)]
    double vapour_conductance = 0.0;  // eq 7 [m^3/s]
  };
  std::vector<int> gas_pore_of_slot_;   // slot -> pore id
  std::vector<double> gas_volume_;      // per slot [m^3], frozen between refreshes
  std::vector<GasConduit> conduits_;
  // Per pair, the sides of its meniscus: a slot, kExterior, or kNoGas (a flooded pore, or no bond);
  // the second is kSamePore where both sides are one pore (it then faces all of A_LAT).
  static constexpr int kExterior = -1, kNoGas = -2, kSamePore = -3;
  std::vector<std::array<int, 2>> meniscus_sides_;
  std::vector<Vec2> pore_reference_;          // positions at the last pore refresh
  std::vector<double> pore_reference_volume_; // per pair, meniscus volume then
  double pore_refresh_distance_ = 0.0;
  double pore_refresh_water_fraction_ = 0.1;
  long pore_refreshes_ = 0;
  double vapour_tolerance_ = 0.0, air_tolerance_ = 0.0, dissolved_tolerance_ = 0.0;
  double water_tolerance_ = 0.0;  // absolute tolerance of a meniscus volume [m^3]
  std::vector<char> wet_;                       // per pair: a meniscus holding water (liquid)
  std::vector<char> saturated_;                 // per pair: its suction at or below s_sat at the last event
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
