// integrator = ida through the run library: the inertia-free DAE (force balance algebraic, water
// differential) against CVODE's whole system on the 40-grain loading and the 40-grain boundary
// wetting with water as state (liquid and full modes): the same equilibria, the water and the air
// conserved.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <string>
#include <vector>

#include "temp_dir.hpp"
#include "wetgrain/model/contacts.hpp"
#include "wetgrain/model/sample.hpp"
#include "wetgrain/run/run_scene.hpp"

using namespace wetgrain;
using namespace wetgrain::run;

namespace {

RunResult run_with(const std::string& scene, const std::vector<std::string>& overrides) {
  const std::string name = wetgrain::testing::temp_dir("idarun");
  RunRequest r;
  r.scene_path = std::string(WETGRAIN_SOURCE_DIR) + "/" + scene;
  r.overrides = overrides;
  r.out_dir = name;
  r.overwrite = true;
  r.quiet = true;
  r.program = "wetgrain test";
  return run_scene(r);
}

double largest_displacement_apart(const RunResult& a, const RunResult& b) {
  const double density = ContactParameters::stiff().density;
  const std::vector<Vec2> pa = read_sample(a.out_dir + "/final.sample", density).particles.position;
  const std::vector<Vec2> pb = read_sample(b.out_dir + "/final.sample", density).particles.position;
  REQUIRE(pa.size() == pb.size());
  double largest = 0.0;
  for (std::size_t k = 0; k < pa.size(); ++k) largest = std::max(largest, norm(pa[k] - pb[k]));
  return largest;
}

}  // namespace

TEST_CASE("ida: the 40-grain loading and unloading lands on CVODE's final state", "[ida][run]") {
  // tests/data/small_loading.ini: 2 -> 6 -> 2 kPa at s = 90 kPa, holds ended by the equilibrium
  // criterion. Without inertia the grains move at the pace of their dashpots; at the end of the
  // holds both are at rest on the same equilibrium. Measured: porosity 1.3e-8 apart (the
  // quasi-static integrator 1.6e-8, CVODE and the explicit scheme 2.5e-9), positions 3.3e-12 m,
  // against a porosity change of 1.6e-5 on the loading and a typical overlap of 3e-10 m. Bounds
  // as for the quasi-static integrator: 1e-7 and 3e-11 m.
  const RunResult ida = run_with("tests/data/small_loading.ini", {"integrator=ida"});
  const RunResult cv = run_with("tests/data/small_loading.ini", {"integrator=cvode"});
  REQUIRE(ida.status == RunResult::Status::complete);
  REQUIRE(cv.status == RunResult::Status::complete);
  CHECK(ida.stats.integrator == "ida");
  REQUIRE(ida.stats.cvode.has_value());
  CHECK(ida.stats.cvode->totals.steps == ida.stats.steps);
  // The normal law's branch switches happen as events (127 unloadings and 127 reloadings measured:
  // the loading's overlaps unload on the way back to 2 kPa).
  CHECK(ida.stats.cvode->events.unloadings > 0);
  CHECK(ida.stats.cvode->events.reloadings > 0);
  CHECK(ida.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-7));
  CHECK(largest_displacement_apart(ida, cv) < 3e-11);
}

TEST_CASE("ida: water (and air) as differential state are conserved and follow CVODE", "[ida][run]") {
  // bench/wetting_40.ini shortened (boundary suction 90 -> 10 kPa in 20 us, held 100 us): the
  // water enters through the boundary films while the grains are in force balance at every
  // instant. Measured against CVODE's whole system: final water 7.1e-7 apart (liquid) and
  // 5.7e-9 (full), air 1.8e-6, porosity equal to 10 digits. Bounds: water 1e-5, air 1e-4 (over
  // ten times what was measured), porosity 1e-8 (the wetting moves it by 2.3e-8 in all).
  for (const std::string mode : {"liquid", "full"}) {
    const std::vector<std::string> path{"water.mode=" + mode, "path.segment=ramp 20us s=10kPa",
                                        "path.segment=hold 100us min=100us"};
    std::vector<std::string> a = path, c = path;
    a.push_back("integrator=ida");
    c.push_back("integrator=cvode");
    const RunResult ida = run_with("bench/wetting_40.ini", a), cv = run_with("bench/wetting_40.ini", c);
    INFO("water.mode = " << mode);
    REQUIRE(ida.status == RunResult::Status::complete);
    REQUIRE(cv.status == RunResult::Status::complete);
    REQUIRE(ida.stats.water.has_value());
    // Conserved to rounding: every Newton correction keeps the linear invariant exactly.
    CHECK(std::fabs(ida.stats.water->balance_error) < 1e-12);
    CHECK(ida.stats.water->boundary_inflow > 1.0 * ida.stats.water->initial);
    CHECK(ida.stats.water->final_amount == Approx(cv.stats.water->final_amount).epsilon(1e-5));
    CHECK(ida.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-8));
    if (mode == "full") {
      REQUIRE(ida.stats.air.has_value());
      CHECK(std::fabs(ida.stats.air->balance_error) < 1e-12);
      CHECK(ida.stats.air->final_amount == Approx(cv.stats.air->final_amount).epsilon(1e-4));
    }
  }
}

TEST_CASE("ida: a flooding step (the capillary forces gone at once) collapses the sample to rest", "[ida][run]") {
  // bench/flooding_40.ini: 40 soft grains, suction ramped to s_sat and stepped to 0, held 400 us.
  // Without inertia the velocities jump to F / damping at the step (the energy audit, whose
  // premise that 1/2 m v^2 is stored energy fails here, is off for IDA) and the collapse takes
  // another path: measured, final porosity 0.12672 against CVODE's 0.12649 and the explicit
  // scheme's 0.12650 (2.2e-4), from 0.14207 at the start. Bound: 1e-3, a twentieth of the
  // collapse itself (0.0156), so that a run that does not collapse, or collapses elsewhere, fails.
  const RunResult ida = run_with("bench/flooding_40.ini", {"integrator=ida"});
  const RunResult cv = run_with("bench/flooding_40.ini", {"integrator=cvode"});
  REQUIRE(ida.status == RunResult::Status::complete);
  REQUIRE(cv.status == RunResult::Status::complete);
  CHECK(ida.stats.final_porosity == Approx(cv.stats.final_porosity).margin(1e-3));
  CHECK(ida.stats.final_porosity < 0.14207 - 0.01);  // it collapsed
  REQUIRE(ida.stats.cvode.has_value());
  CHECK(ida.stats.cvode->events.slips > 0);
}
