#pragma once
// The run's outputs of one state (internal to src/run): snapshots, the pore and meniscus tables,
// and the creep test of a hold's equilibrium.
#include <string>
#include <utility>
#include <vector>

#include "wetgrain/model/snapshot.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"

namespace wetgrain::run {

Snapshot make_snapshot(const GranularModel& m, double t, const std::string& label, const Controls& c);
// The pore-size table of the current state: one row per closed pore (write_pore_sizes_csv).
std::string pore_table(const GranularModel& m, const std::string& label);
// One row per meniscus (Figure 15; see the .cpp for the columns).
std::string menisci_table(const GranularModel& m, double t, const std::string& label);
// The creep test of a hold's equilibrium: the porosity has changed by less than rate x window
// over the last `window` of the hold (rows are (t, porosity) at output times, oldest first). False
// while the hold is younger than the window: creep cannot be ruled out yet.
bool creeping_slower_than(const std::vector<std::pair<double, double>>& rows, double t, double window, double rate);

}  // namespace wetgrain::run
