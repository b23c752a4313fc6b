// The run library called directly (wetgrain/run/run_scene.hpp): a run's RunResult and its
// stats.json agree, RunStats reads back what it wrote, and refused inputs are RunInputError.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "temp_dir.hpp"
#include "wetgrain/run/run_scene.hpp"
#include "wetgrain/run/run_stats.hpp"

using namespace wetgrain::run;

namespace {

std::string temp_dir() { return wetgrain::testing::temp_dir("runlib"); }

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

RunRequest short_run(const std::string& integrator, const std::string& dir) {
  RunRequest r;
  r.scene_path = std::string(WETGRAIN_SOURCE_DIR) + "/tests/data/small_loading.ini";
  r.overrides = {"integrator=" + integrator, "path.segment=ramp 10us p=2kPa", "path.segment=hold 5us min=5us"};
  r.out_dir = dir;
  r.overwrite = true;
  r.quiet = true;
  r.program = "wetgrain test";
  return r;
}

}  // namespace

TEST_CASE("run_scene: the result's statistics are stats.json's, and RunStats reads back what it writes",
          "[run][library]") {
  for (const char* integrator : {"explicit", "cvode", "quasistatic"}) {
    INFO(integrator);
    const std::string dir = temp_dir();
    const RunResult result = run_scene(short_run(integrator, dir));
    REQUIRE(result.status == RunResult::Status::complete);
    CHECK(result.exit_code == 0);
    CHECK(result.out_dir == dir);
    const std::string text = read(dir + "/stats.json");
    CHECK(result.stats.to_json() == text);
    const RunStats back = RunStats::from_json(text);
    CHECK(back.to_json() == text);  // every field written is read (10 significant digits round-trip)
    CHECK(back.integrator == integrator);
    CHECK(back.simulated_time == Approx(15e-6).epsilon(1e-9));
    CHECK(back.steps > 0);
    CHECK(back.grains == 40);
    CHECK(back.cvode.has_value() == (std::string(integrator) == "cvode"));
    CHECK_FALSE(back.water.has_value());  // the scene's water mode is uniform
    // The quasi-static run says which LU factorised its Newton matrix: auto takes KLU at 40
    // grains (120 unknowns, below UMFPACK's 3 000).
    CHECK(back.quasistatic.has_value() == (std::string(integrator) == "quasistatic"));
    if (back.quasistatic) CHECK(back.quasistatic->linear_solver == "klu");
  }
  // Asked for by name, whatever the size.
  const std::string dir = temp_dir();
  RunRequest r = short_run("quasistatic", dir);
  r.overrides.push_back("quasistatic.linear_solver=umfpack");
  const RunResult umfpack = run_scene(r);
  REQUIRE(umfpack.status == RunResult::Status::complete);
  REQUIRE(umfpack.stats.quasistatic.has_value());
  CHECK(umfpack.stats.quasistatic->linear_solver == "umfpack");
}

TEST_CASE("run_scene: refused inputs are RunInputError, before anything is written", "[run][library]") {
  const std::string dir = temp_dir() + "/never";
  RunRequest r = short_run("explicit", dir);
  r.scene_path = std::string(WETGRAIN_SOURCE_DIR) + "/tests/data/no_such_scene.ini";
  CHECK_THROWS_AS(run_scene(r), RunInputError);
  r = short_run("explicit", dir);
  r.overrides.push_back("explicit.time_step=1e-20s");
  CHECK_THROWS_AS(run_scene(r), RunInputError);
  CHECK(access(dir.c_str(), F_OK) != 0);
}

TEST_CASE("RunStats::from_json refuses what is not a stats.json, naming it", "[run][library]") {
  CHECK_THROWS_WITH(RunStats::from_json("{\"integrator\": 3", "x.json"), Catch::Contains("x.json"));
  CHECK_THROWS_WITH(RunStats::from_json("{}", "y.json"), Catch::Contains("y.json"));
  CHECK_THROWS_AS(RunStats::from_json("not json"), std::runtime_error);
}
