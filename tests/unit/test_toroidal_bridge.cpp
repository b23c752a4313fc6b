// Toroidal capillary bridge (docs/theory/capillary_bridge.md; limits: "Limits the model reproduces"): limits, symmetry, inversion, derivatives.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "wetgrain/capillary/toroidal_bridge.hpp"

using namespace wetgrain::capillary;
using wetgrain::constants::pi;
using wetgrain::constants::surface_tension;

namespace {
PairGeometry pair(double r1, double r2, double gap, double angle = 0.0) {
  PairGeometry g;
  g.r1 = r1;
  g.r2 = r2;
  g.gap = gap;
  g.contact_angle = angle;
  return g;
}
double rel(double a, double b) { return std::fabs(a - b) / std::fmax(std::fabs(b), 1e-300); }

// A spread of admissible geometries: equal and unequal pairs, over-, strict and quasi-contact,
// zero and non-zero contact angle.
std::vector<PairGeometry> geometries() {
  std::vector<PairGeometry> out;
  for (double r2 : {20e-6, 12.5e-6, 25e-6}) {
    for (double gap : {-0.3e-6, 0.0, 0.2e-6, 1.0e-6}) {
      for (double angle : {0.0, 10.0 * pi / 180.0}) out.push_back(pair(20e-6, r2, gap, angle));
    }
  }
  return out;
}
}  // namespace

TEST_CASE("strict contact at infinite suction: F -> 2 pi sigma R (eq 2)", "[bridge][toroidal]") {
  const double R = 20e-6;
  const double limit = 2.0 * pi * surface_tension * R;
  double previous_error = 1.0;
  for (double s : {1e6, 1e8, 1e10, 1e12}) {
    const BridgeState b = toroidal_from_suction(pair(R, R, 0.0), s);
    const double error = std::fabs(b.force / limit - 1.0);
    // The approach is first order in the filling angle (r_n ~ R psi): error < psi.
    CHECK(error < b.psi1);
    CHECK(error < previous_error);
    previous_error = error;
  }
  CHECK(previous_error < 1e-4);
}

TEST_CASE("unequal spheres in contact: F -> 4 pi sigma R1 R2 / (R1 + R2)", "[bridge][toroidal]") {
  const double r1 = 15e-6, r2 = 25e-6;
  const double limit = 4.0 * pi * surface_tension * r1 * r2 / (r1 + r2);
  const BridgeState b = toroidal_from_suction(pair(r1, r2, 0.0), 1e12);
  CHECK(rel(b.force, limit) < 1e-4);  // psi ~ 1e-5 at 1e12 Pa: first-order error far below 1e-4
  // Same for an over-contact: a finite force as s -> infinity (Figure 4), approaching the limit
  // (the overlap disc adds 2 pi sigma r_c, small for a shallow overlap).
  const BridgeState over = toroidal_from_suction(pair(r1, r2, -0.1e-6), 1e12);
  CHECK(std::isfinite(over.force));
  CHECK(rel(over.force, limit) < 0.05);
}

TEST_CASE("capillary_bridge.md scales: R = 20 um strict contact", "[bridge][toroidal]") {
  const BridgeState b90 = toroidal_from_suction(pair(20e-6, 20e-6, 0.0), 90e3);
  CHECK(b90.psi1 == Approx(0.26).epsilon(0.05));
  CHECK(b90.volume == Approx(4e-17).epsilon(0.1));
  CHECK(b90.force == Approx(8.1e-6).epsilon(0.02));
  const BridgeState b10 = toroidal_from_suction(pair(20e-6, 20e-6, 0.0), 10e3);
  CHECK(b10.psi1 == Approx(0.6).epsilon(0.05));
  // F / 2 pi sigma R: about 0.89 at 90 kPa, 0.77 at 10 kPa (docs/theory/capillary_bridge.md, "Scales" and "Saturation").
  const double f0 = 2.0 * pi * surface_tension * 20e-6;
  CHECK(b90.force / f0 == Approx(0.89).margin(0.01));
  CHECK(b10.force / f0 == Approx(0.77).margin(0.01));
}

TEST_CASE("swapping the spheres changes nothing but the labels", "[bridge][toroidal]") {
  for (const PairGeometry& g : geometries()) {
    PairGeometry swapped = g;
    std::swap(swapped.r1, swapped.r2);
    for (double s : {5e3, 30e3, 90e3}) {
      if (s > toroidal_max_suction(g)) continue;
      const BridgeState a = toroidal_from_suction(g, s);
      const BridgeState b = toroidal_from_suction(swapped, s);
      // Both are solved to rounding in their own parameter: agreement to ~1e-9 is what the
      // solvers' residual tolerance guarantees, not just rounding.
      CHECK(rel(a.volume, b.volume) < 1e-9);
      CHECK(rel(a.force, b.force) < 1e-9);
      CHECK(rel(a.interface_area, b.interface_area) < 1e-9);
      CHECK(rel(a.psi1, b.psi2) < 1e-9);
      CHECK(rel(a.psi2, b.psi1) < 1e-9);
      CHECK(rel(a.neck_radius, b.neck_radius) < 1e-9);
    }
  }
}

TEST_CASE("V -> s -> V round trip to 1e-10", "[bridge][toroidal]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> log_s(std::log(2e3), std::log(5e5));
  int checked = 0;
  for (const PairGeometry& g : geometries()) {
    for (int k = 0; k < 20; ++k) {
      const double s = std::exp(log_s(rng));
      if (s > 0.99 * toroidal_max_suction(g)) continue;
      const BridgeState a = toroidal_from_suction(g, s);
      const BridgeState b = toroidal_from_volume(g, a.volume);
      CHECK(rel(b.suction, s) < 1e-10);
      const BridgeState c = toroidal_from_suction(g, b.suction);
      CHECK(rel(c.volume, a.volume) < 1e-10);
      ++checked;
    }
  }
  CHECK(checked > 300);
}

TEST_CASE("the suction-given bridge is the larger-volume one on a quasi-contact", "[bridge][toroidal]") {
  const PairGeometry g = pair(20e-6, 20e-6, 1e-6);
  const double smax = toroidal_max_suction(g);
  const double s = 0.8 * smax;
  const BridgeState physical = toroidal_from_suction(g, s);
  // Walk down in filling angle from the physical bridge: the suction rises to the peak and falls
  // again, crossing s once more at a smaller bridge.
  bool found_smaller = false;
  for (double psi = physical.psi1 * 0.99; psi > 0.0; psi -= 1e-3) {
    try {
      const BridgeState other = toroidal_from_filling_angle(g, psi);
      if (other.suction < s && psi < physical.psi1 * 0.9) {
        CHECK(other.volume < physical.volume);
        found_smaller = true;
        break;
      }
    } catch (const NoBridge&) {
      break;
    }
  }
  CHECK(found_smaller);
}

TEST_CASE("a quasi-contact bridge vanishes at a finite suction (Figure 4)", "[bridge][toroidal]") {
  double previous = std::numeric_limits<double>::infinity();
  CHECK(std::isinf(toroidal_max_suction(pair(20e-6, 20e-6, 0.0))));
  CHECK(std::isinf(toroidal_max_suction(pair(20e-6, 20e-6, -0.2e-6))));
  for (double gap : {0.05e-6, 0.2e-6, 1e-6, 3e-6}) {
    const PairGeometry g = pair(20e-6, 20e-6, gap);
    const double smax = toroidal_max_suction(g);
    CHECK(std::isfinite(smax));
    CHECK(smax < previous);  // wider gaps hold less suction
    previous = smax;
    CHECK_NOTHROW(toroidal_from_suction(g, 0.999 * smax));
    CHECK_THROWS_AS(toroidal_from_suction(g, 1.001 * smax), NoBridge);
  }
}

TEST_CASE("derivatives match central differences", "[bridge][toroidal][jacobian]") {
  // Central differences with h = 1e-4 of the length scale: truncation ~ (h/L)^2 ~ 1e-8 relative,
  // rounding ~ 1e-16 / 1e-4 ~ 1e-12. Tolerance 1e-6 leaves a wide margin above both and still
  // fails on any wrong term (those are O(1) errors). Strict contact (gap = 0) is skipped here: the
  // overlap-disc term of eq 18 makes F kinked there, and it has its own one-sided test below.
  for (const PairGeometry& g : geometries()) {
    if (g.gap == 0.0) continue;
    for (double s : {8e3, 40e3, 120e3}) {
      if (s > 0.95 * toroidal_max_suction(g)) continue;
      BridgeDerivatives d;
      const BridgeState b = toroidal_from_suction(g, s, &d);
      const double hD = 1e-4 * std::fmax(std::fabs(g.gap), b.neck_radius * 0.1);
      PairGeometry gp = g, gm = g;
      gp.gap += hD;
      gm.gap -= hD;
      // at fixed volume
      BridgeDerivatives dv;
      toroidal_from_volume(g, b.volume, &dv);
      const BridgeState vp = toroidal_from_volume(gp, b.volume), vm = toroidal_from_volume(gm, b.volume);
      const double scale_f = std::fabs(d.dforce_dgap_at_volume) + b.force / b.neck_radius * 1e-3;
      CHECK(std::fabs((vp.force - vm.force) / (2 * hD) - dv.dforce_dgap_at_volume) < 1e-6 * scale_f);
      const double scale_s = std::fabs(dv.dsuction_dgap_at_volume) + s / b.neck_radius * 1e-3;
      CHECK(std::fabs((vp.suction - vm.suction) / (2 * hD) - dv.dsuction_dgap_at_volume) < 1e-6 * scale_s);
      const double scale_a = std::fabs(dv.darea_dgap_at_volume) + b.interface_area / b.neck_radius * 1e-3;
      CHECK(std::fabs((vp.interface_area - vm.interface_area) / (2 * hD) - dv.darea_dgap_at_volume) < 1e-6 * scale_a);
      // filling angles at fixed volume (the film flow's Jacobian needs them); scale: psi / neck
      const double scale_p1 = std::fabs(dv.dpsi1_dgap_at_volume) + b.psi1 / b.neck_radius * 1e-3;
      CHECK(std::fabs((vp.psi1 - vm.psi1) / (2 * hD) - dv.dpsi1_dgap_at_volume) < 1e-6 * scale_p1);
      const double scale_p2 = std::fabs(dv.dpsi2_dgap_at_volume) + b.psi2 / b.neck_radius * 1e-3;
      CHECK(std::fabs((vp.psi2 - vm.psi2) / (2 * hD) - dv.dpsi2_dgap_at_volume) < 1e-6 * scale_p2);
      // with respect to volume
      const double hV = 1e-4 * b.volume;
      const BridgeState wp = toroidal_from_volume(g, b.volume + hV), wm = toroidal_from_volume(g, b.volume - hV);
      CHECK(rel((wp.force - wm.force) / (2 * hV), dv.dforce_dvolume) < 1e-6);
      CHECK(rel((wp.suction - wm.suction) / (2 * hV), dv.dsuction_dvolume) < 1e-6);
      CHECK(rel((wp.interface_area - wm.interface_area) / (2 * hV), dv.darea_dvolume) < 1e-6);
      CHECK(rel((wp.psi1 - wm.psi1) / (2 * hV), dv.dpsi1_dvolume) < 1e-6);
      CHECK(rel((wp.psi2 - wm.psi2) / (2 * hV), dv.dpsi2_dvolume) < 1e-6);
      // the same numbers from either solve
      CHECK(rel(d.dforce_dvolume, dv.dforce_dvolume) < 1e-8);
      // at fixed suction
      const BridgeState sp = toroidal_from_suction(gp, s), sm = toroidal_from_suction(gm, s);
      const double scale_fs = std::fabs(d.dforce_dgap_at_suction) + b.force / b.neck_radius * 1e-3;
      CHECK(std::fabs((sp.force - sm.force) / (2 * hD) - d.dforce_dgap_at_suction) < 1e-6 * scale_fs);
      CHECK(rel((sp.volume - sm.volume) / (2 * hD), d.dvolume_dgap_at_suction) < 1e-6);
      const double hs = 1e-4 * s;
      const BridgeState tp = toroidal_from_suction(g, s + hs), tm = toroidal_from_suction(g, s - hs);
      CHECK(rel((tp.force - tm.force) / (2 * hs), d.dforce_dsuction) < 1e-6);
      CHECK(rel((tp.volume - tm.volume) / (2 * hs), d.dvolume_dsuction) < 1e-6);
    }
  }
}

TEST_CASE("at strict contact the gap derivatives are the quasi-contact side's", "[bridge][toroidal][jacobian]") {
  // F has a kink at gap = 0 (the overlap disc r_c of eq 18 appears): the reported derivative is the
  // one-sided derivative towards separation. Second-order one-sided differences; tolerance as above.
  for (double r2 : {20e-6, 12.5e-6}) {
    for (double s : {8e3, 90e3}) {
      const PairGeometry g = pair(20e-6, r2, 0.0);
      BridgeDerivatives d;
      const BridgeState b = toroidal_from_volume(g, toroidal_from_suction(g, s).volume, &d);
      const double h = 1e-5 * b.neck_radius;
      PairGeometry g1 = g, g2 = g;
      g1.gap = h;
      g2.gap = 2 * h;
      const BridgeState b1 = toroidal_from_volume(g1, b.volume), b2 = toroidal_from_volume(g2, b.volume);
      const double fd_force = (-3 * b.force + 4 * b1.force - b2.force) / (2 * h);
      const double fd_suction = (-3 * b.suction + 4 * b1.suction - b2.suction) / (2 * h);
      CHECK(rel(fd_force, d.dforce_dgap_at_volume) < 1e-5);
      CHECK(rel(fd_suction, d.dsuction_dgap_at_volume) < 1e-5);
      // and the kink is real: the over-contact side's slope differs
      PairGeometry gm = g;
      gm.gap = -h;
      const BridgeState bm = toroidal_from_volume(gm, b.volume);
      CHECK(std::fabs((b.force - bm.force) / h - d.dforce_dgap_at_volume) > 1e-3 * std::fabs(d.dforce_dgap_at_volume));
    }
  }
}

TEST_CASE("no bridge is an error, never a NaN", "[bridge][toroidal]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int solved = 0, refused = 0;
  for (int k = 0; k < 2000; ++k) {
    const PairGeometry g = pair(10e-6 + 20e-6 * u(rng), 10e-6 + 20e-6 * u(rng),
                                -1e-6 + 6e-6 * u(rng), 0.5 * u(rng));
    const double s = std::exp(std::log(1e2) + u(rng) * std::log(1e5));
    const double v = std::exp(std::log(1e-20) + u(rng) * std::log(1e6));
    for (int mode = 0; mode < 2; ++mode) {
      try {
        BridgeDerivatives d;
        const BridgeState b = mode ? toroidal_from_suction(g, s, &d) : toroidal_from_volume(g, v, &d);
        REQUIRE(std::isfinite(b.volume));
        REQUIRE(std::isfinite(b.force));
        REQUIRE(std::isfinite(b.suction));
        REQUIRE(std::isfinite(b.interface_area));
        REQUIRE(std::isfinite(d.dforce_dgap_at_volume));
        REQUIRE(std::isfinite(d.dsuction_dvolume));
        REQUIRE(b.neck_radius > 0.0);
        REQUIRE(b.volume > 0.0);
        ++solved;
      } catch (const NoBridge&) {
        ++refused;
      }
    }
  }
  CHECK(solved > 1000);
  CHECK(refused > 10);
  CHECK_THROWS_AS(toroidal_from_volume(pair(20e-6, 20e-6, 0.0), -1.0), NoBridge);
  CHECK_THROWS_AS(toroidal_from_volume(pair(-20e-6, 20e-6, 0.0), 1e-17), std::invalid_argument);
}

TEST_CASE("rupture distance: Lian's law unless the neck closes first", "[bridge][toroidal]") {
  const double R = 20e-6;
  const double v = toroidal_from_suction(pair(R, R, 0.0), 90e3).volume;
  bool by_geometry = true;
  const double d = rupture_distance(R, R, v, 0.0, &by_geometry);
  CHECK(d <= std::cbrt(v) * (1.0 + 1e-12));
  // Just inside the rupture distance the bridge exists; just beyond it does not when the
  // geometry governs, and Lian's law is the reported distance otherwise.
  CHECK_NOTHROW(toroidal_from_volume(pair(R, R, 0.999 * d), v));
  if (by_geometry) CHECK_THROWS_AS(toroidal_from_volume(pair(R, R, 1.001 * d), v), NoBridge);
  else CHECK(d == Approx(std::cbrt(v)).epsilon(1e-12));
  // A larger contact angle allows a longer bridge under Lian's law.
  CHECK(rupture_distance(R, R, v, 0.3) >= d);
}

TEST_CASE("no-bridge messages say which way the volume is off", "[bridge][toroidal]") {
  auto message = [](const PairGeometry& g, double v) {
    try {
      toroidal_from_volume(g, v);
    } catch (const NoBridge& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message(pair(20e-6, 20e-6, 0.0), 1e-12).find("larger") != std::string::npos);
  CHECK(message(pair(5e-6, 25e-6, -0.5e-6, 80.0 * pi / 180.0), 1e-17).find("larger") != std::string::npos);
  CHECK(message(pair(20e-6, 20e-6, 50e-6), 1e-17).find("neck would close") != std::string::npos);
  CHECK(message(pair(20e-6, 20e-6, -0.5e-6), 1e-25).find("smaller") != std::string::npos);
}
