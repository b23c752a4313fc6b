// The KINSOL + KLU Newton solver (newton_solver.hpp) on a chain of nonlinear springs whose
// equilibrium is known in closed form, and on the ways a solve can fail.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "wetgrain/integrators/newton_solver.hpp"

using namespace wetgrain;

namespace {
// Grains 1..n on a line, grain 0 fixed at x = 0, springs of rest length L between neighbours with
// tension T(e) = k (e + e^3 / e0^2) at extension e, a load F pulling the last grain. Residual of
// grain i: T(e_{i+1}) - T(e_i) (+ F on the last). Equilibrium: every spring carries F, so every
// extension is the real root of e^3 + e0^2 e - e0^2 F / k = 0 (Cardano) and x_i = i (L + e).
// The unknowns are the displacements u_i = x_i - i L from the unstretched chain: extensions of
// 1e-7 m taken as differences of positions of 1e-2 m would carry rounding of 1e-18 m, i.e. a
// tension error of ~1e-10 k e0, above the tolerances tested (a lesson for the grains too).
struct SpringChain : NonlinearSystem {
  int n;
  double k = 2.0e3, L = 40e-6, e0 = 1e-7, load = 0.0;
  bool floppy_last = false;  // the last grain's spring removed: a free grain, singular Jacobian
  bool throw_in_residual = false;
  SparsityPattern p;
  explicit SpringChain(int grains) : n(grains) {
    p.row_start.push_back(0);
    for (int i = 0; i < n; ++i) {
      for (int j = std::max(0, i - 1); j <= std::min(n - 1, i + 1); ++j) p.columns.push_back(j);
      p.row_start.push_back(static_cast<std::int64_t>(p.columns.size()));
    }
  }
  int size() const override { return n; }
  const SparsityPattern& pattern() const override { return p; }
  double tension(double e) const { return k * (e + e * e * e / (e0 * e0)); }
  double stiffness(double e) const { return k * (1 + 3 * e * e / (e0 * e0)); }
  bool has_spring(int i) const { return !(floppy_last && i == n - 1); }  // spring i joins grain i-1 and i
  double d(const double* u, int i) const { return i < 0 ? 0.0 : u[i]; }
  int residual(const double* u, double* f) override {
    if (throw_in_residual) throw std::runtime_error("residual failed on purpose");
    for (int i = 0; i < n; ++i) {
      const double below = has_spring(i) ? tension(d(u, i) - d(u, i - 1)) : 0.0;
      const double above = i + 1 < n ? (has_spring(i + 1) ? tension(d(u, i + 1) - d(u, i)) : 0.0) : load;
      f[i] = above - below;
    }
    return 0;
  }
  int jacobian(const double* u, double* v) override {
    std::int64_t at = 0;
    for (int i = 0; i < n; ++i) {
      const double kb = has_spring(i) ? stiffness(d(u, i) - d(u, i - 1)) : 0.0;
      const double ka = i + 1 < n && has_spring(i + 1) ? stiffness(d(u, i + 1) - d(u, i)) : 0.0;
      if (i > 0) v[at++] = kb;   // d f_i / d x_{i-1}
      v[at++] = -kb - ka;        // d f_i / d x_i
      if (i + 1 < n) v[at++] = ka;  // d f_i / d x_{i+1}
    }
    return 0;
  }
  void scales(double* us, double* fs) const override {
    for (int i = 0; i < n; ++i) {
      us[i] = e0;
      fs[i] = k * e0;  // a force scale: the residual tolerance is relative to k e0 = 2e-4 N
    }
  }
  double exact_extension() const {
    const double pp = e0 * e0, q = -e0 * e0 * load / k;
    const double r = std::sqrt(q * q / 4 + pp * pp * pp / 27);
    return std::cbrt(-q / 2 + r) + std::cbrt(-q / 2 - r);
  }
};
}  // namespace

TEST_CASE("Newton solver: a nonlinear spring chain lands on its closed-form equilibrium", "[newton]") {
  SpringChain chain(200);
  chain.load = 10.0 * chain.k * chain.e0;  // e / e0 = 2.0: the cubic term dominates
  std::vector<double> u(200, 0.0);  // unstretched guess
  NewtonOptions options;
  options.residual_tolerance = 1e-12;
  NewtonSolver solver(chain, options);
  const NewtonResult r = solver.solve(u);
  INFO(r.message);
  REQUIRE(r.status == NewtonStatus::converged);
  CHECK(r.residual_norm <= 1e-12);
  const double e = chain.exact_extension();
  REQUIRE(e / chain.e0 == Approx(2.0).epsilon(0.05));  // the load was chosen for e ~ 2 e0
  // Every spring carries the load to 1e-12 k e0 (the residual is a difference of neighbouring
  // tensions, so the tensions differ from the load by at most n times that), so each extension is
  // within 200e-12 k e0 / K(e) = 200e-12 e0 / 13 of the exact one and u_i within i times that. The
  // bound checked, 2e-11 e0 per grain, is that bound with a margin for the rounding of Cardano's root.
  for (int i = 0; i < 200; ++i) CHECK(std::fabs(u[i] - (i + 1) * e) <= 2e-11 * chain.e0 * (i + 1));
  // Exact Newton on a smooth problem from a guess 2 e0 away: quadratic convergence, a handful of
  // iterations (the line search may shorten the first steps, where the cubic stiffens).
  CHECK(r.iterations <= 15);
  CHECK(solver.stats().jacobian_evaluations == r.iterations);  // jacobian_refresh = 1: one per iteration
  CHECK(solver.stats().converged == 1);
}

TEST_CASE("Newton solver: UMFPACK and KLU ordered by COLAMD land on the same closed-form equilibrium", "[newton]") {
  // The linear solver changes only how each Newton step is computed: the bound is the one above.
  for (int variant = 0; variant < 2; ++variant) {
    INFO((variant == 0 ? "umfpack" : "klu, colamd"));
    SpringChain chain(200);
    chain.load = 10.0 * chain.k * chain.e0;
    std::vector<double> u(200, 0.0);
    NewtonOptions options;
    options.residual_tolerance = 1e-12;
    if (variant == 0) options.linear_solver = NewtonOptions::LinearSolver::umfpack;
    else options.ordering = NewtonOptions::Ordering::colamd;
    NewtonSolver solver(chain, options);
    for (int pass = 0; pass < 2; ++pass) {  // the second from the answer, after a new pattern (analysed again)
      if (pass == 1) solver.pattern_changed();
      const NewtonResult r = solver.solve(u);
      INFO(r.message);
      REQUIRE(r.status == NewtonStatus::converged);
      const double e = chain.exact_extension();
      for (int i = 0; i < 200; ++i) CHECK(std::fabs(u[i] - (i + 1) * e) <= 2e-11 * chain.e0 * (i + 1));
      CHECK(r.iterations <= 15);
    }
    CHECK(solver.stats().klu_analyses == 2);
    // A free grain: singular in any LU, reported as a failed solve.
    SpringChain floppy(10);
    floppy.floppy_last = true;
    floppy.load = floppy.k * floppy.e0;
    std::vector<double> v(10, 0.0);
    NewtonSolver singular(floppy, options);
    const NewtonResult rs = singular.solve(v);
    CHECK(rs.status == NewtonStatus::failed);
    // The message names the LU and its status.
    INFO(rs.message);
    CHECK(rs.message.find(variant == 0 ? "UMFPACK status 1 (singular matrix)" : "KLU status 1 (singular matrix)") !=
          std::string::npos);
    CHECK(std::string(singular.linear_solver_name()) == (variant == 0 ? "umfpack" : "klu"));
  }
  CHECK(ordering_named("colamd") == NewtonOptions::Ordering::colamd);
  CHECK(linear_solver_named("umfpack") == NewtonOptions::LinearSolver::umfpack);
  CHECK_THROWS_AS(linear_solver_named("superlu"), std::invalid_argument);
  // auto: UMFPACK above 3 000 unknowns (1 000 grains of the quasi-static integrator), where it is
  // the faster LU (docs/benchmarks.md, "Session 12"); KLU below, and whatever was asked for.
  CHECK(linear_solver_named("auto") == NewtonOptions::LinearSolver::automatic);
  CHECK(NewtonOptions{}.linear_solver == NewtonOptions::LinearSolver::automatic);
  CHECK(uses_umfpack(NewtonOptions::LinearSolver::automatic, 3001));
  CHECK_FALSE(uses_umfpack(NewtonOptions::LinearSolver::automatic, 3000));
  CHECK_FALSE(uses_umfpack(NewtonOptions::LinearSolver::klu, 1000000));
  CHECK(uses_umfpack(NewtonOptions::LinearSolver::umfpack, 10));
}

TEST_CASE("Newton solver: a modified Newton iteration converges to the same state, in more iterations", "[newton]") {
  SpringChain chain(50);
  chain.load = 3.0 * chain.k * chain.e0;
  std::vector<double> exact(50, 0.0), modified(50, 0.0);
  NewtonOptions o;
  o.residual_tolerance = 1e-12;
  NewtonSolver full(chain, o);
  const NewtonResult rf = full.solve(exact);
  INFO(rf.message);
  REQUIRE(rf.status == NewtonStatus::converged);
  o.jacobian_refresh = 10;
  o.max_iterations = 200;
  NewtonSolver lazy(chain, o);
  const NewtonResult r = lazy.solve(modified);
  INFO(r.message);
  REQUIRE(r.status == NewtonStatus::converged);
  CHECK(lazy.stats().jacobian_evaluations < r.iterations);
  for (int i = 0; i < 50; ++i) CHECK(modified[i] == Approx(exact[i]).margin(1e-11 * chain.e0 * (i + 1)));
}

TEST_CASE("Newton solver: a free grain (singular Jacobian) fails with a reason, without throwing", "[newton]") {
  SpringChain chain(10);
  chain.floppy_last = true;
  chain.load = 1.0 * chain.k * chain.e0;  // pulls a grain nothing holds: no equilibrium exists
  std::vector<double> u(10, 0.0);
  NewtonSolver solver(chain);
  const NewtonResult r = solver.solve(u);
  CHECK(r.status == NewtonStatus::failed);
  CHECK(r.flag < 0);
  CHECK_FALSE(r.message.empty());
  CHECK(solver.stats().failed == 1);
}

TEST_CASE("Newton solver: the guess already in equilibrium converges without a step", "[newton]") {
  SpringChain chain(5);
  chain.load = 0.0;
  std::vector<double> u(5, 0.0);
  NewtonSolver solver(chain);
  const NewtonResult r = solver.solve(u);
  CHECK(r.status == NewtonStatus::converged);
  CHECK(r.iterations == 0);
  for (int i = 0; i < 5; ++i) CHECK(u[i] == 0.0);
}

TEST_CASE("Newton solver: errors in the system and bad options are reported", "[newton]") {
  SpringChain chain(5);
  std::vector<double> u(5, 0.0);
  {
    NewtonSolver solver(chain);
    chain.throw_in_residual = true;
    CHECK_THROWS_WITH(solver.solve(u), "residual failed on purpose");
    chain.throw_in_residual = false;
    std::vector<double> wrong(4, 0.0);
    CHECK_THROWS_AS(solver.solve(wrong), std::invalid_argument);
  }
  NewtonOptions bad;
  bad.residual_tolerance = 0;
  CHECK_THROWS_AS(NewtonSolver(chain, bad), std::invalid_argument);
  SpringChain no_diagonal(3);
  no_diagonal.p.columns = {1, 0, 2, 1};  // rows 0..2 without their diagonal entries
  no_diagonal.p.row_start = {0, 1, 3, 4};
  CHECK_THROWS_AS(NewtonSolver(no_diagonal), std::invalid_argument);
}
