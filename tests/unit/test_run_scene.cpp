// `wetgrain run` end to end on a 40-grain scene (tests/data/small_loading.ini): determinism,
// the Love-Weber stress against the applied p at equilibrium, irreversible compaction, outputs
// that never pose as results when a run fails, and input errors.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "temp_dir.hpp"
#include "wetgrain/run/run_stats.hpp"
#include "wetgrain/run/stepper.hpp"
#include "wetgrain/system/mechanics_system.hpp"

namespace {

std::string temp_dir() { return wetgrain::testing::temp_dir("scene"); }

struct Outcome {
  int exit_code;
  std::string err;
};

Outcome run(const std::string& args) {
  const std::string err_file = temp_dir() + "/stderr";
  const std::string command = std::string(WETGRAIN_BINARY) + " run " + args + " --quiet >/dev/null 2>" + err_file;
  const int status = std::system(command.c_str());
  std::ifstream in(err_file);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

// Rows of timeseries.csv as numbers (comment and header lines skipped).
std::vector<std::vector<double>> rows(const std::string& csv, std::vector<std::string>& header) {
  std::vector<std::vector<double>> out;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ',')) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::vector<double> row;
    for (const std::string& x : fields) row.push_back(std::strtod(x.c_str(), nullptr));
    out.push_back(row);
  }
  return out;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == name) return k;
  }
  FAIL("no column " << name);
  return 0;
}

// Grain centres (x, y) of a sample file's text, in file order.
std::vector<std::pair<double, double>> positions(const std::string& text) {
  std::vector<std::pair<double, double>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<std::string> w;
    std::string x;
    while (f >> x) w.push_back(x);
    if (w.size() == 8 && std::isdigit(static_cast<unsigned char>(w[0][0]))) {
      out.emplace_back(std::stod(w[1]), std::stod(w[2]));
    }
  }
  return out;
}

// The largest distance between the same grain in two lists of centres (the same grains, in order).
double largest_shift(const std::vector<std::pair<double, double>>& a, const std::vector<std::pair<double, double>>& b) {
  REQUIRE(a.size() == b.size());
  double largest = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    largest = std::max(largest, std::hypot(a[k].first - b[k].first, a[k].second - b[k].second));
  }
  return largest;
}

const std::string scene = std::string(WETGRAIN_SOURCE_DIR) + "/tests/data/small_loading.ini";

// One command run by both integrators: as given (the scene's explicit scheme), then with
// `--set integrator=cvode` and `cvode_sets`; their output directories and time series (the two
// headers must agree).
struct BothRuns {
  std::string explicit_dir, cvode_dir;
  std::vector<std::string> header;
  std::vector<std::vector<double>> explicit_rows, cvode_rows;
};
BothRuns run_both(const std::string& command, const std::string& cvode_sets = "") {
  BothRuns r;
  r.explicit_dir = temp_dir();
  r.cvode_dir = temp_dir();
  REQUIRE(run(command + " --out " + r.explicit_dir).exit_code == 0);
  REQUIRE(run(command + " --set integrator=cvode" + cvode_sets + " --out " + r.cvode_dir).exit_code == 0);
  std::vector<std::string> cvode_header;
  r.explicit_rows = rows(read(r.explicit_dir + "/timeseries.csv"), r.header);
  r.cvode_rows = rows(read(r.cvode_dir + "/timeseries.csv"), cvode_header);
  REQUIRE(cvode_header == r.header);
  return r;
}

}  // namespace

TEST_CASE("a scene run is deterministic, balanced and irreversible", "[scene][run]") {
  const std::string a = temp_dir(), b = temp_dir();
  REQUIRE(run(scene + " --out " + a).exit_code == 0);
  REQUIRE(run(scene + " --out " + b).exit_code == 0);
  // Byte-identical outputs for the same input (wall time aside, which is only in stats.json).
  CHECK(read(a + "/timeseries.csv") == read(b + "/timeseries.csv"));
  CHECK(read(a + "/final.sample") == read(b + "/final.sample"));
  CHECK(read(a + "/forces_002.svg") == read(b + "/forces_002.svg"));
  for (const char* f : {"stats.json", "scene.ini", "units.csv", "snapshot.pvd", "forces_000.svg"}) {
    CHECK(exists(a + "/" + f));
  }
  std::vector<std::string> header;
  const auto table = rows(read(a + "/timeseries.csv"), header);
  REQUIRE(table.size() > 50);
  const std::size_t p = column(header, "p"), lw = column(header, "love_weber_p"),
                    n = column(header, "porosity"), ke = column(header, "kinetic_energy");
  // At equilibrium (largest unbalanced force below 1e-3 of the mean contact force) the
  // Love-Weber mean stress of the contact forces equals the applied p: the boundary tractions'
  // virial is exactly -sigma A t, so what is left is the unbalanced part. (The hold at 6 kPa is
  // too short for this sample to stop creeping; the final one reaches equilibrium.)
  const std::size_t unbalanced = column(header, "unbalanced_force");
  double peak_p = 0.0;
  int balanced_rows = 0;
  for (const auto& row : table) {
    peak_p = std::max(peak_p, row[p]);
    if (row[unbalanced] < 1e-3) {
      ++balanced_rows;
      CHECK(row[lw] == Approx(row[p]).epsilon(3e-3));
    }
  }
  CHECK(balanced_rows > 0);
  CHECK(table.back()[unbalanced] < 1e-3);
  // Loading and unloading leave the sample denser (test 6.1's irreversible compression).
  CHECK(table.back()[n] < table.front()[n]);
  CHECK(table.back()[ke] < 1e-19);
}

TEST_CASE("scene errors exit 2 with one line naming file, line and key", "[scene][run]") {
  const std::string dir = temp_dir();
  std::ofstream(dir + "/bad.ini") << "sample = " << WETGRAIN_SOURCE_DIR << "/tests/data/small_40.sample\n"
                                  << "material = stiff\n[water]\nmoed = dry\n[path]\nsegment = hold 1us\n";
  Outcome o = run(dir + "/bad.ini --out " + dir + "/o1");
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("bad.ini:4") != std::string::npos);
  CHECK(o.err.find("moed") != std::string::npos);
  CHECK(o.err.find("water.mode") != std::string::npos);  // the suggestion
  CHECK_FALSE(exists(dir + "/o1"));                      // nothing written
  o = run(scene + " --set sample=nowhere.sample --out " + dir + "/o2");
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("nowhere.sample") != std::string::npos);
  o = run(scene + " --set material=granite --out " + dir + "/o3");
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("granite") != std::string::npos);
  o = run(scene + " --set explicit.time_step=1e-6s --out " + dir + "/o4");
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("critical") != std::string::npos);
  CHECK_FALSE(exists(dir + "/o4/timeseries.csv"));
}

TEST_CASE("a run that diverges reports it and leaves no result posing as one", "[scene][run]") {
  const std::string dir = temp_dir();
  const Outcome o = run(scene + " --set explicit.time_step=3e-7s --set explicit.allow_unstable=true --out " + dir);
  CHECK(o.exit_code == 1);
  CHECK(o.err.find("diverged") != std::string::npos);
  CHECK(o.err.find("nan") == std::string::npos);
  CHECK_FALSE(exists(dir + "/timeseries.csv"));
  CHECK_FALSE(exists(dir + "/stats.json"));
}

TEST_CASE("the explicit scheme and CVODE agree on the 40-grain loading", "[scene][run][cvode]") {
  const BothRuns both = run_both(scene, " --set cvode.rtol=1e-6");
  const std::string& a = both.explicit_dir;
  const std::string& b = both.cvode_dir;
  const auto pa = positions(read(a + "/final.sample")), pb = positions(read(b + "/final.sample"));
  REQUIRE(pa.size() == 40);
  REQUIRE(pb.size() == 40);
  // The explicit scheme at dt and dt/5 differs by ~3e-12 m here, CVODE at rtol 1e-6 by ~6e-12 m
  // (measured): 1e-10 m is 0.5 % of a typical overlap (2e-8 m) and still catches any real
  // difference in the model.
  CHECK(largest_shift(pa, pb) < 1e-10);
  const std::vector<std::string>& ha = both.header;
  const auto& ta = both.explicit_rows;
  const auto& tb = both.cvode_rows;
  const std::size_t n = column(ha, "porosity");
  CHECK(tb.back()[n] == Approx(ta.back()[n]).epsilon(1e-7));
  // CVODE carrying on after the friction and branch switches (no restarts there) keeps the
  // steps that straddle each switch in the old mode (docs/benchmarks.md): at rtol 1e-6 that
  // adds switches (5 slips against 4) and the final positions differ by 4e-9 m; at rtol 1e-8 the
  // events are the same and they differ by 5e-10 m (measured), against 6e-12 m with restarts.
  // Bound: 2e-9 m, a tenth of a typical overlap; porosity 1e-5 (measured 4.3e-6).
  const std::string c = temp_dir();
  REQUIRE(run(scene + " --set integrator=cvode --set cvode.rtol=1e-8 --set cvode.restart_after_switches=false --out " + c)
              .exit_code == 0);
  const auto pc = positions(read(c + "/final.sample"));
  REQUIRE(pc.size() == 40);
  CHECK(largest_shift(pa, pc) < 2e-9);
  std::vector<std::string> hc;
  const auto tc = rows(read(c + "/timeseries.csv"), hc);
  CHECK(tc.back()[n] == Approx(ta.back()[n]).epsilon(1e-5));
  CHECK(read(c + "/stats.json").find("\"switches_without_restart\": 0,") == std::string::npos);
  // and CVODE took far fewer steps: 574 against the explicit scheme's 56 000 (measured at rtol
  // 1e-6), and 1 280 right-hand sides against 56 000 force evaluations. Bound: a tenth of the
  // explicit count, an order of magnitude of margin for tolerance or event handling changes,
  // which still fails if CVODE ever steps at anything like the explicit scheme's grid.
  const wetgrain::run::RunStats se = wetgrain::run::RunStats::from_json(read(a + "/stats.json"));
  const wetgrain::run::RunStats sc = wetgrain::run::RunStats::from_json(read(b + "/stats.json"));
  REQUIRE(se.integrator == "explicit");
  REQUIRE(sc.integrator == "cvode");
  REQUIRE(sc.cvode.has_value());
  CHECK(sc.steps == sc.cvode->totals.steps);
  CHECK(sc.cvode->normal_branch == "events");  // auto, below 1 000 grains: every branch switch an event
  CHECK(sc.cvode->events.unloadings + sc.cvode->events.reloadings > 0);
  CHECK(sc.simulated_time == Approx(se.simulated_time).epsilon(1e-12));
  CHECK(10 * sc.steps < se.steps);
  CHECK(10 * sc.rhs_evaluations < se.rhs_evaluations);
}

TEST_CASE("liquid mode: wetting from the boundary keeps the water balance", "[scene][run][water]") {
  const std::string dir = temp_dir();
  const Outcome o = run(scene + " --set water.mode=liquid --set path.segment=\"ramp 20us s=10kPa\""
                                " --set path.segment=\"hold 60us min=60us\" --out " + dir);
  REQUIRE(o.exit_code == 0);
  std::vector<std::string> header;
  const auto table = rows(read(dir + "/timeseries.csv"), header);
  const std::size_t error = column(header, "water_balance_error"), inflow = column(header, "boundary_inflow"),
                    suction = column(header, "mean_suction"), water = column(header, "water_volume");
  // Target of the issue: 1e-12 per step, 1e-9 over a run (events included); measured ~1e-14.
  for (const auto& row : table) CHECK(std::fabs(row[error]) < 1e-12);
  // Water comes in through the boundary films and the mean suction falls towards 10 kPa.
  CHECK(table.back()[inflow] > 0.0);
  CHECK(table.back()[water] > table.front()[water]);
  CHECK(table.back()[suction] < 0.2 * table.front()[suction]);
  CHECK(table.back()[suction] > 10e3);
}

TEST_CASE("liquid water: the explicit scheme and CVODE agree on a boundary wetting", "[scene][run][cvode][water]") {
  // The 40-grain sample wetted from its boundary, 90 -> 10 kPa in 20 us and held 200 us (the
  // scene bench/wetting_40.ini, where CVODE is ~100x faster over 10 ms: docs/benchmarks.md).
  const BothRuns both = run_both(scene + " --set water.mode=liquid --set path.segment=\"ramp 20us s=10kPa\""
                                         " --set path.segment=\"hold 200us min=200us\" --set output.interval=5us");
  const auto& ta = both.explicit_rows;
  const auto& tb = both.cvode_rows;
  REQUIRE(ta.size() == tb.size());
  const std::size_t porosity = column(both.header, "porosity"), suction = column(both.header, "mean_suction"),
                    inflow = column(both.header, "boundary_inflow"), balance = column(both.header, "water_balance_error");
  // Porosity: the two agree to 6e-10 (measured); 1e-8 is the loading test's explicit spread
  // (dt against dt/2, 3e-9) with margin, and far below the 2e-5 the wetting changes it by.
  CHECK(std::fabs(tb.back()[porosity] - ta.back()[porosity]) < 1e-8);
  // Water: the explicit flow scheme's pairwise splitting at its 5e-7 s step errs in the mean
  // suction and the inflow at 200 us: 2.1e-3 on this sample (10713.1 Pa against CVODE's 10690.8;
  // at a quarter of the flow step the explicit scheme gives 10693.8, 2.9e-4 off: it is the
  // splitting, shrinking with the step); 5e-3.
  CHECK(tb.back()[suction] == Approx(ta.back()[suction]).epsilon(5e-3));
  CHECK(tb.back()[inflow] == Approx(ta.back()[inflow]).epsilon(5e-3));
  CHECK(tb.back()[suction] < 0.2 * tb.front()[suction]);  // the wetting did happen
  // CVODE keeps the balance to rounding on every row (BDF keeps the linear invariant).
  for (const auto& row : tb) CHECK(std::fabs(row[balance]) < 1e-12);
}

TEST_CASE("full mode: both integrators wet the 40 grains alike and keep the water and air balances",
          "[scene][run][water][full][cvode]") {
  // The boundary suction falls 90 -> 10 kPa in 20 us and is held 60 us, with the pores' vapour
  // and dry air and the menisci's dissolved air as states (CVODE) or explicit exchanges.
  const BothRuns both = run_both(scene + " --set water.mode=full --set path.segment=\"ramp 20us s=10kPa\""
                                         " --set path.segment=\"hold 60us min=60us\"");
  const std::vector<std::string>& ha = both.header;
  const auto& ta = both.explicit_rows;
  const auto& tb = both.cvode_rows;
  const std::string& b = both.cvode_dir;
  const std::size_t error = column(ha, "water_balance_error"), air_error = column(ha, "air_balance_error"),
                    vapour = column(ha, "pore_water"), air = column(ha, "air_mass"),
                    suction = column(ha, "mean_suction"), porosity = column(ha, "porosity");
  // Targets of the issue: 1e-12 per row (measured: explicit ~1e-14, CVODE ~6e-14 for water after
  // 70 pore refreshes; ~1e-15 for air).
  for (const auto* table : {&ta, &tb}) {
    for (const auto& row : *table) {
      CHECK(std::fabs(row[error]) < 1e-12);
      CHECK(std::fabs(row[air_error]) < 1e-12);
    }
  }
  // The closed pores hold vapour (counted as water) and air; the films still carry the wetting.
  CHECK(ta.front()[vapour] > 0.0);
  CHECK(ta.front()[air] > 0.0);
  CHECK(ta.back()[suction] < 0.2 * ta.front()[suction]);
  // The two integrators differ by the explicit flow scheme's splitting error (its 5e-7 s step):
  // at 80 us, 3.1e-3 in the mean suction, the same as in liquid mode (12666.8 against CVODE's
  // 12627.0 Pa; at a quarter of the flow step the explicit scheme gives 12635.8), 2.6e-3 in the
  // air (which follows the menisci's water) and 1.1e-3 in the pore vapour: 1e-2, 1e-2, 5e-3.
  // Porosity: the capillary forces follow the menisci's water, so the splitting error reaches
  // the grains: 1.2e-8 on this sample (4e-9 on the session-3 one); 3e-8.
  CHECK(tb.back()[suction] == Approx(ta.back()[suction]).epsilon(1e-2));
  CHECK(tb.back()[air] == Approx(ta.back()[air]).epsilon(1e-2));
  CHECK(tb.back()[vapour] == Approx(ta.back()[vapour]).epsilon(5e-3));
  CHECK(std::fabs(tb.back()[porosity] - ta.back()[porosity]) < 3e-8);
  // stats.json reports the state of the last row: the air and water there, and their balances.
  // The wetting moves more water than cvode.pore_refresh_water_fraction between the menisci and
  // the pores, so CVODE refreshed the pore geometry (measured: about 70 times).
  const wetgrain::run::RunStats stats = wetgrain::run::RunStats::from_json(read(b + "/stats.json"));
  REQUIRE(stats.cvode.has_value());
  REQUIRE(stats.air.has_value());
  REQUIRE(stats.water.has_value());
  CHECK(stats.cvode->pore_geometry_refreshes > 0);
  CHECK(stats.air->initial > 0.0);
  CHECK(stats.air->final_amount == Approx(tb.back()[air]).epsilon(1e-9));  // stats.json has 10 digits
  CHECK(std::fabs(stats.air->balance_error) < 1e-12);
  CHECK(std::fabs(stats.water->balance_error) < 1e-12);
}

TEST_CASE("full mode on 592 grains: CVODE keeps the water and air balances to rounding", "[scene][run][full][cvode]") {
  // The 4 us window of test 6.2's loading (bench/collapse_window.ini) in full mode: 306 closed
  // pores with gas states beside the grains, the menisci's water and air. Without refinement of
  // the Newton solves (cvode.refine_solves = false) the solves' rounding, amplified by the
  // matrix's conditioning, broke the invariants: 5.3e-14 for the water and 4.6e-12 for the air
  // (measured); with it (auto in this mode): 1.9e-15 and 5.6e-15.
  const std::string dir = temp_dir();
  const std::string window = std::string(WETGRAIN_SOURCE_DIR) + "/bench/collapse_window.ini";
  REQUIRE(run(window + " --set water.mode=full --out " + dir).exit_code == 0);
  std::vector<std::string> header;
  const auto table = rows(read(dir + "/timeseries.csv"), header);
  const std::size_t water = column(header, "water_balance_error"), air = column(header, "air_balance_error");
  REQUIRE(table.size() >= 5);
  for (const auto& row : table) {
    CHECK(std::fabs(row[water]) < 1e-13);
    CHECK(std::fabs(row[air]) < 1e-13);
  }
}

TEST_CASE("liquid water: both integrators flood the same pores on wetting to s = 0", "[scene][run][cvode][water]") {
  // The 40-grain sample wetted 90 -> 10 -> 1 kPa, then s = 0 at the boundary: pores flood as
  // their menisci reach s_sat, and the menisci between flooded pores are submerged (docs/theory/water_laws.md §10; docs/theory/capillary_bridge.md, "Saturation"). CVODE finds the crossings by a root on each meniscus's suction.
  const BothRuns both =
      run_both(scene + " --set water.mode=liquid --set path.segment=\"ramp 20us s=10kPa\""
                       " --set path.segment=\"hold 40us min=40us\" --set path.segment=\"ramp 20us s=1kPa\""
                       " --set path.segment=\"step s=0\" --set path.segment=\"hold 40us min=40us\""
                       " --set output.interval=5us");
  auto count = [](const std::string& stats, const std::string& key) {
    const std::size_t at = stats.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return std::stol(stats.substr(at + key.size() + 4));
  };
  const std::string sa = read(both.explicit_dir + "/stats.json"), sb = read(both.cvode_dir + "/stats.json");
  // Measured: 5 pores flooded and 20 menisci submerged by both.
  CHECK(count(sa, "floods") > 0);
  CHECK(count(sb, "floods") == count(sa, "floods"));
  CHECK(count(sb, "submerged_menisci") == count(sa, "submerged_menisci"));
  const auto& ta = both.explicit_rows;
  const auto& tb = both.cvode_rows;
  const std::size_t porosity = column(both.header, "porosity"), balance = column(both.header, "water_balance_error");
  // The grains move once the submerged menisci stop pulling, sliding contacts included, so the two
  // integrators' stick/slip sequences part: measured 2.0e-6 apart, against a change of 2.5e-5
  // over the run; 5e-6.
  CHECK(std::fabs(tb.back()[porosity] - ta.back()[porosity]) < 5e-6);
  for (const auto& row : tb) CHECK(std::fabs(row[balance]) < 1e-12);
}

TEST_CASE("CVODE applies the saturation rule at path breakpoints, as the explicit scheme does at every step",
          "[scene][run][cvode]") {
  // Wetting to s_sat, a step to 0 (flooded: no menisci), then a step back to s_sat and drying to
  // 90 kPa (a meniscus at every touching pair again). Both integrators must have no menisci at s = 0
  // and a meniscus at every solid contact once dry.
  const std::string path = " --set path.segment=\"ramp 10us s=1kPa\" --set path.segment=\"step s=0\""
                           " --set path.segment=\"hold 10us\" --set path.segment=\"step s=1kPa\""
                           " --set path.segment=\"ramp 10us s=90kPa\"";
  for (const std::string integrator : {"explicit", "cvode"}) {
    INFO(integrator);
    const std::string dir = temp_dir();
    REQUIRE(run(scene + path + " --set integrator=" + integrator + " --out " + dir).exit_code == 0);
    std::vector<std::string> header;
    const auto table = rows(read(dir + "/timeseries.csv"), header);
    const std::size_t s = column(header, "s"), menisci = column(header, "menisci"),
                      contacts = column(header, "solid_contacts");
    const std::size_t mean_suction = column(header, "mean_suction");
    int flooded_rows = 0, ramp_rows = 0;
    for (const auto& row : table) {
      if (row[s] == 0.0) {
        ++flooded_rows;
        CHECK(row[menisci] == 0.0);
      } else if (row[s] > 1e3 && row[s] < 90e3) {
        // Inside a suction ramp every meniscus is at the path's suction (water.mode = uniform),
        // in both integrators; 1e-9: the rows round-trip, the suction is copied, not solved.
        ++ramp_rows;
        CHECK(row[mean_suction] == Approx(row[s]).epsilon(1e-9));
      }
    }
    CHECK(ramp_rows >= 15);  // two 10 us ramps, a row every microsecond
    CHECK(flooded_rows >= 10);  // the 10 us hold at s = 0, a row every microsecond
    CHECK(table.front()[menisci] > 0.0);
    // The explicit scheme records the controls at its last step's start: 45 Pa behind on this ramp.
    CHECK(table.back()[s] == Approx(90e3).epsilon(1e-3));
    CHECK(table.back()[menisci] >= table.back()[contacts]);
  }
  // A ramp across s_sat is refused with CVODE (its menisci would be wrong inside the ramp).
  const Outcome o = run(scene + " --set integrator=cvode --set path.segment=\"ramp 10us s=0\" --out " + temp_dir());
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("path segment 1 'ramp 10us s=0'") != std::string::npos);
  CHECK(o.err.find("saturation_suction") != std::string::npos);
}

TEST_CASE("the meniscus table gives each capillary force's orientation, size and the total normal force",
          "[scene][run]") {
  const std::string dir = temp_dir();
  REQUIRE(run(scene + " --out " + dir).exit_code == 0);
  // Grain positions of the last snapshot are those of final.sample (the run ends with a snapshot).
  const std::vector<std::pair<double, double>> position = positions(read(dir + "/final.sample"));
  REQUIRE(position.size() == 40);
  std::string last;
  for (int k = 0; k < 100; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/menisci_%03d.csv", k);
    if (exists(dir + name)) last = dir + name;
  }
  REQUIRE_FALSE(last.empty());
  std::vector<std::string> header;
  const auto table = rows(read(last), header);
  REQUIRE(table.size() > 10);
  const std::size_t i = column(header, "i"), j = column(header, "j"), orientation = column(header, "orientation"),
                    force = column(header, "capillary_force"), total = column(header, "total_normal"),
                    gap = column(header, "gap");
  int negative_touching = 0, touching = 0;
  for (const auto& row : table) {
    const auto a = position[static_cast<std::size_t>(row[i])], b = position[static_cast<std::size_t>(row[j])];
    double expected = std::atan2(b.second - a.second, b.first - a.first);
    if (expected < 0.0) expected += M_PI;
    CHECK(row[orientation] >= 0.0);
    CHECK(row[orientation] < M_PI);
    // The same line through the two centres; 1e-9 rad: the positions round-trip in the files,
    // and an angle within 1e-9 of 0 or pi may wrap to the other end.
    CHECK(std::min(std::fabs(row[orientation] - expected), M_PI - std::fabs(row[orientation] - expected)) < 1e-9);
    // At s = 90 kPa a bridge between 15-25 um grains pulls with about 2 pi gamma r: 5-12 uN.
    CHECK(row[force] > 1e-6);
    CHECK(row[force] < 2e-5);
    if (row[gap] < 0.0) {
      ++touching;
      if (row[total] < 0.0) ++negative_touching;
    } else {
      CHECK(row[total] == Approx(-row[force]));  // apart: the pull alone
    }
  }
  // The negative share among solid contacts of the timeseries' last row (src/model/measures.cpp):
  // every touching pair at s = 90 kPa has a meniscus, so the table counts the same contacts.
  std::vector<std::string> th;
  const auto series = rows(read(dir + "/timeseries.csv"), th);
  CHECK(touching == Approx(series.back()[column(th, "solid_contacts")]));
  CHECK(negative_touching == Approx(series.back()[column(th, "negative_normal_fraction")] * touching).margin(1e-9));
}

TEST_CASE("friction stepped to zero at a breakpoint: both integrators collapse alike", "[scene][run][cvode]") {
  // mu 0.5 -> 0 at 10 us: every contact slides, and the sample compacts by 2.4e-4 in porosity in
  // 40 us (this dense 40-grain packing; a hold without the step moves it by less than 1e-8).
  // CVODE must switch its sticking contacts at the breakpoint (their stick -> slip root is already
  // at or below zero there, so it never crosses): before that fix it kept the sample as it was.
  const BothRuns both = run_both(scene + " --set path.segment=\"hold 10us min=10us\" --set path.segment=\"step mu=0\""
                                         " --set path.segment=\"hold 40us min=40us\"");
  const auto& ta = both.explicit_rows;
  const auto& tb = both.cvode_rows;
  const std::size_t n = column(both.header, "porosity");
  CHECK(ta.front()[n] - ta.back()[n] > 1e-4);  // the collapse (measured 2.4e-4)
  // Measured 1.3e-10 to 1.3e-7 apart (with the output times as stop times or not: the collapse is
  // a dynamic slide, sensitive to CVODE's step sequence); 1e-6, under 0.5 % of the collapse.
  CHECK(std::fabs(tb.back()[n] - ta.back()[n]) < 1e-6);
}

TEST_CASE("a hold ends at equilibrium only when the porosity has stopped creeping", "[scene][run]") {
  // One hold of at most 60 us after a loading ramp, with the kinetic-energy and force tests made
  // lax so that the creep test alone decides. With a rate no change can meet (1e-12 per s: below
  // 5e-18 over the 5 us window) the hold runs to its end. Then, from that run's own series, the
  // porosity change over each window c(t) = |n(t) - n(t - 5 us)| gives a rate (their median over
  // the window): rerun with it, the hold must end at the first output row (after the hold's
  // minimum and one window; the hold's first row is at 11 us) where c(t) < rate x window.
  const std::string path = " --set \"path.segment=ramp 10us p=6kPa\" --set \"path.segment=hold 60us min=5us\"";
  const std::string common = scene + path + " --set equilibrium.kinetic_energy=1 --set equilibrium.unbalanced_force=0.99"
                             " --set equilibrium.creep_window=5us";
  const std::string strict = temp_dir();
  REQUIRE(run(common + " --set equilibrium.porosity_rate=1e-12 --out " + strict).exit_code == 0);
  std::vector<std::string> header;
  const auto series = rows(read(strict + "/timeseries.csv"), header);
  const std::size_t t = column(header, "t"), n = column(header, "porosity");
  CHECK(series.back()[t] == Approx(70e-6).epsilon(1e-9));
  const double window = 5e-6;
  std::vector<std::pair<double, double>> creep;  // (t, c(t)) for rows where the test applies
  for (std::size_t k = 0; k < series.size(); ++k) {
    if (series[k][t] < 16e-6 - 1e-12 || series[k][t] > 70e-6 - 0.5e-6) continue;
    for (std::size_t b = 0; b < k; ++b) {
      if (std::fabs(series[b][t] - (series[k][t] - window)) < 1e-12) {
        creep.emplace_back(series[k][t], std::fabs(series[k][n] - series[b][n]));
      }
    }
  }
  REQUIRE(creep.size() > 20);
  std::vector<double> changes;
  for (const auto& c : creep) changes.push_back(c.second);
  std::nth_element(changes.begin(), changes.begin() + static_cast<long>(changes.size() / 2), changes.end());
  const double rate = changes[changes.size() / 2] / window;
  REQUIRE(rate > 0.0);
  double expected_end = 70e-6;
  for (const auto& c : creep) {
    if (c.second < rate * window) {
      expected_end = c.first;
      break;
    }
  }
  INFO("rate " << rate << " per s; expected end " << expected_end << " s");
  REQUIRE(expected_end < 69e-6);
  const std::string lax = temp_dir();
  char rate_text[64];
  std::snprintf(rate_text, sizeof rate_text, "%.17g", rate);
  REQUIRE(run(common + " --set equilibrium.porosity_rate=" + rate_text + " --out " + lax).exit_code == 0);
  const auto lax_rows = rows(read(lax + "/timeseries.csv"), header);
  CHECK(lax_rows.back()[t] == Approx(expected_end).epsilon(1e-9));
}

TEST_CASE("output directories: refused when empty or holding a run, --overwrite removes only run files, run.json",
          "[scene][run][outdir]") {
  const std::string dir = temp_dir();
  const std::string quick = scene + " --set path.segment=\"ramp 2us p=3kPa\"";
  Outcome o = run(quick + " --out ''");
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("--out ''") != std::string::npos);
  std::ofstream(dir + "/file") << "x";
  o = run(quick + " --out " + dir + "/file");
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("not a directory") != std::string::npos);

  const std::string out = dir + "/o";
  REQUIRE(run(quick + " --out " + out).exit_code == 0);
  const std::string status = read(out + "/run.json");
  CHECK(status.find("\"status\": \"complete\"") != std::string::npos);
  CHECK(status.find("\"exit_code\": 0") != std::string::npos);
  // A rerun into it is refused, and leaves the earlier run as it was.
  const std::string before = read(out + "/timeseries.csv");
  o = run(quick + " --out " + out);
  CHECK(o.exit_code == 2);
  CHECK(o.err.find("holds an earlier run") != std::string::npos);
  CHECK(o.err.find("--overwrite") != std::string::npos);
  CHECK(read(out + "/timeseries.csv") == before);
  // --overwrite removes every file of the earlier run and nothing else: a shorter rerun (fewer
  // snapshots) leaves none of the earlier run's numbered files behind.
  std::ofstream(out + "/notes.txt") << "mine";
  std::ofstream(out + "/forces_009.svg") << "an earlier run's picture";
  REQUIRE(exists(out + "/forces_001.svg"));
  REQUIRE(run(scene + " --set path.segment=\"hold 1us\" --out " + out + " --overwrite").exit_code == 0);
  CHECK(read(out + "/notes.txt") == "mine");
  CHECK_FALSE(exists(out + "/forces_009.svg"));
  CHECK_FALSE(exists(out + "/forces_002.svg"));  // one segment: snapshots 000 and 001 only
  CHECK(exists(out + "/forces_001.svg"));
  CHECK(read(out + "/timeseries.csv") != before);
}

TEST_CASE("run.json says failed, with the reason, when a run diverges", "[scene][run][outdir]") {
  const std::string dir = temp_dir();
  const Outcome o = run(scene + " --set explicit.time_step=3e-7s --set explicit.allow_unstable=true --out " + dir);
  REQUIRE(o.exit_code == 1);
  const std::string status = read(dir + "/run.json");
  CHECK(status.find("\"status\": \"failed\"") != std::string::npos);
  CHECK(status.find("diverged") != std::string::npos);
  CHECK(status.find("\"exit_code\": 1") != std::string::npos);
}

TEST_CASE("a blow-up the jump test misses is caught by the energy audit: exit 1, no result", "[scene][run][outdir]") {
  // 26 ns is 17 times the critical step: the grains never jump 5 % of a radius in one step, but
  // the kinetic energy climbs past twice what the run could have supplied by step 77 (the issue
  // "Results you can trust"). (With the Coulomb limit on the whole tangential force the dashpot's
  // instability is capped at mu N: 20 ns, which this test used before, now runs to the end, its
  // kinetic energy peaking at 19 times the 10 ns run's.)
  const std::string dir = temp_dir();
  const Outcome o = run(scene + " --set explicit.time_step=26ns --set explicit.allow_unstable=true --out " + dir);
  CHECK(o.exit_code == 1);
  CHECK(o.err.find("run diverged at t = ") != std::string::npos);
  CHECK(o.err.find("kinetic energy") != std::string::npos);
  CHECK(o.err.find("grain ") != std::string::npos);
  CHECK_FALSE(exists(dir + "/timeseries.csv"));
  CHECK_FALSE(exists(dir + "/stats.json"));
  CHECK(read(dir + "/run.json").find("\"status\": \"failed\"") != std::string::npos);
}

TEST_CASE("from 1 000 grains CVODE leaves the normal law's kink to error control, and still agrees with the explicit "
          "scheme", "[scene][run][cvode]") {
  // cvode.normal_branch = auto: events below 1 000 grains, the branch read from the state from
  // 1 000 on, where one event and restart per contact switch costs N^2.5 per simulated second.
  using wetgrain::MechanicsSystem;
  // (IDA keeps events: its Newton iteration on the algebraic force balance fails at the kink.)
  CHECK_FALSE(MechanicsSystem::normal_branch_by_state("auto", 999, false));
  CHECK(MechanicsSystem::normal_branch_by_state("auto", 1000, false));
  CHECK_FALSE(MechanicsSystem::normal_branch_by_state("auto", 100000, true));
  CHECK_FALSE(MechanicsSystem::normal_branch_by_state("events", 100000, false));
  CHECK(MechanicsSystem::normal_branch_by_state("error_control", 2, true));
  CHECK_THROWS_AS(MechanicsSystem::normal_branch_by_state("both", 10, false), std::invalid_argument);
  // A relaxed lattice of 1 000 stiff grains loaded by 2.5 % in 0.5 us (the cost-scaling path of
  // `wetgrain bench scaling`, shortened): every contact reloads, and in event mode CVODE finds
  // 176 branch switches and restarts at each (337 factorisations, 15 times the CPU: measured).
  const std::string dir = temp_dir();
  const std::string err = dir + "/make-sample.err";
  REQUIRE(std::system((std::string(WETGRAIN_BINARY) + " bench make-sample --grains 1000 --out " + dir +
                       "/lattice.sample >/dev/null 2>" + err).c_str()) == 0);
  {
    std::ofstream ini(dir + "/lattice.ini");
    ini << "title = 1 000 grains\nsample = lattice.sample\nmaterial = stiff\n[water]\nmode = uniform\n[path]\n"
           "initial_p = 2kPa\ninitial_suction = 90kPa\nsegment = ramp 0.5us p=2.05kPa\n[output]\ninterval = 0.1us\n"
           "snapshot_interval = 0\n";
  }
  const BothRuns both = run_both(dir + "/lattice.ini");
  const wetgrain::run::RunStats sc = wetgrain::run::RunStats::from_json(read(both.cvode_dir + "/stats.json"));
  REQUIRE(sc.cvode.has_value());
  CHECK(sc.cvode->normal_branch == "error_control");
  CHECK(sc.cvode->events.unloadings + sc.cvode->events.reloadings == 0);
  CHECK(sc.cvode->totals.reinitialisations == 0);
  // Measured: the final positions 1.6e-12 m from the explicit scheme's at its 2.5 ns step (event
  // mode: 1.0e-12 m) while the grains move by up to 2.4e-11 m, the porosity 2.3e-9 apart (event
  // mode the same). Bounds: 5e-12 m, three times the measured and a fifth of the motion, and
  // 1e-7 of the porosity, four times the measured.
  const auto pa = positions(read(both.explicit_dir + "/final.sample"));
  const auto pb = positions(read(both.cvode_dir + "/final.sample"));
  REQUIRE(pa.size() == 1000);
  REQUIRE(pb.size() == 1000);
  CHECK(largest_shift(pa, pb) < 5e-12);
  const std::size_t n = column(both.header, "porosity");
  CHECK(both.cvode_rows.back()[n] == Approx(both.explicit_rows.back()[n]).epsilon(1e-7));
  // and the loading moved the grains by far more than that bound: the test can tell.
  const auto p0 = positions(read(dir + "/lattice.sample"));
  REQUIRE(p0.size() == 1000);
  CHECK(largest_shift(pa, p0) > 4 * 5e-12);

  // cvode.linear_solver = auto: KLU up to 1 000 grains, UMFPACK above (the faster from about 1 500:
  // benchmarks.md, "Session 16"). UMFPACK on the same run solves the same Newton systems with
  // another pivot order: the same steps, positions apart by rounding only. Measured: 4.8e-26 m (a
  // grain near the origin; the others agree to the last bit); bound 1e-15 m, far below the
  // integrator's own 5e-12 m from the explicit run, so any difference of substance fails.
  CHECK(sc.cvode->linear_solver == "klu");
  CHECK_FALSE(wetgrain::run::CvodeStepper::umfpack_by_choice("auto", 1000));
  CHECK(wetgrain::run::CvodeStepper::umfpack_by_choice("auto", 1001));
  CHECK(wetgrain::run::CvodeStepper::umfpack_by_choice("umfpack", 2));
  CHECK_FALSE(wetgrain::run::CvodeStepper::umfpack_by_choice("klu", 100000));
  CHECK_THROWS_AS(wetgrain::run::CvodeStepper::umfpack_by_choice("lu", 10), std::invalid_argument);
  const std::string umfpack_dir = temp_dir();
  REQUIRE(run(dir + "/lattice.ini --set integrator=cvode --set cvode.linear_solver=umfpack --out " + umfpack_dir)
              .exit_code == 0);
  const wetgrain::run::RunStats su = wetgrain::run::RunStats::from_json(read(umfpack_dir + "/stats.json"));
  REQUIRE(su.cvode.has_value());
  CHECK(su.cvode->linear_solver == "umfpack");
  CHECK(su.cvode->totals.steps == sc.cvode->totals.steps);
  const auto pu = positions(read(umfpack_dir + "/final.sample"));
  REQUIRE(pu.size() == 1000);
  INFO("UMFPACK against KLU: " << largest_shift(pu, pb) << " m");
  CHECK(largest_shift(pu, pb) < 1e-15);
}
