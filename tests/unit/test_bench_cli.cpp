// `wetgrain bench` from the outside: the work-precision study of the two-grain impact against its
// closed form (both integrators, a few runs: about a second), and bad options (exit 2, one line
// naming the option and value, nothing written).
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "temp_dir.hpp"
#include <vector>

namespace {

struct Result {
  int exit_code = -1;
  std::string err;
};

Result run(const std::string& args) {
  char err_template[] = "/tmp/wetgrain-bench-err-XXXXXX";
  const int fd = mkstemp(err_template);
  REQUIRE(fd >= 0);
  close(fd);
  const std::string command = std::string(WETGRAIN_BINARY) + " " + args + " >/dev/null 2>" + err_template;
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_template);
  std::ostringstream s;
  s << in.rdbuf();
  r.err = s.str();
  std::remove(err_template);
  return r;
}

std::string temp_dir() { return wetgrain::testing::temp_dir("bench"); }

bool exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

// Rows of work_precision.csv as column -> text.
std::vector<std::map<std::string, std::string>> read_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::istringstream parts(line);
    std::string cell;
    while (std::getline(parts, cell, ',')) cells.push_back(cell);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < header.size() && k < cells.size(); ++k) row[header[k]] = cells[k];
    rows.push_back(row);
  }
  return rows;
}

const std::string impact = std::string(WETGRAIN_SOURCE_DIR) + "/bench/scenes/two_grain_impact.ini";

}  // namespace

TEST_CASE("bench work-precision: the two-grain impact converges to its closed form", "[cli][bench]") {
  // Undamped elastic impact (contact.normal_damping = 0): central differences are second order
  // (the contact's onset and end fall inside steps, which scatters the constant, not the order).
  const std::string dir = temp_dir();
  const Result r = run("bench work-precision --scene " + impact + " --out " + dir +
                       " --reference analytic --set contact.normal_damping=0 --steps 1.25e-9,3.125e-10"
                       " --rtols 1e-8 --density-scaling 4 --local-damping 0.1 --plots /nonexistent");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto rows = read_rows(dir + "/work_precision.csv");
  REQUIRE(rows.size() == 5);
  for (const char* column : {"integrator", "setting", "error", "cpu_seconds", "rhs_evaluations", "steps"}) {
    CHECK(rows[0].count(column) == 1);
  }
  std::map<std::string, double> error;
  for (const auto& row : rows) {
    CHECK(row.at("status") == "ok");
    CHECK(std::stod(row.at("cpu_seconds")) > 0.0);
    error[row.at("integrator") + " " + row.at("parameter")] = std::stod(row.at("error"));
  }
  const double coarse = error.at("explicit 1.25e-09"), fine = error.at("explicit 3.125e-10");
  // A quarter of the step: 1/16 of the error at order 2; at least 1/4 (order 1) despite the
  // event-phase scatter (the sweep in docs/benchmarks.md fits 1.9).
  CHECK(fine < coarse / 4.0);
  // Grains travel 0.2 um; the contact's largest overlap is 7 nm. The explicit step 1.25e-9 s is
  // 1/170 of the 0.21 us contact: error ~ (w dt)^2 of the overlap, ~1e-11 m.
  CHECK(coarse < 1e-10);
  // CVODE at rtol 1e-8 (atol 1e-14 m, scaled with rtol): within 2e-12 m, 1e-5 of the travel.
  CHECK(error.at("cvode 1e-08") < 2e-12);
  // Density scaling changes the impact (a dynamic event, not a quasi-static path): f = 4 doubles
  // the contact's duration, so its error is far above the unscaled scheme's at the same step.
  CHECK(error.at("explicit_density_scaled 4") > 10.0 * coarse);
  CHECK(std::system(("rm -rf " + dir).c_str()) == 0);
}

TEST_CASE("bench: bad options are one line naming the option, exit 2, nothing written", "[cli][bench]") {
  const std::string dir = temp_dir() + "/never";
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases{
      {"bench work-precision --scene " + impact + " --out " + dir + " --rtols 1e-3,abc", "--rtols"},
      {"bench work-precision --scene " + impact + " --out " + dir + " --rtols 2", "--rtols"},
      {"bench work-precision --scene " + impact + " --out " + dir + " --local-damping 1", "--local-damping"},
      {"bench work-precision --scene " + impact + " --out " + dir + " --density-scaling 0.5", "--density-scaling"},
      {"bench work-precision --scene " + impact + " --out " + dir + " --reference exact", "--reference"},
      {"bench work-precision --scene " + impact + " --out " + dir + " --integrators rk4", "--integrators"},
      {"bench work-precision --scene " + impact + " --out " + dir + " --set water.mode=uniform --reference analytic",
       "water.mode"},
      {"bench work-precision --out " + dir, "--scene"},
      {"bench stability --scene " + impact + " --out " + dir + " --max-steps 1us,-1", "--max-steps"},
      {"bench scaling --out " + dir + " --grains 2", "--grains"},
      {"bench make-sample --grains 1000", "--out"},
      {"bench work-precisio", "work-precisio"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const Result r = run(c.args);
    CHECK(r.exit_code == 2);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.find(c.expected) != std::string::npos);
    CHECK_FALSE(exists(dir));
  }
}

TEST_CASE("bench make-sample: a lattice of touching grains, labelled as not a point-A sample", "[cli][bench]") {
  const std::string dir = temp_dir();
  const Result r = run("bench make-sample --grains 60 --relax 0.2us --out " + dir + "/l.sample");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  std::ifstream in(dir + "/l.sample");
  std::string line, header;
  std::vector<std::array<double, 3>> grains;  // x, y, radius
  while (std::getline(in, line)) {
    if (line.rfind("# NOT a point-A sample", 0) == 0) header = line;
    if (line.empty() || line[0] == '#' || line.rfind("wetgrain", 0) == 0 || line.rfind("grains", 0) == 0) continue;
    if (line.rfind("contacts", 0) == 0) break;
    std::istringstream row(line);
    int id = 0;
    std::array<double, 3> g{};
    row >> id >> g[0] >> g[1] >> g[2];
    grains.push_back(g);
  }
  CHECK_FALSE(header.empty());
  REQUIRE(grains.size() == 60);
  // Every grain touches its lattice neighbours: overlaps of about the 1 nm the lattice starts with
  // (a 0.2 us relaxation moves them by much less than a grain); no pair overlaps by more than 5 nm
  // and each grain has at least two neighbours closer than 5 nm (the cluster's rim has two or three).
  for (std::size_t a = 0; a < grains.size(); ++a) {
    int near = 0;
    for (std::size_t b = 0; b < grains.size(); ++b) {
      if (a == b) continue;
      const double gap = std::hypot(grains[a][0] - grains[b][0], grains[a][1] - grains[b][1]) - grains[a][2] - grains[b][2];
      CHECK(gap > -5e-9);
      if (gap < 5e-9) ++near;
    }
    CHECK(near >= 2);
  }
  CHECK(std::system(("rm -rf " + dir).c_str()) == 0);
}

TEST_CASE("bench scaling: each size and integrator a row with its cost per simulated second and its normal branch",
          "[cli][bench]") {
  const std::string dir = temp_dir();
  const Result r = run("bench scaling --out " + dir + " --grains 30,60 --integrators explicit,cvode,ida "
                       "--segment 'ramp 0.2us p=2.02kPa' --plots /nonexistent");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto rows = read_rows(dir + "/scaling.csv");
  REQUIRE(rows.size() == 6);
  std::map<std::string, int> per_integrator;
  for (const auto& row : rows) {
    INFO(row.at("integrator") << " " << row.at("grains") << ": " << row.at("status"));
    CHECK(row.at("status") == "ok");
    ++per_integrator[row.at("integrator")];
    // The whole 0.2 us ramp ran, and the cost is per simulated second of it.
    CHECK(std::stod(row.at("simulated_time")) == Approx(2e-7).epsilon(1e-9));
    CHECK(std::stod(row.at("cpu_per_simulated_second")) ==
          Approx(std::stod(row.at("cpu_seconds")) / 2e-7).epsilon(1e-6));
    // Below 1 000 grains every integrator with events keeps them (cvode.normal_branch = auto);
    // the explicit scheme has no such choice.
    CHECK(row.at("normal_branch") == (row.at("integrator") == "explicit" ? "" : "events"));
    // and KLU (cvode.linear_solver = auto: UMFPACK above 1 000 grains).
    CHECK(row.at("linear_solver") == (row.at("integrator") == "explicit" ? "" : "klu"));
  }
  CHECK(per_integrator == std::map<std::string, int>{{"cvode", 2}, {"explicit", 2}, {"ida", 2}});
  CHECK(exists(dir + "/exponents.csv"));
}
