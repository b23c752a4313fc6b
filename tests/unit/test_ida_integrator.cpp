// The IDA driver (integrators/ida_integrator.hpp) on toy Systems with known inertia-free solutions:
// uncoupled spring-dashpot oscillators whose masses the DAE drops (x' = v, 0 = -k x - c v: an
// exponential decay at k / c), with and without the positions eliminated from the Newton systems;
// and a reset at a root (events, re-initialisations, consistent velocities after each).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/integrators/ida_integrator.hpp"

using namespace wetgrain;

namespace {

// Oscillator i: x_i' = v_i, v_i' = (-k_i x_i - c_i v_i) / m_i, x_i(0) = 1, v_i(0) = 0. Entries
// (x_0, v_0, x_1, v_1, ...). With the masses dropped, x_i = exp(-k_i t / c_i) and v_i = -k_i x_i / c_i
// at every t > 0 (the initial v_i = 0 is inconsistent: IDACalcIC must correct it). Optionally a
// root x_0 - reset_at (falling) whose event puts x_0 back to 1.
class Dashpots : public System {
 public:
  Dashpots(std::vector<double> k, std::vector<double> c, double mass, double reset_at = 0.0, bool pin = false)
      : k_(std::move(k)), c_(std::move(c)), mass_(mass), reset_at_(reset_at), pin_(pin), y_(2 * k_.size(), 0.0) {
    for (std::size_t i = 0; i < k_.size(); ++i) y_[2 * i] = 1.0;
    pattern_.row_start.push_back(0);
    for (std::size_t i = 0; i < k_.size(); ++i) {
      for (int row = 0; row < 2; ++row) {  // both rows: (x, v) columns
        pattern_.columns.push_back(static_cast<std::int64_t>(2 * i));
        pattern_.columns.push_back(static_cast<std::int64_t>(2 * i + 1));
        pattern_.row_start.push_back(pattern_.nonzeros());
      }
    }
  }
  int size() const override { return static_cast<int>(y_.size()); }
  void state(double* y) const override { std::copy(y_.begin(), y_.end(), y); }
  int rhs(double, const double* y, double* ydot) override {
    for (std::size_t i = 0; i < k_.size(); ++i) {
      ydot[2 * i] = y[2 * i + 1];
      ydot[2 * i + 1] = (-k_[i] * y[2 * i] - c_[i] * y[2 * i + 1]) / mass_;
    }
    return 0;
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  int jacobian(double, const double*, double* values) override {
    for (std::size_t i = 0; i < k_.size(); ++i) {
      double* row = values + 4 * i;  // (x, x) (x, v) (v, x) (v, v)
      row[0] = 0.0;
      row[1] = 1.0;
      row[2] = -k_[i] / mass_;
      row[3] = -c_[i] / mass_;
    }
    return 0;
  }
  void absolute_tolerances(double* atol) const override { std::fill(atol, atol + size(), 1e-12); }
  std::string entry_name(int i) const override { return "oscillator " + std::to_string(i / 2) + (i % 2 ? ": v" : ": x"); }
  std::vector<std::pair<int, int>> kinematic_pairs() const override {
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < static_cast<int>(k_.size()); ++i) pairs.emplace_back(2 * i, 2 * i + 1);
    return pairs;
  }
  int root_count() const override { return reset_at_ > 0.0 ? 1 : 0; }
  void roots(double, const double* y, double* g) override { g[0] = y[0] - reset_at_; }
  void root_directions(int* d) const override { d[0] = -1; }
  EventOutcome handle_events(double t, const double* y, const int* found) override {
    std::copy(y, y + size(), y_.begin());
    EventOutcome out;
    if (found[0] != 0) {
      event_times.push_back(t);
      y_[0] = pin_ ? reset_at_ : 1.0;  // pinned: back onto the root, which it leaves falling again
      out.state_changed = true;
    }
    return out;
  }

  std::vector<double> event_times;

 private:
  std::vector<double> k_, c_;
  double mass_, reset_at_;
  bool pin_;
  std::vector<double> y_;
  SparsityPattern pattern_;
};

}  // namespace

TEST_CASE("IDA integrates the inertia-free dashpots: exponential decay at k / c", "[ida]") {
  // Rates k / c from 1 to 1e6 per second: stiff. The masses (1e-3) give an inertial time
  // sqrt(m / k) far below the decay time, which the DAE does not resolve at all.
  const std::vector<double> k{1.0, 1e2, 1e4, 1e6}, c{1.0, 1.0, 1.0, 1.0};
  for (const bool umfpack : {false, true}) {
    for (const bool eliminate : {true, false}) {
      Dashpots system(k, c, 1e-3);
      IdaOptions options;
      options.common.rtol = 1e-6;
      options.common.eliminate_positions = eliminate;
      options.common.umfpack = umfpack;  // the LU: KLU or UMFPACK
      INFO((umfpack ? "UMFPACK" : "KLU"));
      IdaIntegrator ida(system, options);
      for (const double t_out : {1e-7, 1e-5, 1e-3, 0.1, 1.0, 3.0}) {
        REQUIRE(ida.advance_to(t_out) == AdvanceResult::reached_output_time);
        REQUIRE(ida.time() == t_out);
        const std::vector<double> y = ida.state();
        for (std::size_t i = 0; i < k.size(); ++i) {
          const double rate = k[i] / c[i], exact = std::exp(-rate * t_out);
          INFO("eliminate positions " << eliminate << ", t = " << t_out << ", rate " << rate << ": x = " << y[2 * i]
                                      << ", exact " << exact);
          // While a decay keeps 1 % of its start, the global error is within 20 x the local
          // tolerance (BDF's error over a few time constants; measured up to 6.8 x); beyond, within
          // the absolute tolerance's order.
          if (exact >= 1e-2) {
            CHECK(std::abs(y[2 * i] - exact) <= 20.0 * (options.common.rtol * exact + 1e-12));
          } else {
            CHECK(std::abs(y[2 * i]) <= 1e-2);
          }
          // The velocity is algebraic: force balance -k x - c v = 0 holds to IDA's Newton
          // tolerance on the differential entries (relative 1e-4 of |k x|; measured 2.5e-8 while
          // x keeps 1 % of its start, 4.5e-9 absolute after).
          CHECK(std::abs(k[i] * y[2 * i] + c[i] * y[2 * i + 1]) <= 1e-4 * std::abs(k[i] * y[2 * i]) + 1e-9);
        }
      }
      const CvodeStats& s = ida.stats();
      // Adaptive steps: the whole decay (7 decades of time, 4 rates) in under a thousand steps
      // (measured 659 and 646), where explicit Euler would need 1.5e6 at its stability limit 2 c / k.
      CHECK(s.steps > 10);
      CHECK(s.steps < 1000);
      CHECK(s.klu_factorisations == s.linear_setups);
      CHECK(ida.initial_condition_solves() == 1);
    }
  }
}

TEST_CASE("An interrupt stops IDA at its last completed step, and advance_to then carries on", "[ida]") {
  // The Dashpots' state() is their start until an event: a re-initialisation that read it from the
  // System instead of IDA's y, y' would begin the decay again.
  const std::vector<double> k{1.0, 1e2, 1e4}, c{1.0, 1.0, 1.0};
  Dashpots system(k, c, 1e-3);
  IdaOptions options;
  options.common.rtol = 1e-6;
  IdaIntegrator ida(system, options);
  // The tolerances of the decay test above: 20 x the local tolerance while a decay keeps 1 % of
  // its start; force balance within IDA's Newton tolerance.
  const auto check_exact = [&](double t) {
    const std::vector<double> y = ida.state();
    for (std::size_t i = 0; i < k.size(); ++i) {
      const double exact = std::exp(-k[i] / c[i] * t);
      INFO("t = " << t << ", rate " << k[i] / c[i] << ": x = " << y[2 * i] << ", exact " << exact);
      if (exact >= 1e-2) {
        CHECK(std::abs(y[2 * i] - exact) <= 20.0 * (options.common.rtol * exact + 1e-12));
      } else {
        CHECK(std::abs(y[2 * i]) <= 1e-2);
      }
      CHECK(std::abs(k[i] * y[2 * i] + c[i] * y[2 * i + 1]) <= 1e-4 * std::abs(k[i] * y[2 * i]) + 1e-9);
    }
  };
  // Asked at once: inside the consistent-velocity solve, before any step; the state is the start.
  ida.set_interrupt([]() { return true; });
  REQUIRE(ida.advance_to(2.0) == AdvanceResult::interrupted);
  CHECK(ida.time() == 0.0);
  CHECK(ida.state()[0] == 1.0);

  long evaluations = 0;
  ida.set_interrupt([&evaluations]() { return ++evaluations > 200; });
  REQUIRE(ida.advance_to(2.0) == AdvanceResult::interrupted);
  const double stopped_at = ida.time();
  CHECK(stopped_at > 0.0);
  CHECK(stopped_at < 2.0);
  check_exact(stopped_at);
  const long steps_then = ida.stats().steps;
  CHECK(steps_then > 10);

  ida.set_interrupt(nullptr);
  REQUIRE(ida.advance_to(2.0) == AdvanceResult::reached_output_time);
  CHECK(ida.time() == 2.0);
  check_exact(2.0);
  CHECK(ida.stats().steps > steps_then);
  CHECK(ida.stats().reinitialisations == 2);
}

TEST_CASE("IDA resets at a root: event times, restarts and consistent velocities", "[ida]") {
  // x_0 decays at rate 10 from 1; at x_0 = 1/2 the event puts it back to 1 (a state change:
  // IDAReInit, then IDACalcIC makes v_0 consistent again). Events at t_n = n ln 2 / 10.
  Dashpots system({10.0}, {1.0}, 1e-4, 0.5);
  IdaOptions options;
  options.common.rtol = 1e-8;
  IdaIntegrator ida(system, options);
  REQUIRE(ida.advance_to(0.35) == AdvanceResult::reached_output_time);
  const double period = std::log(2.0) / 10.0;
  REQUIRE(system.event_times.size() == 5);  // 5 periods in 0.3466; the 6th at 0.4159
  for (std::size_t n = 0; n < system.event_times.size(); ++n) {
    // Each period is integrated afresh from its reset: its error is one decay's at rtol 1e-8
    // (measured up to 2.9e-8 relative); 1e-6 bounds the sum of five.
    CHECK(system.event_times[n] == Approx(static_cast<double>(n + 1) * period).epsilon(1e-6));
  }
  const std::vector<double> y = ida.state();
  const double since = 0.35 - 5.0 * period;
  CHECK(y[0] == Approx(std::exp(-10.0 * since)).epsilon(1e-6));
  CHECK(y[1] == Approx(-10.0 * y[0]).epsilon(1e-4));
  CHECK(ida.stats().roots_found == 5);
  CHECK(ida.stats().reinitialisations == 5);
  CHECK(ida.initial_condition_solves() == 6);
}

TEST_CASE("IDA leaves a root that keeps firing at one time after max_flip_rounds, and goes on", "[ida]") {
  // The handler puts x_0 back exactly onto its root (x_0 = 1/2) at every event, and the decay
  // leaves it falling again at once: without the guard an endless storm at t = ln 2 / 10 (the
  // CVODE driver throws there, by design). IDA's driver handles it max_flip_rounds times, then
  // goes on with the state it has; the decay then continues from 1/2.
  Dashpots system({10.0}, {1.0}, 1e-4, 0.5, true);
  IdaOptions options;
  options.common.rtol = 1e-8;
  IdaIntegrator ida(system, options);
  REQUIRE(ida.advance_to(0.2) == AdvanceResult::reached_output_time);
  const double first = std::log(2.0) / 10.0;
  REQUIRE(system.event_times.size() == static_cast<std::size_t>(options.max_flip_rounds));
  for (const double t : system.event_times) CHECK(t == Approx(first).epsilon(1e-6));
  CHECK(ida.stats().unresolved_flips >= 1);
  CHECK(ida.state()[0] == Approx(0.5 * std::exp(-10.0 * (0.2 - first))).epsilon(1e-5));
}
