#pragma once
// The statistics of one run (stats.json): one type that both steppers fill, one writer and one
// reader. The run library writes it at the end of a run; `wetgrain bench` and the tests read it.
#include <array>
#include <optional>
#include <string>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/mechanics_system.hpp"

namespace wetgrain::run {

// The counts of MechanicsEventCounts and of CvodeStats, in one order (a checkpoint's): the event
// counts are summed, saved and restored through the first list; the CVODE counts are saved and
// restored through the second (CvodeStats::operator+= sums them).
const std::array<long MechanicsEventCounts::*, 13>& event_count_fields();
const std::array<long CvodeStats::*, 16>& cvode_count_fields();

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
};

struct RunStats {
  std::string integrator;  // "explicit" or "cvode"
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

  // stats.json's text.
  std::string to_json() const;
  // Reads what to_json wrote. Throws std::runtime_error naming `origin` on a text it cannot read.
  // Counts that to_json does not write (some MechanicsEventCounts fields) are left at zero.
  static RunStats from_json(const std::string& text, const std::string& origin = "stats.json");
};

}  // namespace wetgrain::run
