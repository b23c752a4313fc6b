// Liquid film flow between menisci (docs/theory/water_laws.md §4: eq 13 and "The boundary condition"): the paper's
// explicit relaxation scheme with exponential flow and immediate updating (film_network.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/water/film_network.hpp"

using namespace wetgrain;
using namespace wetgrain::water;
using wetgrain::capillary::BridgeDerivatives;
using wetgrain::capillary::PairGeometry;

namespace {
constexpr double R = 20e-6;  // 40 um grains, the scale of docs/theory/water_laws.md §7
const double kPi = std::acos(-1.0);

Vec2 polar(double radius, double degrees) {
  const double a = degrees * kPi / 180.0;
  return {radius * std::cos(a), radius * std::sin(a)};
}

FilmGrain grain(Vec2 centre, double radius = R) {
  FilmGrain g;
  g.centre = centre;
  g.radius = radius;
  return g;
}

// A strict contact between grains a and b holding the meniscus at `suction`.
FilmMeniscus meniscus(const std::vector<FilmGrain>& grains, int a, int b, double suction) {
  FilmMeniscus m;
  m.grain_a = a;
  m.grain_b = b;
  m.geometry.r1 = grains[a].radius;
  m.geometry.r2 = grains[b].radius;
  m.geometry.gap = 0.0;
  m.volume = capillary::toroidal_from_suction(m.geometry, suction).volume;
  return m;
}

double compliance(const FilmMeniscus& m) {
  BridgeDerivatives d;
  capillary::toroidal_from_volume(m.geometry, m.volume, &d);
  return -d.dsuction_dvolume;
}

// A central grain 0 with neighbours at 90 and 200 degrees; menisci (0,1) and (0,2).
struct TwoMenisci {
  std::vector<FilmGrain> grains;
  std::vector<FilmMeniscus> menisci;
  double rate = 0.0;  // K (c1 + c2) at the initial state [1/s]
};
TwoMenisci two_menisci(double s1, double s2) {
  TwoMenisci t;
  t.grains = {grain({0, 0}), grain(polar(2 * R, 90)), grain(polar(2 * R, 200))};
  t.menisci = {meniscus(t.grains, 0, 1, s1), meniscus(t.grains, 0, 2, s2)};
  const double K = film_pair_conductance(t.grains, t.menisci, 0, 0, 1, 0.0);
  t.rate = K * (compliance(t.menisci[0]) + compliance(t.menisci[1]));
  return t;
}

// Two rows of three grains in contact (triangular packing), seven strict contacts.
struct Network {
  std::vector<FilmGrain> grains;
  std::vector<FilmMeniscus> menisci;
};
Network network(unsigned seed, double s_low, double s_high) {
  Network n;
  const double h = std::sqrt(3.0) * R;
  n.grains = {grain({0, 0}), grain({2 * R, 0}), grain({4 * R, 0}),
              grain({R, h}), grain({3 * R, h}), grain({5 * R, h})};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> suction(s_low, s_high);
  const int pairs[7][2] = {{0, 1}, {1, 2}, {3, 4}, {4, 5}, {0, 3}, {1, 4}, {2, 5}};
  for (const auto& p : pairs) n.menisci.push_back(meniscus(n.grains, p[0], p[1], suction(rng)));
  return n;
}

double spread(const std::vector<double>& s) {
  const auto mm = std::minmax_element(s.begin(), s.end());
  return *mm.second - *mm.first;
}

// Equal-suction state of two menisci holding `water` together: bisection on s.
double equilibrium_suction(const TwoMenisci& t, double water) {
  double lo = 1e3, hi = 5e5;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double w = capillary::toroidal_from_suction(t.menisci[0].geometry, mid).volume +
                     capillary::toroidal_from_suction(t.menisci[1].geometry, mid).volume;
    (w > water ? lo : hi) = mid;  // more water at lower suction
  }
  return 0.5 * (lo + hi);
}
}  // namespace

TEST_CASE("two menisci on one grain relax toward equal suction like two linear reservoirs",
          "[film_network]") {
  TwoMenisci t = two_menisci(32e3, 38e3);
  const double tau = 1.0 / t.rate;
  INFO("relaxation time tau = 1/(K (c1 + c2)) = " << tau << " s");
  // docs/theory/water_laws.md §7 scale: a meniscus relaxes in roughly 1e-4 s. Measured: 2.76e-5 s
  // (K = 1.16e-16 m^3/(Pa s)).
  CHECK(tau > 1e-5);
  CHECK(tau < 1e-4);

  std::vector<double> s = meniscus_suctions(t.menisci);
  const double ds0 = s[0] - s[1];
  const double dt = tau / 100.0;
  double worst = 0.0;
  for (int step = 1; step <= 400; ++step) {  // four time constants
    const FilmStepResult r = film_relaxation_step(t.grains, t.menisci, 0.0, dt);
    REQUIRE(r.exchanges == 1);
    REQUIRE(r.skipped_menisci == 0);
    s = meniscus_suctions(t.menisci);
    const double analytic = ds0 * std::exp(-t.rate * step * dt);
    worst = std::max(worst, std::fabs((s[0] - s[1]) - analytic) / std::fabs(ds0));
    REQUIRE((s[0] - s[1]) * ds0 > 0.0);  // never crosses
  }
  // The scheme follows the nonlinear s(V); the analytic curve freezes K and c at the initial
  // state. Measured max error / |Delta s0|: 0.06 % for 32/38 kPa (1.1 % for 5/10 kPa, 8 % for
  // 20/50 kPa, 16 % for 20/80 kPa: the nonlinearity of s(V) and of K).
  INFO("max |Delta s - Delta s0 exp(-t/tau)| / |Delta s0| over 4 tau = " << worst);
  CHECK(worst < 0.01);
  // After four time constants the difference is down to about exp(-4) = 1.8 %.
  CHECK(std::fabs(s[0] - s[1]) < 0.03 * std::fabs(ds0));
  // Water flowed from the low-suction meniscus to the high-suction one.
  CHECK(s[0] > 32e3);
  CHECK(s[1] < 38e3);
}

TEST_CASE("film network conserves water to rounding", "[film_network]") {
  Network n = network(7u, 30e3, 90e3);
  const double s0_spread = spread(meniscus_suctions(n.menisci));
  const double W0 = total_water(n.menisci);
  const double dt = 2e-6;
  double worst_step = 0.0;
  int exchanges = 0;
  for (int step = 0; step < 1000; ++step) {
    const double before = total_water(n.menisci);
    const FilmStepResult r = film_relaxation_step(n.grains, n.menisci, 0.0, dt);
    REQUIRE(r.skipped_menisci == 0);
    REQUIRE(r.boundary_inflow == 0.0);
    exchanges = r.exchanges;
    worst_step = std::max(worst_step, std::fabs(total_water(n.menisci) - before) / before);
  }
  const double drift = std::fabs(total_water(n.menisci) - W0) / W0;
  // Measured: 2.8e-16 per step at worst, 0 over the 1000 steps.
  INFO("network: worst relative water change per step " << worst_step << ", over 1000 steps "
                                                        << drift);
  CHECK(exchanges == 10);  // pairs of menisci sharing a grain in the packing
  CHECK(worst_step <= 1e-13);
  CHECK(drift <= 1e-12);
  const double final_spread = spread(meniscus_suctions(n.menisci));
  // Measured: 53.5 kPa -> 1.7e-10 Pa after 1000 steps of 2 us.
  INFO("network suction spread " << s0_spread << " Pa -> " << final_spread << " Pa");
  CHECK(final_spread < 0.01 * s0_spread);
}

TEST_CASE("boundary film at imposed suction: the network approaches it, inflow is accounted",
          "[film_network]") {
  Network n = network(11u, 40e3, 80e3);
  n.grains[0].on_boundary = true;
  n.grains[0].outward = {-1, 0};
  n.grains[3].on_boundary = true;
  n.grains[3].outward = {-1, 0};
  const double s_b = 25e3;
  const double W0 = total_water(n.menisci);
  double inflow = 0.0;
  const double dt = 5e-6;
  int steps = 0;
  double deviation = 0.0;
  for (; steps < 20000; ++steps) {
    const FilmStepResult r = film_relaxation_step(n.grains, n.menisci, s_b, dt);
    REQUIRE(r.skipped_menisci == 0);
    inflow += r.boundary_inflow;
    const std::vector<double> s = meniscus_suctions(n.menisci);
    deviation = 0.0;
    for (double v : s) deviation = std::max(deviation, std::fabs(v - s_b) / s_b);
    for (double v : s) REQUIRE(v >= s_b * (1.0 - 1e-12));  // wetting never overshoots s_b
    if (deviation < 1e-3) break;
  }
  const double dW = total_water(n.menisci) - W0;
  // Measured: 381 steps to within 0.1 % of s_b; 1.178e-15 m^3 gained, inflow mismatch 1.7e-16.
  INFO("boundary wetting: " << steps + 1 << " steps of " << dt << " s to within 0.1 % of s_b; "
                            << "water gained " << dW << " m^3, accumulated inflow " << inflow
                            << " m^3, relative mismatch " << std::fabs(dW - inflow) / dW);
  CHECK(deviation < 1e-3);
  CHECK(dW > 0.0);
  CHECK(std::fabs(dW - inflow) <= 1e-12 * dW);
}

TEST_CASE("the exponential step is stable for any dt: no overshoot past equilibrium",
          "[film_network]") {
  SECTION("two menisci, dt = 100 tau") {
    TwoMenisci t = two_menisci(20e3, 80e3);
    const double s_eq = equilibrium_suction(t, total_water(t.menisci));
    const double dt = 100.0 / t.rate;
    int crossings_cut = 0;
    for (int step = 0; step < 20; ++step) {
      const FilmStepResult r = film_relaxation_step(t.grains, t.menisci, 0.0, dt);
      crossings_cut += r.crossing_limited;
      const std::vector<double> s = meniscus_suctions(t.menisci);
      INFO("step " << step << ": s = " << s[0] << ", " << s[1] << ", s_eq = " << s_eq);
      REQUIRE(s[0] <= s_eq * (1.0 + 1e-9));  // the low-suction meniscus rises to s_eq
      REQUIRE(s[1] >= s_eq * (1.0 - 1e-9));  // the high one falls to it
    }
    const std::vector<double> s = meniscus_suctions(t.menisci);
    // Measured: |s - s_eq| = 1.3e-10 Pa after 20 steps, one crossing cut-back.
    INFO("dt = 100 tau: s_eq = " << s_eq << " Pa, after 20 steps |s - s_eq| = "
                                 << std::fabs(s[0] - s_eq) << ", " << std::fabs(s[1] - s_eq)
                                 << " Pa; crossing cut-backs " << crossings_cut);
    CHECK(std::fabs(s[0] - s_eq) < 1e-6 * s_eq);
    CHECK(std::fabs(s[1] - s_eq) < 1e-6 * s_eq);
  }
  SECTION("drying through a boundary film, dt = 100 tau") {
    std::vector<FilmGrain> grains = {grain({0, 0}), grain({2 * R, 0})};
    grains[0].on_boundary = true;
    grains[0].outward = {0, 1};
    std::vector<FilmMeniscus> menisci = {meniscus(grains, 0, 1, 20e3)};
    const double s_b = 80e3;
    const double K = film_pair_conductance(grains, menisci, 0, 0, -1, s_b);
    const double dt = 100.0 / (K * compliance(menisci[0]));
    const double W0 = total_water(menisci);
    double inflow = 0.0;
    for (int step = 0; step < 10; ++step) {
      inflow += film_relaxation_step(grains, menisci, s_b, dt).boundary_inflow;
      const double s = meniscus_suctions(menisci)[0];
      REQUIRE(s <= s_b * (1.0 + 1e-9));
    }
    const double s = meniscus_suctions(menisci)[0];
    CHECK(std::fabs(s - s_b) < 1e-6 * s_b);
    CHECK(inflow < 0.0);
    CHECK(std::fabs(total_water(menisci) - W0 - inflow) <= 1e-12 * W0);
  }
}

TEST_CASE("film network: a meniscus without a bridge is skipped, bad input is rejected",
          "[film_network]") {
  TwoMenisci t = two_menisci(30e3, 40e3);
  t.menisci[1].geometry.gap = 30e-6;  // far beyond what its volume can bridge
  const double v0 = t.menisci[0].volume;
  const FilmStepResult r = film_relaxation_step(t.grains, t.menisci, 0.0, 1e-5);
  CHECK(r.skipped_menisci == 1);
  CHECK(r.exchanges == 0);
  CHECK(t.menisci[0].volume == v0);

  TwoMenisci u = two_menisci(30e3, 40e3);
  CHECK_THROWS_AS(film_relaxation_step(u.grains, u.menisci, 0.0, -1.0), std::invalid_argument);
  u.menisci[0].grain_b = 7;
  CHECK_THROWS_AS(film_relaxation_step(u.grains, u.menisci, 0.0, 1e-6), std::invalid_argument);
}
