#pragma once
// The statistics of one run (stats.json): one type that both steppers fill, one writer and one
// reader. The run library writes it at the end of a run; `wetgrain bench` and the tests read it.
#include <array>
#include <optional>
#include <string>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/quasistatic/quasistatic_solver.hpp"
#include "wetgrain/system/mechanics_system.hpp"

namespace wetgrain::run {

// The counts of MechanicsEventCounts and of CvodeStats, in one order (a checkpoint's): the event
// counts are summed, saved and restored through the first list; the CVODE counts are saved and
// restored through the second (CvodeStats::operator+= sums them).
const std::array<long MechanicsEventCounts::*, 14>& event_count_fields();
const std::array<long CvodeStats::*, 18>& cvode_count_fields();

// Sums the counts of two MechanicsEventCounts (the worst changes: the larger of the two).
MechanicsEventCounts& operator+=(MechanicsEventCounts& sum, const MechanicsEventCounts& e);

struct BalanceStats {  // a conserved quantity: water [m^3] or air [kg]
  double initial = 0.0, final_amount = 0.0, boundary_inflow = 0.0, balance_error = 0.0;
};

// What CVODE adds to a run's statistics: the driver's counters summed over every integrator the
// run made, and the events of every system it made.
struct CvodeRunStats {
  CvodeStats totals;
  MechanicsEventCounts events;
  long pore_geometry_refreshes = 0;
  // The uniform mode's saturation rule at segment starts (GranularModel::apply_saturation_rule).
  long menisci_submerged = 0, menisci_formed = 0;
  // The normal law's branch: "events" or "error_control" (cvode.normal_branch; auto decides by
  // size); empty for the water's CVODE of the quasi-static integrator, which has no contacts.
  std::string normal_branch;
  // The LU of the Newton matrix: "klu" or "umfpack" (cvode.linear_solver); empty as normal_branch.
  std::string linear_solver;
};

// One dynamic episode of the quasi-static integrator: where equilibrium was lost, why, and what the
// dynamics cost until it held again (QuasiStaticStepper, stepper.hpp).
struct DynamicEpisode {
  double start = 0.0;         // path time of the hand-over [s]
  double end = -1.0;          // path time of the return; < 0: the run ended inside the episode
  long steps = 0;             // the dynamic integrator's steps
  double wall_seconds = 0.0;
  std::string reason;         // why equilibrium was lost (the solver's words)
};

// What the quasi-static integrator adds to a run's statistics: its solvers' counts summed (each
// return from the dynamics makes a new solver), and the dynamic episodes.
struct QuasiStaticRunStats {
  quasistatic::QuasiStaticStats solver;
  std::string dynamics;              // "explicit" or "cvode": the hand-over's integrator
  std::string linear_solver;         // the Newton matrix's LU, "klu" or "umfpack" (auto decides by size)
  long episodes = 0;
  long dynamic_steps = 0;
  double dynamic_simulated_time = 0.0, dynamic_wall_seconds = 0.0;
  long return_attempts = 0;          // equilibrium solves tried from a dynamic state
  long returns_refused = 0;          // of them, those that did not converge (the dynamics went on)
  std::vector<DynamicEpisode> log;   // the first 50 episodes
  static constexpr std::size_t log_limit = 50;
  // Liquid water staggered by CVODE (quasistatic.water = cvode): the water advances (one per
  // increment), their wall time, and CVODE's counts and the water's events over all of them.
  long water_advances = 0;
  double water_wall_seconds = 0.0;
  CvodeRunStats water;
};

// Sums another integrator's or system's CVODE statistics into `sum` (a quasi-static run's
// episodes, one CvodeStepper each).
CvodeRunStats& operator+=(CvodeRunStats& sum, const CvodeRunStats& other);

struct RunStats {
  std::string integrator;  // "explicit", "cvode" or "quasistatic"
  std::string scene;       // the scene file's path
  double wall_seconds = 0.0;
  long steps = 0;
  long rhs_evaluations = 0;
  double time_step = 0.0, critical_time_step = 0.0;  // the explicit scheme's [s]
  double density_scaling = 1.0, local_damping = 0.0;
  double simulated_time = 0.0;
  long neighbour_list_builds = 0;
  long equilibrium_checks = 0;
  ContactEvents events;
  long pore_rebuilds = 0, floods = 0, drains = 0, submerged_menisci = 0;
  long grains = 0;
  double final_porosity = 0.0;
  long snapshots = 0;
  std::optional<BalanceStats> water;  // liquid and full modes
  std::optional<BalanceStats> air;    // full mode
  std::optional<CvodeRunStats> cvode;
  std::optional<QuasiStaticRunStats> quasistatic;

  // stats.json's text.
  std::string to_json() const;
  // Reads what to_json wrote. Throws std::runtime_error naming `origin` on a text it cannot read.
  // Counts that to_json does not write (some MechanicsEventCounts fields) are left at zero.
  static RunStats from_json(const std::string& text, const std::string& origin = "stats.json");
};

}  // namespace wetgrain::run
