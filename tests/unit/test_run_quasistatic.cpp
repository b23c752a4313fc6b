// integrator = quasistatic through the run library (run/stepper.hpp, QuasiStaticStepper): the
// 40-grain loading against CVODE, a hand-over to the dynamics at a limit point and the return, liquid
// water staggered with the mechanics (CVODE's water or the paper's flow scheme), and the full mode.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "temp_dir.hpp"
#include "wetgrain/model/sample.hpp"
#include "wetgrain/model/contacts.hpp"
#include "wetgrain/run/run_scene.hpp"

using namespace wetgrain;
using namespace wetgrain::run;

namespace {

std::string temp_dir() { return wetgrain::testing::temp_dir("qsrun"); }

RunResult run_small(const std::vector<std::string>& overrides) {
  RunRequest r;
  r.scene_path = std::string(WETGRAIN_SOURCE_DIR) + "/tests/data/small_loading.ini";
  r.overrides = overrides;
  r.out_dir = temp_dir();
  r.overwrite = true;
  r.quiet = true;
  r.program = "wetgrain test";
  return run_scene(r);
}

std::vector<Vec2> final_positions(const RunResult& r) {
  return read_sample(r.out_dir + "/final.sample", ContactParameters::stiff().density).particles.position;
}

// The time series' rows as numbers, and the index of a column.
struct Rows {
  std::vector<std::string> header;
  std::vector<std::vector<double>> values;
  std::size_t column(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    FAIL("no column " << name);
    return 0;
  }
};

Rows timeseries(const RunResult& r) {
  std::ifstream in(r.out_dir + "/timeseries.csv");
  Rows rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream fields(line);
    std::string field;
    std::vector<std::string> text;
    while (std::getline(fields, field, ',')) text.push_back(field);
    if (rows.header.empty()) {
      rows.header = text;
      continue;
    }
    std::vector<double> v;
    for (const std::string& t : text) v.push_back(std::stod(t));
    rows.values.push_back(v);
  }
  return rows;
}

// bench/wetting_40.ini shortened (the boundary suction ramped 90 -> 10 kPa in 20 us, then held
// 100 us) three ways: quasi-static with CVODE's water, quasi-static with the flow scheme, CVODE.
struct Wettings {
  RunResult qs, flow, cv;
};

Wettings three_wettings(const std::vector<std::string>& extra) {
  RunRequest r;
  r.scene_path = std::string(WETGRAIN_SOURCE_DIR) + "/bench/wetting_40.ini";
  r.overrides = extra;
  r.overrides.insert(r.overrides.end(), {"path.segment=ramp 20us s=10kPa", "path.segment=hold 100us min=100us"});
  r.overwrite = true;
  r.quiet = true;
  r.program = "wetgrain test";
  RunRequest q = r, f = r, c = r;
  q.overrides.push_back("integrator=quasistatic");
  q.out_dir = temp_dir();
  f.overrides.insert(f.overrides.end(), {"integrator=quasistatic", "quasistatic.water=flow_step"});
  f.out_dir = temp_dir();
  c.overrides.push_back("integrator=cvode");
  c.out_dir = temp_dir();
  return {run_scene(q), run_scene(f), run_scene(c)};
}

}  // namespace

TEST_CASE("quasistatic: the 40-grain loading and unloading lands on CVODE's final state", "[quasistatic][run]") {
  const RunResult qs = run_small({"integrator=quasistatic"});
  const RunResult cv = run_small({"integrator=cvode"});
  REQUIRE(qs.status == RunResult::Status::complete);
  REQUIRE(cv.status == RunResult::Status::complete);
  REQUIRE(qs.stats.quasistatic.has_value());
  const QuasiStaticRunStats& q = *qs.stats.quasistatic;
  CHECK(q.episodes == 0);  // the dense sample never loses equilibrium on this path
  CHECK(q.solver.increments > 10);
  CHECK(q.solver.newton_iterations >= q.solver.increments);
  CHECK(qs.stats.steps == q.solver.increments);
  // On this free sample the dynamics keep a steady rigid rotation through the holds (the contact
  // law's net moment sum delta T against the global damping; CVODE's unbalanced force ratio stays
  // 1.2e-3 > 1e-3 with the porosity constant to 1e-12), which the quasi-static balance removes.
  // Measured: porosity 1.6e-8 apart (CVODE and the explicit scheme 2.5e-9), positions 8.9e-12 m
  // (CVODE and the explicit scheme 7.9e-13 m), against a porosity change of 1.6e-5 on the
  // loading and a typical overlap of 3e-10 m. Bounds: 1e-7 (0.6 % of the loading's change) and
  // 3e-11 m (a tenth of an overlap).
  CHECK(qs.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-7));
  const std::vector<Vec2> a = final_positions(qs), b = final_positions(cv);
  REQUIRE(a.size() == b.size());
  double largest = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) largest = std::max(largest, norm(a[k] - b[k]));
  CHECK(largest < 3e-11);
  // The overdamped increments move at du / h: inside the ramps their kinetic energy is the
  // explicit scheme's, within 9 % over the first 3 us of a ramp (the dynamics' inertial start-up)
  // and 1e-4 after it (measured 2.99055e-17 against 2.99058e-17 J: the loading's own motion).
  // After a ramp they relax by the global damping alone, without the contact dashpots,
  // so more slowly at first (up to 18 times the explicit energy 0.5 us after the ramp, measured),
  // and at the end of the holds they are at 1e-38 J where the explicit scheme keeps 1e-26 J (the
  // steady rotation). Bounds: 10 % inside the ramps, below the explicit energy at the end.
  // (On the first ramp and a 20 us hold only: the explicit scheme's whole path would be 56 000 steps.)
  const std::vector<std::string> first_ramp{"path.segment=ramp 10us p=6kPa", "path.segment=hold 20us min=20us"};
  std::vector<std::string> qs_short = first_ramp, ex_short = first_ramp;
  qs_short.push_back("integrator=quasistatic");
  ex_short.push_back("integrator=explicit");
  const RunResult ex = run_small(ex_short), qs1 = run_small(qs_short);
  const Rows rq = timeseries(qs1), re = timeseries(ex);
  REQUIRE(rq.values.size() == re.values.size());
  const std::size_t ke = rq.column("kinetic_energy"), p = rq.column("p");
  long ramp_rows = 0;
  for (std::size_t k = 1; k + 1 < rq.values.size(); ++k) {
    const bool inside_ramp = rq.values[k - 1][p] != rq.values[k][p] && rq.values[k][p] != rq.values[k + 1][p];
    if (!inside_ramp) continue;
    ++ramp_rows;
    CHECK(rq.values[k][ke] == Approx(re.values[k][ke]).epsilon(0.1));
  }
  CHECK(ramp_rows >= 8);
  CHECK(rq.values.back()[ke] < re.values.back()[ke]);
  // Exact equilibria (drag = false) are at rest at every row, and their holds end at once.
  const RunResult exact = run_small({"integrator=quasistatic", "quasistatic.drag=false"});
  const Rows rx = timeseries(exact);
  for (const auto& row : rx.values) CHECK(row[rx.column("kinetic_energy")] == 0.0);
  CHECK(exact.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-7));
  CHECK(exact.stats.simulated_time < 0.5 * cv.stats.simulated_time);
}

TEST_CASE("quasistatic: equilibrium lost at a limit point goes to CVODE, and comes back at rest", "[quasistatic][run]") {
  // The dry 40-grain sample (rolling free, no menisci) under a deviatoric ramp to 10 degrees with
  // exact equilibria (drag = false): equilibrium is lost near 9.6 degrees (as QuasiStaticSolver's
  // own test finds); CVODE carries the failure until the scene's criterion holds (kinetic energy
  // below 1e-18 J and unbalanced force below 1 %), an exact equilibrium solve then succeeds, and
  // the rest of the path (the end of the hold and an unloading ramp) is quasi-static again.
  // (Measured in session 8, with the Coulomb limit on the whole tangential force: at 10.5 degrees
  // it returns and loses equilibrium again, two episodes; at 11 and 11.5 degrees the failure keeps
  // flowing through the hold to porosity 0.13998, every return refused: nothing to test there.)
  const RunResult r = run_small({"water.mode=dry", "integrator=quasistatic", "quasistatic.drag=false",
                                 "quasistatic.dynamics=cvode", "path.segment=ramp 100us phi=10deg",
                                 "path.segment=hold 3ms min=10us", "path.segment=ramp 50us phi=0deg",
                                 "equilibrium.kinetic_energy=1e-18", "equilibrium.unbalanced_force=1e-2",
                                 "quasistatic.return_check_interval=10us", "output.interval=10us"});
  REQUIRE(r.status == RunResult::Status::complete);
  REQUIRE(r.stats.quasistatic.has_value());
  const QuasiStaticRunStats& q = *r.stats.quasistatic;
  REQUIRE(q.episodes == 1);
  REQUIRE(q.log.size() == 1);
  const DynamicEpisode& e = q.log[0];
  CHECK(e.reason.find("smallest increment") != std::string::npos);
  const double phi_at_loss = 10.0 * e.start / 100e-6;  // the ramp is linear in phi
  CHECK(phi_at_loss > 2.0);
  CHECK(phi_at_loss < 12.0);
  // It came back before the end, after some dynamics.
  CHECK(e.end > e.start);
  CHECK(e.end < r.stats.simulated_time);
  CHECK(e.steps > 0);
  CHECK(q.dynamic_steps == e.steps);
  CHECK(q.dynamic_simulated_time == Approx(e.end - e.start).epsilon(1e-12));
  CHECK(q.return_attempts >= 1);
  CHECK(q.returns_refused == q.return_attempts - 1);
  REQUIRE(r.stats.cvode.has_value());  // the episode's CVODE statistics
  CHECK(r.stats.cvode->totals.steps == e.steps);
  CHECK(r.stats.steps == q.solver.increments + e.steps);
  // After the return every row is an equilibrium at rest: no kinetic energy, and the unbalanced
  // force far below the return criterion (the solve's tolerance is 1e-9 of the force scale).
  const Rows rows = timeseries(r);
  const std::size_t t = rows.column("t"), ke = rows.column("kinetic_energy"), ub = rows.column("unbalanced_force");
  long after = 0;
  for (const auto& row : rows.values) {
    if (row[t] <= e.end + 1e-12) continue;
    ++after;
    CHECK(row[ke] == 0.0);
    CHECK(row[ub] < 1e-6);
  }
  CHECK(after >= 5);  // the 50 us unloading ramp at least
  // The hold ended early, at the return (the stepper's own equilibrium).
  CHECK(r.stats.simulated_time < 100e-6 + 3e-3 + 50e-6 - 1e-6);
}

TEST_CASE("quasistatic: liquid water staggered with the mechanics conserves the water and follows CVODE",
          "[quasistatic][run]") {
  // bench/wetting_40.ini shortened: the boundary suction ramped 90 -> 10 kPa in 20 us, then held
  // 100 us, water in the menisci, films and pores (liquid mode). The quasi-static integrator moves
  // the water with the grains held over each increment -- by CVODE on the water's own equations
  // (quasistatic.water = cvode, the default) or by the paper's flow scheme over one 0.5 us flow
  // step (flow_step) -- then the mechanics go to equilibrium at the new volumes. Measured on the
  // whole 1 ms wetting: final porosity 0.1420693643 for all three runs here and the explicit
  // scheme; final water 5.353242199e-14 m3 with the flow scheme (the explicit scheme's too),
  // 5.353238718e-14 with CVODE's water, 5.353245362e-14 with CVODE's whole system.
  const Wettings w = three_wettings({});
  const RunResult &qs = w.qs, &flow = w.flow, &cv = w.cv;
  for (const RunResult* run : {&qs, &flow, &cv}) {
    REQUIRE(run->status == RunResult::Status::complete);
    REQUIRE(run->stats.water.has_value());
    // Water is conserved to rounding: menisci, films and pores against the boundary's inflow.
    CHECK(std::fabs(run->stats.water->balance_error) < 1e-12);
    // The boundary fed water in (the wetting happened).
    CHECK(run->stats.water->boundary_inflow > 1.0 * run->stats.water->initial);
  }
  // The water taken in: CVODE's water and CVODE's whole system integrate the same film flow
  // continuously (they differ by the grains' motion within an increment, held in one and free
  // in the other); the flow scheme splits it at its 0.5 us step. At 120 us, while the water still
  // moves fast, the flow scheme holds 4.2156081e-14 m3 (the explicit scheme's, to 8 digits),
  // CVODE's whole system 4.2346707e-14 (4.5e-3 more) and CVODE's water 4.2346520e-14 (4.4e-6 from
  // it: CVODE's rtol of 1e-6 accumulated, and the splitting).
  // Bounds: 1e-2 for the flow scheme, 1e-4 for CVODE's water (twenty times what it measured).
  CHECK(flow.stats.water->final_amount == Approx(cv.stats.water->final_amount).epsilon(1e-2));
  CHECK(qs.stats.water->final_amount == Approx(cv.stats.water->final_amount).epsilon(1e-4));
  // The mechanics barely move under a wetting at 2 kPa on this dense sample (porosity change
  // 2.3e-8 over the full wetting, measured; here quasi-static and CVODE 6e-9 apart): bound 1e-8.
  CHECK(qs.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-8));
  CHECK(flow.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-8));
  REQUIRE(qs.stats.quasistatic.has_value());
  REQUIRE(flow.stats.quasistatic.has_value());
  CHECK(flow.stats.quasistatic->solver.increments >= 240);  // at most one flow step (0.5 us) each
  CHECK(flow.stats.quasistatic->water_advances == 0);
  // CVODE's water: one advance per increment, and longer increments than the flow step.
  const QuasiStaticRunStats& staggered = *qs.stats.quasistatic;
  CHECK(staggered.water_advances > 0);
  CHECK(staggered.water_advances <= staggered.solver.increments);
  CHECK(staggered.solver.increments < flow.stats.quasistatic->solver.increments / 2);
  CHECK(staggered.water.totals.steps >= staggered.water_advances);
}

TEST_CASE("a hold with water as state waits for the water when equilibrium.suction_spread is set",
          "[quasistatic][run]") {
  // The 40-grain wetting (boundary 90 -> 10 kPa in 20 us) held up to 2 ms, ending at equilibrium
  // after 10 us. The grains are at rest long before the suction front has crossed the sample:
  // measured, the hold ends at 125 us with the menisci's suction spread 0.74 (mean 12.4 kPa)
  // without the water's criterion, and at 510 us with spread 0.0096 (mean 10.03 kPa) with it.
  auto run = [](const std::string& spread) {
    RunRequest r;
    r.scene_path = std::string(WETGRAIN_SOURCE_DIR) + "/bench/wetting_40.ini";
    r.overrides = {"integrator=quasistatic", "path.segment=ramp 20us s=10kPa", "path.segment=hold 2ms min=10us",
                   "equilibrium.kinetic_energy=1e-16", "equilibrium.suction_spread=" + spread};
    r.out_dir = temp_dir();
    r.overwrite = true;
    r.quiet = true;
    r.program = "wetgrain test";
    return run_scene(r);
  };
  const RunResult mechanical = run("0"), settled = run("0.01");
  REQUIRE(mechanical.status == RunResult::Status::complete);
  REQUIRE(settled.status == RunResult::Status::complete);
  const Rows a = timeseries(mechanical), b = timeseries(settled);
  const std::size_t spread = a.column("suction_spread"), t = a.column("t");
  // Both holds ended at equilibrium, well before their 2 ms.
  CHECK(mechanical.stats.simulated_time < 1e-3);
  CHECK(settled.stats.simulated_time < 1e-3);
  // Without the water's criterion the hold ends with the suction still spread ...
  CHECK(a.values.back()[spread] > 0.1);
  // ... with it, later, at the first row where every meniscus is within 1 % of the boundary's.
  CHECK(settled.stats.simulated_time > mechanical.stats.simulated_time);
  CHECK(b.values.back()[spread] < 0.01);
  for (std::size_t k = 0; k + 1 < b.values.size(); ++k) {
    if (b.values[k][t] >= mechanical.stats.simulated_time) CHECK(b.values[k][spread] >= 0.01);
  }
  // Water conserved through the longer hold.
  CHECK(std::fabs(settled.stats.water->balance_error) < 1e-12);
}

TEST_CASE("quasistatic: the full water mode (pore gases) conserves water and air and follows CVODE",
          "[quasistatic][run]") {
  // The same shortened wetting with the pores' vapour and air (water.mode = full). The pore
  // gases and the dissolved air do not act on the grains; they move with the water between
  // increments, by CVODE with the grains held (the default) or by the paper's explicit scheme
  // over one flow step. Measured here: final water 4.234949835e-14 m3 (CVODE's whole system
  // 4.234950517e-14: 1.6e-7 apart; the flow scheme 4.21589059e-14, 4.5e-3), final air
  // 1.820204465e-13 kg (CVODE 1.829807559e-13: 5.2e-3; the flow scheme 1.81532739e-13, 7.9e-3:
  // the pores' geometry is refreshed at different moments, every increment here and at roots in
  // CVODE). Bounds: water 1e-4 and 1e-2, air 2e-2 (the gas measured at 5e-3 and 8e-3).
  const Wettings w = three_wettings({"water.mode=full"});
  const RunResult &qs = w.qs, &flow = w.flow, &cv = w.cv;
  for (const RunResult* run : {&qs, &flow, &cv}) {
    REQUIRE(run->status == RunResult::Status::complete);
    REQUIRE(run->stats.water.has_value());
    REQUIRE(run->stats.air.has_value());
    CHECK(std::fabs(run->stats.water->balance_error) < 1e-12);
    CHECK(std::fabs(run->stats.air->balance_error) < 1e-12);
    CHECK(run->stats.water->boundary_inflow > 1.0 * run->stats.water->initial);
  }
  CHECK(qs.stats.water->final_amount == Approx(cv.stats.water->final_amount).epsilon(1e-4));
  CHECK(flow.stats.water->final_amount == Approx(cv.stats.water->final_amount).epsilon(1e-2));
  CHECK(qs.stats.air->final_amount == Approx(cv.stats.air->final_amount).epsilon(2e-2));
  CHECK(flow.stats.air->final_amount == Approx(cv.stats.air->final_amount).epsilon(2e-2));
  // The air left the sample (the water that came in displaced it), in all three.
  for (const RunResult* run : {&qs, &flow, &cv}) CHECK(run->stats.air->boundary_inflow < 0.0);
  CHECK(qs.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-8));
  REQUIRE(qs.stats.quasistatic.has_value());
  CHECK(qs.stats.quasistatic->water_advances > 0);
}
