// The CVODE driver and the Jacobian checks on toy Systems with known solutions: stiff linear decay,
// a spring-dashpot chain against Eigen's matrix exponential, a bouncing ball (events, restarts, a
// root exactly zero at the start, an event storm), a system that grows at an event (reallocation)
// and one whose pattern grows (KLU re-analysis), and compare_jacobian against planted mistakes.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/jacobian_check.hpp"

using namespace wetgrain;

namespace {

// CSR pattern from each row's columns; the diagonal is added, as every pattern must store it.
SparsityPattern pattern_from_rows(std::vector<std::vector<int>> rows) {
  SparsityPattern p;
  p.row_start.push_back(0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::vector<int>& r = rows[i];
    r.push_back(static_cast<int>(i));
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    for (int c : r) p.columns.push_back(c);
    p.row_start.push_back(p.nonzeros());
  }
  return p;
}

void set_entry(const SparsityPattern& p, double* values, int row, int column, double value) {
  const std::int64_t k = p.find(row, column);
  if (k < 0) throw std::logic_error("toy system writes outside its own pattern");
  values[k] = value;
}

Eigen::MatrixXd dense_jacobian(System& system, double t, const std::vector<double>& y) {
  const SparsityPattern& p = system.pattern();
  std::vector<double> values(static_cast<std::size_t>(p.nonzeros()));
  system.jacobian(t, y.data(), values.data());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(p.size(), p.size());
  for (int i = 0; i < p.size(); ++i) {
    for (std::int64_t k = p.row_start[i]; k < p.row_start[i + 1]; ++k) a(i, p.columns[k]) = values[k];
  }
  return a;
}

std::vector<double> current_state(const System& system) {
  std::vector<double> y(system.size());
  system.state(y.data());
  return y;
}

// ---------------------------------------------------------------------------------------------
// (1) y_i' = -k_i y_i, k_i = 1 ... 1e8: the diagonal Jacobian, stiffness ratio 1e8.
class StiffDecay : public System {
 public:
  explicit StiffDecay(std::vector<double> rates) : rates_(std::move(rates)) {
    pattern_ = pattern_from_rows(std::vector<std::vector<int>>(rates_.size()));
  }
  int size() const override { return static_cast<int>(rates_.size()); }
  void state(double* y) const override { std::fill(y, y + size(), 1.0); }
  int rhs(double, const double* y, double* ydot) override {
    for (int i = 0; i < size(); ++i) ydot[i] = -rates_[i] * y[i];
    return 0;
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  int jacobian(double, const double*, double* values) override {
    for (int i = 0; i < size(); ++i) set_entry(pattern_, values, i, i, -rates_[i]);
    return 0;
  }
  void absolute_tolerances(double* atol) const override { std::fill(atol, atol + size(), atol_); }
  std::string entry_name(int i) const override { return "decay " + std::to_string(i) + ": y [1]"; }
  EventOutcome handle_events(double, const double*, const int*) override { return {}; }
  void observe(double t, const double*) override { observed.push_back(t); }

  const double atol_ = 1e-10;
  std::vector<double> observed;

 private:
  std::vector<double> rates_;
  SparsityPattern pattern_;
};

TEST_CASE("CVODE integrates stiff linear decay to its tolerance in few steps", "[cvode]") {
  std::vector<double> rates;
  for (int p = 0; p <= 8; ++p) rates.push_back(std::pow(10.0, p));
  StiffDecay decay(rates);
  CvodeOptions options;
  options.rtol = 1e-6;
  CvodeIntegrator cvode(decay, options);

  const std::vector<double> outputs = {1e-9, 1e-6, 1e-3, 0.1, 0.5, 1.0, 2.0};
  for (double t_out : outputs) {
    REQUIRE(cvode.advance_to(t_out) == AdvanceResult::reached_output_time);
    REQUIRE(cvode.time() == t_out);  // exactly: a stop time, not an interpolated neighbour
    const std::vector<double> y = cvode.state();
    for (std::size_t i = 0; i < rates.size(); ++i) {
      const double exact = std::exp(-rates[i] * t_out), error = std::abs(y[i] - exact);
      INFO("t = " << t_out << ", k = " << rates[i] << ": y = " << y[i] << ", exact " << exact);
      // Where it matters, while a component keeps at least 1 % of its start, the global error is
      // within 10 x the local tolerance rtol |y| + atol (measured: up to 0.1 x).
      if (exact >= 1e-2) CHECK(error <= 10.0 * (options.rtol * exact + decay.atol_));
      // Once it has decayed, CVODE's weights shrink with it and errors committed earlier dominate
      // (measured: up to 25 x the local tolerance near y ~ atol / rtol), but they never exceed
      // rtol times the component's own scale, its start value 1 (measured: up to 0.1 x).
      CHECK(error <= options.rtol * 1.0);
    }
  }
  REQUIRE(decay.observed == outputs);

  const CvodeStats& s = cvode.stats();
  INFO(s.to_json());
  // Forward Euler is stable only for h < 2 / k_max: 1e8 steps to t = 2.
  const double explicit_steps = outputs.back() / (2.0 / rates.back());
  // Each decade of time scales costs CVODE ~100 steps as its components pass through their
  // transients (measured: 947 for the nine decades).
  CHECK(s.steps < 2000);
  CHECK(explicit_steps / static_cast<double>(s.steps) > 5e4);
  CHECK(s.jacobian_evaluations >= 1);
  CHECK(s.klu_analyses == 1);
  CHECK(s.klu_factorisations == s.linear_setups);
  CHECK(s.reinitialisations == 0);
  CHECK(s.roots_found == 0);
  CHECK(s.to_json().find("\"klu_factorisations\": ") != std::string::npos);

  const JacobianComparison check = compare_jacobian(decay, 0.0, current_state(decay));
  INFO(check.report(decay));
  CHECK(check.passes(1e-8));
}

// ---------------------------------------------------------------------------------------------
// (2) A chain of masses joined by springs and dashpots between two walls, one mass also held by
// a very stiff grounded dashpot: x_i' = v_i, m_i v_i' = sum of link forces - c_g v_i. State
// interleaved (x_0, v_0, x_1, v_1, ...); each velocity row couples to both neighbours.
class SpringDashpotChain : public System {
 public:
  explicit SpringDashpotChain(int masses) : n_(masses) {
    for (int i = 0; i < n_; ++i) {
      mass_.push_back(1.0 + 0.1 * (i % 3));
      ground_damping_.push_back(i == n_ / 3 ? 1e5 : 0.0);
    }
    for (int i = 0; i <= n_; ++i) {
      stiffness_.push_back(1e4 * (1.0 + 0.2 * (i % 4)));
      damping_.push_back(20.0 * (1.0 + 0.1 * (i % 5)));
    }
    std::vector<std::vector<int>> rows(2 * n_);
    for (int i = 0; i < n_; ++i) {
      rows[2 * i] = {2 * i + 1};
      for (int j = std::max(0, i - 1); j <= std::min(n_ - 1, i + 1); ++j) {
        rows[2 * i + 1].push_back(2 * j);
        rows[2 * i + 1].push_back(2 * j + 1);
      }
    }
    pattern_ = pattern_from_rows(rows);
  }
  int size() const override { return 2 * n_; }
  void state(double* y) const override {
    for (int i = 0; i < n_; ++i) {
      y[2 * i] = 1e-3 * std::sin(std::acos(-1.0) * (i + 1) / (n_ + 1)) + 2e-4 * (i % 2);
      y[2 * i + 1] = 0.0;
    }
  }
  int rhs(double, const double* y, double* ydot) override {
    auto x = [&](int i) { return i < 0 || i >= n_ ? 0.0 : y[2 * i]; };
    auto v = [&](int i) { return i < 0 || i >= n_ ? 0.0 : y[2 * i + 1]; };
    for (int i = 0; i < n_; ++i) {
      const double force = -stiffness_[i] * (x(i) - x(i - 1)) - damping_[i] * (v(i) - v(i - 1)) +
                           stiffness_[i + 1] * (x(i + 1) - x(i)) + damping_[i + 1] * (v(i + 1) - v(i)) -
                           ground_damping_[i] * v(i);
      ydot[2 * i] = v(i);
      ydot[2 * i + 1] = force / mass_[i];
    }
    return 0;
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  int jacobian(double, const double*, double* values) override {
    for (int i = 0; i < n_; ++i) {
      const int x = 2 * i, v = 2 * i + 1;
      const double m = mass_[i];
      set_entry(pattern_, values, x, x, 0.0);
      set_entry(pattern_, values, x, v, 1.0);
      set_entry(pattern_, values, v, x, -(stiffness_[i] + stiffness_[i + 1]) / m);
      set_entry(pattern_, values, v, v, -(damping_[i] + damping_[i + 1] + ground_damping_[i]) / m);
      if (i > 0) {
        set_entry(pattern_, values, v, x - 2, stiffness_[i] / m);
        set_entry(pattern_, values, v, v - 2, damping_[i] / m);
      }
      if (i + 1 < n_) {
        set_entry(pattern_, values, v, x + 2, stiffness_[i + 1] / m);
        set_entry(pattern_, values, v, v + 2, damping_[i + 1] / m);
      }
    }
    return 0;
  }
  void absolute_tolerances(double* atol) const override {
    for (int i = 0; i < n_; ++i) {
      atol[2 * i] = 1e-14;      // m, against displacements of 1e-3
      atol[2 * i + 1] = 1e-12;  // m/s, against velocities of 0.1
    }
  }
  std::string entry_name(int i) const override {
    return "mass " + std::to_string(i / 2) + (i % 2 == 0 ? ": x [m]" : ": v [m/s]");
  }
  EventOutcome handle_events(double, const double*, const int*) override { return {}; }

 private:
  int n_;
  std::vector<double> mass_, ground_damping_, stiffness_, damping_;
  SparsityPattern pattern_;
};

TEST_CASE("CVODE matches the matrix exponential of a stiff spring-dashpot chain", "[cvode]") {
  SpringDashpotChain chain(16);
  const std::vector<double> y0 = current_state(chain);

  // The analytic Jacobian against its finite-difference twin (the system is linear, so the twin
  // is exact up to rounding, and the entries span 1 to 1e5 with states of 1e-3 and 0.1).
  const JacobianComparison check = compare_jacobian(chain, 0.0, y0);
  INFO(check.report(chain));
  CHECK(check.passes(1e-8));
  CHECK(check.max_finite_difference_relative_error < 1e-6);
  // The velocities start at zero, so the default scale atol / 1e-6 = 1e-6 m/s is far below their
  // natural 0.1 m/s; the natural scales can be given instead.
  JacobianCheckOptions natural;
  for (int i = 0; i < chain.size(); ++i) natural.finite_difference.typical_scale.push_back(i % 2 == 0 ? 1e-3 : 0.1);
  const JacobianComparison natural_check = compare_jacobian(chain, 0.0, y0, natural);
  INFO(natural_check.report(chain));
  CHECK(natural_check.passes(1e-8));
  CHECK(natural_check.finite_difference.steps[1] == Approx(6e-7));

  const Eigen::MatrixXd a = dense_jacobian(chain, 0.0, y0);
  const Eigen::Map<const Eigen::VectorXd> start(y0.data(), static_cast<Eigen::Index>(y0.size()));
  const double t_end = 0.5;
  const Eigen::VectorXd exact = (a * t_end).exp() * start;

  // KLU and UMFPACK, each on the Schur complement (positions eliminated) and on the whole matrix.
  for (const bool umfpack : {false, true}) {
    for (const bool eliminate : {true, false}) {
      INFO((umfpack ? "UMFPACK" : "KLU") << (eliminate ? " on the Schur complement" : " on the whole matrix"));
      CvodeOptions options;
      options.rtol = 1e-9;
      options.umfpack = umfpack;
      options.eliminate_positions = eliminate;
      CvodeIntegrator cvode(chain, options);
      REQUIRE(cvode.advance_to(0.1) == AdvanceResult::reached_output_time);
      REQUIRE(cvode.advance_to(t_end) == AdvanceResult::reached_output_time);
      const std::vector<double> y = cvode.state();

      // Separately for displacements and velocities (different units), relative to each one's
      // largest exact magnitude: the slow modes still oscillate at t_end (~1.5 periods), so the
      // global error of a 1e-9 local tolerance grows to ~1e-7 there.
      for (int parity = 0; parity < 2; ++parity) {
        double largest = 0.0, error = 0.0;
        for (int i = parity; i < chain.size(); i += 2) {
          largest = std::max(largest, std::abs(exact[i]));
          error = std::max(error, std::abs(y[i] - exact[i]));
        }
        INFO((parity == 0 ? "displacements" : "velocities") << ": max error " << error << " of " << largest);
        CHECK(error <= 1e-6 * largest);
      }
      const CvodeStats& s = cvode.stats();
      INFO(s.to_json());
      // The grounded dashpot's rate is 1e5 /s: an explicit scheme would need > 1e4 steps here.
      CHECK(s.steps < 3000);
      CHECK(s.klu_analyses == 1);
      CHECK(s.klu_factorisations == s.linear_setups);
    }
  }
}

TEST_CASE("An interrupt stops CVODE at its last completed step, and advance_to then carries on", "[cvode]") {
  // The chain's own state() is always its start: a re-initialisation that read the state from the
  // System instead of CVODE's would begin again from t = 0 and miss the exact solution below.
  SpringDashpotChain chain(16);
  const std::vector<double> y0 = current_state(chain);
  const Eigen::MatrixXd a = dense_jacobian(chain, 0.0, y0);
  const Eigen::Map<const Eigen::VectorXd> start(y0.data(), static_cast<Eigen::Index>(y0.size()));
  // Displacements and velocities apart, relative to each one's largest exact magnitude, as in the
  // matrix-exponential test above (1e-6 for the global error of rtol 1e-9).
  const auto check_exact = [&](const std::vector<double>& y, double t) {
    const Eigen::VectorXd exact = (a * t).exp() * start;
    for (int parity = 0; parity < 2; ++parity) {
      double largest = 0.0, error = 0.0;
      for (int i = parity; i < chain.size(); i += 2) {
        largest = std::max(largest, std::abs(exact[i]));
        error = std::max(error, std::abs(y[i] - exact[i]));
      }
      INFO("t = " << t << ", " << (parity == 0 ? "displacements" : "velocities") << ": max error " << error << " of "
                  << largest);
      CHECK(error <= 1e-6 * largest);
    }
  };
  CvodeOptions options;
  options.rtol = 1e-9;
  CvodeIntegrator cvode(chain, options);

  // Asked at once: nothing is integrated, the state is the start.
  cvode.set_interrupt([]() { return true; });
  REQUIRE(cvode.advance_to(0.5) == AdvanceResult::interrupted);
  CHECK(cvode.time() == 0.0);
  CHECK(cvode.state() == y0);

  // Asked after 300 evaluations of the right-hand side: inside the interval, at a completed step.
  long evaluations = 0;
  cvode.set_interrupt([&evaluations]() { return ++evaluations > 300; });
  REQUIRE(cvode.advance_to(0.5) == AdvanceResult::interrupted);
  const double stopped_at = cvode.time();
  CHECK(stopped_at > 0.0);
  CHECK(stopped_at < 0.5);
  check_exact(cvode.state(), stopped_at);
  const long steps_then = cvode.stats().steps;
  CHECK(steps_then > 10);

  cvode.set_interrupt(nullptr);
  REQUIRE(cvode.advance_to(0.5) == AdvanceResult::reached_output_time);
  CHECK(cvode.time() == 0.5);
  check_exact(cvode.state(), 0.5);
  const CvodeStats& s = cvode.stats();
  CHECK(s.steps > steps_then);
  CHECK(s.reinitialisations == 2);  // once after each interrupt
  CHECK(s.klu_analyses == 1);
}

// ---------------------------------------------------------------------------------------------
// (3) A ball y'' = -g bouncing on y = 0 with restitution e. The root g = y, falling crossings
// only (or both, the handler ignoring rising ones); each bounce flips the velocity: a restart.
class BouncingBall : public System {
 public:
  struct Setup {
    double height = 1.0, velocity = 0.0;
    int direction = -1;                // of the root
    bool restart_at_exact_zero = false;  // put y = 0 at the bounce rather than keep CVODE's y
    bool flip_velocity = true;         // false: a broken handler that never moves away from zero
    int stop_at_bounce = 0;            // ask the integrator to stop at this bounce (0: never)
  };
  explicit BouncingBall(const Setup& setup)
      : setup_(setup), height_(setup.height), velocity_(setup.velocity),
        pattern_(pattern_from_rows({{1}, {}})) {}
  int size() const override { return 2; }
  void state(double* y) const override {
    y[0] = height_;
    y[1] = velocity_;
  }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = y[1];
    ydot[1] = -gravity;
    return 0;
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  int jacobian(double, const double*, double* values) override {
    set_entry(pattern_, values, 0, 0, 0.0);
    set_entry(pattern_, values, 0, 1, 1.0);
    set_entry(pattern_, values, 1, 1, 0.0);
    return 0;
  }
  void absolute_tolerances(double* atol) const override { atol[0] = atol[1] = 1e-12; }
  std::string entry_name(int i) const override { return i == 0 ? "ball: height [m]" : "ball: velocity [m/s]"; }
  int root_count() const override { return 1; }
  void roots(double, const double* y, double* g) override { g[0] = y[0]; }
  void root_directions(int* direction) const override { direction[0] = setup_.direction; }
  EventOutcome handle_events(double t, const double* y, const int* found) override {
    if (found[0] != -1) {
      ++rising_crossings_ignored;
      return {};  // nothing changed: the driver carries on without a restart
    }
    bounce_times.push_back(t);
    height_ = setup_.restart_at_exact_zero ? 0.0 : y[0];
    velocity_ = setup_.flip_velocity ? -restitution * y[1] : y[1];
    EventOutcome outcome;
    outcome.state_changed = true;
    outcome.stop = static_cast<int>(bounce_times.size()) == setup_.stop_at_bounce;
    return outcome;
  }
  void observe(double t, const double*) override { observed_times.push_back(t); }

  static constexpr double gravity = 9.81, restitution = 0.8;
  std::vector<double> bounce_times, observed_times;
  int rising_crossings_ignored = 0;

 private:
  Setup setup_;
  double height_, velocity_;
  SparsityPattern pattern_;
};

TEST_CASE("CVODE finds the bounces of a falling ball and restarts after each", "[cvode][events]") {
  const double g = BouncingBall::gravity, e = BouncingBall::restitution;
  const double first = std::sqrt(2.0 / g), impact_speed = g * first;
  std::vector<double> exact = {first};
  for (int k = 1; k < 6; ++k) exact.push_back(exact.back() + 2.0 * std::pow(e, k) * impact_speed / g);
  const double t_end = 0.5 * (exact[4] + exact[5]);  // between the fifth and sixth bounces

  BouncingBall::Setup setup;
  SECTION("falling crossings only, restarting from CVODE's state at the root") {}
  SECTION("falling crossings only, restarting exactly at y = 0") { setup.restart_at_exact_zero = true; }
  SECTION("both crossings, the handler ignoring rising ones") { setup.direction = 0; }
  BouncingBall ball(setup);

  CvodeOptions options;
  options.rtol = 1e-10;
  CvodeIntegrator cvode(ball, options);
  long steps_before_last_restart = 0;
  for (int k = 1; 0.1 * k < t_end; ++k) {
    REQUIRE(cvode.advance_to(0.1 * k) == AdvanceResult::reached_output_time);
    if (ball.bounce_times.size() < 5) steps_before_last_restart = cvode.stats().steps;
  }
  REQUIRE(cvode.advance_to(t_end) == AdvanceResult::reached_output_time);

  REQUIRE(ball.bounce_times.size() == 5);
  for (int k = 0; k < 5; ++k) {
    INFO("bounce " << k << ": " << ball.bounce_times[k] << " s, exact " << exact[k] << " s");
    CHECK(std::abs(ball.bounce_times[k] - exact[k]) <= 1e-9 * exact[k]);
  }
  // Flight after the fifth bounce: y = u (t - t5) - g (t - t5)^2 / 2, u = e^5 impact_speed.
  const double u = std::pow(e, 5) * impact_speed, dt = t_end - exact[4];
  const std::vector<double> y = cvode.state();
  CHECK(y[0] == Approx(u * dt - 0.5 * g * dt * dt).epsilon(1e-8));
  CHECK(std::abs(y[1] - (u - g * dt)) <= 1e-8 * impact_speed);  // near the apex: v ~ 0

  const CvodeStats& s = cvode.stats();
  INFO(s.to_json());
  CHECK(s.reinitialisations == 5);
  CHECK(s.roots_found == 5 + ball.rising_crossings_ignored);
  CHECK(s.reallocations == 0);
  // Counters survive CVodeReInit: the total exceeds what the last session alone took, and it
  // already exceeded it before the last bounce.
  const CvodeStats session = cvode.session_stats();
  CHECK(s.steps > session.steps);
  CHECK(steps_before_last_restart > 0);
  CHECK(s.steps > steps_before_last_restart);
  CHECK(s.steps >= steps_before_last_restart + session.steps);
  // A restart with an unchanged pattern keeps KLU's analysis (the driver does not pass CVODE's
  // re-initialisation on): one analysis for the six sessions, a factorisation per setup.
  CHECK(s.klu_analyses == 1);
  CHECK(s.reinitialisations == 5);
  CHECK(s.klu_factorisations == s.linear_setups);
  // CVODE's y at a root lies on or just past the crossing (y <= 0), so with both directions the
  // way out of the floor after each flip is a rising crossing too: reported (by CVODE, or by the
  // driver's restart check when y is exactly 0) and ignored by the handler, without a restart.
  CHECK(ball.rising_crossings_ignored == (setup.direction == 0 ? 5 : 0));
}

TEST_CASE("An event can stop the integration, and advance_to then carries on", "[cvode][events]") {
  const double g = BouncingBall::gravity, e = BouncingBall::restitution;
  const double first = std::sqrt(2.0 / g), impact_speed = g * first;
  const double second = first + 2.0 * e * impact_speed / g, third = second + 2.0 * e * e * impact_speed / g;
  BouncingBall::Setup setup;
  setup.stop_at_bounce = 2;
  BouncingBall ball(setup);
  CvodeOptions options;
  options.rtol = 1e-10;
  options.max_step = 0.01;
  options.initial_step = 1e-6;
  CvodeIntegrator cvode(ball, options);

  REQUIRE(cvode.advance_to(2.0) == AdvanceResult::stopped_by_event);
  REQUIRE(ball.bounce_times.size() == 2);
  CHECK(cvode.time() == ball.bounce_times[1]);
  CHECK(cvode.time() == Approx(second).epsilon(1e-9));
  CHECK(ball.observed_times == std::vector<double>{cvode.time()});
  CHECK(cvode.state()[1] > 0.0);  // observed and returned after the bounce

  REQUIRE(cvode.advance_to(2.0) == AdvanceResult::reached_output_time);
  CHECK(cvode.time() == 2.0);
  REQUIRE(ball.bounce_times.size() >= 3);
  CHECK(ball.bounce_times[2] == Approx(third).epsilon(1e-9));
  // The bound on the step holds across the restarts.
  CHECK(cvode.stats().steps >= 200);
}

TEST_CASE("A root exactly zero at the start is an event only if it leaves zero the accepted way",
          "[cvode][events]") {
  const double g = BouncingBall::gravity, e = BouncingBall::restitution;
  CvodeOptions options;
  options.rtol = 1e-10;

  SECTION("on the floor moving down: a bounce at t = 0") {
    BouncingBall::Setup setup;
    setup.height = 0.0;
    setup.velocity = -3.0;
    BouncingBall ball(setup);
    CvodeIntegrator cvode(ball, options);
    cvode.advance_to(2.0 * e * 3.0 / g + 0.1);
    REQUIRE(ball.bounce_times.size() == 2);
    CHECK(ball.bounce_times[0] == 0.0);
    CHECK(ball.bounce_times[1] == Approx(2.0 * e * 3.0 / g).epsilon(1e-9));
    CHECK(cvode.stats().roots_found == 2);
  }
  SECTION("on the floor moving up: no event until it comes back") {
    BouncingBall::Setup setup;
    setup.height = 0.0;
    setup.velocity = 3.0;
    BouncingBall ball(setup);
    CvodeIntegrator cvode(ball, options);
    cvode.advance_to(2.0 * 3.0 / g + 0.1);
    REQUIRE(ball.bounce_times.size() == 1);
    CHECK(ball.bounce_times[0] == Approx(2.0 * 3.0 / g).epsilon(1e-9));
  }
}

TEST_CASE("An event handler that never leaves the root is an event storm", "[cvode][events]") {
  BouncingBall::Setup setup;
  setup.restart_at_exact_zero = true;
  setup.flip_velocity = false;  // back at y = 0, still falling: the same root at once, for ever
  BouncingBall ball(setup);
  CvodeIntegrator cvode(ball);
  REQUIRE_THROWS_WITH(cvode.advance_to(1.0), Catch::Contains("event storm"));
  CHECK(ball.bounce_times.size() == 1000);
}

// ---------------------------------------------------------------------------------------------
// (4) Growth at an event: y0' = -a y0 alone until t_s (root t - t_s), then a second component
// y1' = -b y1 + c y0 with y1(t_s) = 1 is appended. Size, pattern and root count all change.
class GrowingSystem : public System {
 public:
  static constexpr double a = 1.0, b = 50.0, c = 10.0, switch_time = 0.5;
  int size() const override { return grown_ ? 2 : 1; }
  void state(double* y) const override { std::copy(state_.begin(), state_.end(), y); }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = -a * y[0];
    if (grown_) ydot[1] = -b * y[1] + c * y[0];
    return 0;
  }
  const SparsityPattern& pattern() const override { return grown_ ? grown_pattern_ : small_pattern_; }
  int jacobian(double, const double*, double* values) override {
    set_entry(pattern(), values, 0, 0, -a);
    if (grown_) {
      set_entry(pattern(), values, 1, 0, c);
      set_entry(pattern(), values, 1, 1, -b);
    }
    return 0;
  }
  void absolute_tolerances(double* atol) const override { std::fill(atol, atol + size(), 1e-12); }
  std::string entry_name(int i) const override { return "component " + std::to_string(i) + " [1]"; }
  // Once grown the root is gone: its root function cannot come back to zero.
  int root_count() const override { return grown_ ? 0 : 1; }
  void roots(double t, const double*, double* g) override { g[0] = t - switch_time; }
  void root_directions(int* direction) const override { direction[0] = +1; }
  EventOutcome handle_events(double t, const double* y, const int*) override {
    event_time = t;
    state_ = {y[0], 1.0};
    grown_ = true;
    EventOutcome outcome;
    outcome.state_changed = outcome.modes_changed = outcome.layout_changed = outcome.pattern_changed = true;
    return outcome;
  }
  void observe(double t, const double*) override { observed_sizes.emplace_back(t, size()); }

  double event_time = -1.0;
  std::vector<std::pair<double, int>> observed_sizes;

 private:
  bool grown_ = false;
  std::vector<double> state_ = {1.0};
  SparsityPattern small_pattern_ = pattern_from_rows({{}});
  SparsityPattern grown_pattern_ = pattern_from_rows({{}, {0}});
};

TEST_CASE("CVODE reallocates when the system grows at an event", "[cvode][events]") {
  using G = GrowingSystem;
  GrowingSystem system;
  CvodeOptions options;
  options.rtol = 1e-8;
  CvodeIntegrator cvode(system, options);
  cvode.advance_to(0.25);
  CHECK(cvode.state().size() == 1);
  cvode.advance_to(2.0);
  CHECK(system.event_time == Approx(G::switch_time).epsilon(1e-12));

  const double t = 2.0, ts = G::switch_time, amplitude = G::c / (G::b - G::a);
  const double y0 = std::exp(-G::a * t);
  const double y1 = amplitude * std::exp(-G::a * t) + (1.0 - amplitude * std::exp(-G::a * ts)) * std::exp(-G::b * (t - ts));
  const std::vector<double> y = cvode.state();
  REQUIRE(y.size() == 2);
  CHECK(y[0] == Approx(y0).epsilon(1e-6));
  CHECK(y[1] == Approx(y1).epsilon(1e-6));
  REQUIRE(system.observed_sizes.size() == 2);
  CHECK(system.observed_sizes[0] == std::make_pair(0.25, 1));
  CHECK(system.observed_sizes[1] == std::make_pair(2.0, 2));

  const CvodeStats& s = cvode.stats();
  INFO(s.to_json());
  CHECK(s.roots_found == 1);
  CHECK(s.reallocations == 1);
  CHECK(s.reinitialisations == 1);
  CHECK(s.klu_analyses == 2);  // the new pattern (3 entries, 2 x 2) was analysed afresh
  CHECK(s.klu_factorisations == s.linear_setups);
  CHECK(s.steps > cvode.session_stats().steps);

  const JacobianComparison check = compare_jacobian(system, t, y);
  INFO(check.report(system));
  CHECK(check.passes(1e-8));
}

// The same size throughout, but at t_s a coupling y1' += c y0 switches on: the pattern gains the
// entry (1, 0), KLU must analyse again; the root function leaves zero by the mode switch.
class CouplingSwitch : public System {
 public:
  static constexpr double a = 2.0, b = 30.0, c = 5.0, switch_time = 0.3;
  int size() const override { return 2; }
  void state(double* y) const override { std::copy(state_.begin(), state_.end(), y); }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = -a * y[0];
    ydot[1] = -b * y[1] + (coupled_ ? c * y[0] : 0.0);
    return 0;
  }
  const SparsityPattern& pattern() const override { return coupled_ ? coupled_pattern_ : diagonal_pattern_; }
  int jacobian(double, const double*, double* values) override {
    set_entry(pattern(), values, 0, 0, -a);
    set_entry(pattern(), values, 1, 1, -b);
    if (coupled_) set_entry(pattern(), values, 1, 0, c);
    return 0;
  }
  void absolute_tolerances(double* atol) const override { atol[0] = atol[1] = 1e-12; }
  std::string entry_name(int i) const override { return "component " + std::to_string(i) + " [1]"; }
  int root_count() const override { return 1; }
  void roots(double t, const double*, double* g) override { g[0] = coupled_ ? 1.0 : t - switch_time; }
  void root_directions(int* direction) const override { direction[0] = +1; }
  explicit CouplingSwitch(bool reports_pattern_change = true) : reports_pattern_change_(reports_pattern_change) {}
  EventOutcome handle_events(double, const double* y, const int*) override {
    state_ = {y[0], y[1]};
    coupled_ = true;
    EventOutcome outcome;
    outcome.modes_changed = true;
    outcome.pattern_changed = reports_pattern_change_;
    return outcome;
  }

 private:
  bool reports_pattern_change_;
  bool coupled_ = false;
  std::vector<double> state_ = {1.0, 1.0};
  SparsityPattern diagonal_pattern_ = pattern_from_rows({{}, {}});
  SparsityPattern coupled_pattern_ = pattern_from_rows({{}, {0}});
};

TEST_CASE("CVODE has KLU analyse again when the pattern grows at an event", "[cvode][events]") {
  using C = CouplingSwitch;
  CouplingSwitch system;
  CvodeOptions options;
  options.rtol = 1e-8;
  CvodeIntegrator cvode(system, options);
  cvode.advance_to(1.0);

  const double t = 1.0, ts = C::switch_time, amplitude = C::c / (C::b - C::a);
  const double y1_at_switch = std::exp(-C::b * ts);
  const double y1 = amplitude * std::exp(-C::a * t) +
                    (y1_at_switch - amplitude * std::exp(-C::a * ts)) * std::exp(-C::b * (t - ts));
  const std::vector<double> y = cvode.state();
  CHECK(y[0] == Approx(std::exp(-C::a * t)).epsilon(1e-6));
  CHECK(y[1] == Approx(y1).epsilon(1e-6));

  const CvodeStats& s = cvode.stats();
  INFO(s.to_json());
  CHECK(s.roots_found == 1);
  CHECK(s.reallocations == 0);
  CHECK(s.reinitialisations == 1);
  CHECK(s.klu_analyses == 2);
  CHECK(s.klu_factorisations == s.linear_setups);
}

// ---------------------------------------------------------------------------------------------
// (5) compare_jacobian on a small nonlinear system with planted mistakes:
//   y0' = -y0 y1 + y2,  y1' = sin y0 - y1^2 / 2,  y2' = y0 y2 - exp(-y1)
class NonlinearToy : public System {
 public:
  NonlinearToy(std::vector<std::vector<int>> rows, double factor_on_entry_2_0)
      : pattern_(pattern_from_rows(std::move(rows))), factor_(factor_on_entry_2_0) {}
  int size() const override { return 3; }
  void state(double* y) const override {
    y[0] = 0.7;
    y[1] = -0.3;
    y[2] = 1.2;
  }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = -y[0] * y[1] + y[2];
    ydot[1] = std::sin(y[0]) - 0.5 * y[1] * y[1];
    ydot[2] = y[0] * y[2] - std::exp(-y[1]);
    return 0;
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  int jacobian(double, const double* y, double* values) override {
    const double entries[3][3] = {{-y[1], -y[0], 1.0},
                                  {std::cos(y[0]), -y[1], 0.0},
                                  {factor_ * y[2], std::exp(-y[1]), y[0]}};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const std::int64_t k = pattern_.find(i, j);
        if (k >= 0) values[k] = entries[i][j];
      }
    }
    return 0;
  }
  void absolute_tolerances(double* atol) const override { std::fill(atol, atol + 3, 1e-8); }
  std::string entry_name(int i) const override { return "toy " + std::to_string(i); }
  EventOutcome handle_events(double, const double*, const int*) override { return {}; }

 private:
  SparsityPattern pattern_;
  double factor_;
};

TEST_CASE("compare_jacobian passes a correct Jacobian and flags planted mistakes", "[jacobian]") {
  const std::vector<std::vector<int>> full = {{1, 2}, {0, 2}, {0, 1}};  // (1, 2) is a stored zero
  std::vector<double> y(3);

  SECTION("correct") {
    NonlinearToy toy(full, 1.0);
    toy.state(y.data());
    const JacobianComparison check = compare_jacobian(toy, 0.0, y);
    INFO(check.report(toy));
    CHECK(check.passes(1e-8));
    CHECK(check.max_relative_error < 1e-9);
    CHECK(check.max_finite_difference_relative_error < 1e-6);
    CHECK(check.finite_difference.rhs_evaluations == 12);
  }
  SECTION("one entry wrong by 1e-6 relative") {
    NonlinearToy toy(full, 1.0 + 1e-6);
    toy.state(y.data());
    const JacobianComparison check = compare_jacobian(toy, 0.0, y);
    INFO(check.report(toy));
    CHECK_FALSE(check.passes(1e-8));
    CHECK(check.worst.row == 2);
    CHECK(check.worst.column == 0);
    CHECK(check.max_relative_error == Approx(1e-6).epsilon(0.05));
    CHECK(check.outside_pattern.empty());
  }
  SECTION("one entry wrong by a factor 2") {
    NonlinearToy toy(full, 2.0);
    toy.state(y.data());
    const JacobianComparison check = compare_jacobian(toy, 0.0, y);
    CHECK(check.worst.row == 2);
    CHECK(check.worst.column == 0);
    CHECK(check.max_relative_error == Approx(0.5).epsilon(1e-6));
    REQUIRE_FALSE(check.largest_errors.empty());
    CHECK(check.report(toy).find("toy 2") != std::string::npos);
  }
  SECTION("an entry missing from the pattern") {
    NonlinearToy toy({{1}, {0, 2}, {0, 1}}, 1.0);  // d(y0')/dy2 = 1 left out
    toy.state(y.data());
    const JacobianComparison check = compare_jacobian(toy, 0.0, y);
    INFO(check.report(toy));
    CHECK_FALSE(check.passes(1e-8));
    CHECK(check.max_relative_error < 1e-9);  // what is in the pattern is right
    REQUIRE(check.outside_pattern.size() == 1);
    CHECK(check.outside_pattern[0].row == 0);
    CHECK(check.outside_pattern[0].column == 2);
    CHECK(check.outside_pattern[0].value == Approx(1.0).epsilon(1e-8));
  }
}

TEST_CASE("SparsityPattern::find and pattern_defect", "[jacobian]") {
  const SparsityPattern p = pattern_from_rows({{2, 4}, {}, {0}, {1, 2}, {}});
  CHECK(p.find(0, 0) == 0);
  CHECK(p.find(0, 4) == 2);
  CHECK(p.find(0, 1) == -1);
  CHECK(p.find(3, 2) == p.row_start[3] + 1);  // row 3 holds 1, 2, 3
  CHECK(p.find(4, 4) == p.nonzeros() - 1);
  CHECK(p.find(5, 0) == -1);
  CHECK(p.find(-1, 0) == -1);
  CHECK(pattern_defect(p, 5).empty());
  CHECK(pattern_defect(p, 4).find("row_start") != std::string::npos);

  SparsityPattern no_diagonal;
  no_diagonal.row_start = {0, 1, 2};
  no_diagonal.columns = {1, 0};
  CHECK(pattern_defect(no_diagonal, 2).find("diagonal") != std::string::npos);
  SparsityPattern unsorted;
  unsorted.row_start = {0, 2, 3};
  unsorted.columns = {1, 0, 1};
  CHECK(pattern_defect(unsorted, 2).find("order") != std::string::npos);
}

// A system whose rhs throws once past t = 0.5, and one whose pattern lacks a diagonal.
class ThrowingDecay : public StiffDecay {
 public:
  ThrowingDecay() : StiffDecay({1.0, 2.0}) {}
  int rhs(double t, const double* y, double* ydot) override {
    if (t > 0.5) throw std::domain_error("toy rhs refuses t > 0.5");
    return StiffDecay::rhs(t, y, ydot);
  }
};

class NoDiagonal : public StiffDecay {
 public:
  NoDiagonal() : StiffDecay({1.0, 2.0}) {
    broken_.row_start = {0, 1, 2};
    broken_.columns = {1, 0};
  }
  const SparsityPattern& pattern() const override { return broken_; }

 private:
  SparsityPattern broken_;
};

TEST_CASE("CVODE driver failures are errors that say what and when", "[cvode]") {
  SECTION("an exception in the rhs comes back with CVODE's flag and the time") {
    ThrowingDecay decay;
    CvodeIntegrator cvode(decay);
    try {
      cvode.advance_to(1.0);
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find("CV_") != std::string::npos);
      CHECK(what.find("toy rhs refuses") != std::string::npos);
      CHECK(what.find("t = ") != std::string::npos);
    }
  }
  SECTION("going backwards") {
    StiffDecay decay({1.0});
    CvodeIntegrator cvode(decay);
    cvode.advance_to(1.0);
    CHECK_THROWS_AS(cvode.advance_to(0.5), std::invalid_argument);
    cvode.advance_to(1.0);  // the same time only observes
    CHECK(decay.observed.size() == 2);
  }
  SECTION("a pattern changed at an event without saying so") {
    CouplingSwitch sneaky(false);
    CvodeIntegrator cvode(sneaky);
    CHECK_THROWS_WITH(cvode.advance_to(1.0), Catch::Contains("without EventOutcome::pattern_changed"));
  }
  SECTION("a pattern without its diagonal") {
    NoDiagonal broken;
    CHECK_THROWS_WITH(CvodeIntegrator(broken), Catch::Contains("diagonal"));
  }
}

}  // namespace
