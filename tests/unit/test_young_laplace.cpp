// Exact Young-Laplace bridge (docs/theory/young_laplace.md): limits, an independent closed-form
// reference, symmetry, inversion, exact invariants of the profile, and the toroidal model's error.
//
// Tolerances. The solver's own error is ~1e-11 relative (RK4, step_fraction 0.003; measured by
// refining the step, test "discretisation"), its roots are resolved to ~1e-13. Checks between two
// results of the solver (symmetry, inversion, invariants) therefore use 1e-10 (1e-8 where the
// brief asks for it); checks against an independent computation use 1e-9; physical limits and
// model comparisons use bands derived from the measured first-order behaviour in psi.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <vector>

#include "wetgrain/capillary/toroidal_bridge.hpp"
#include "wetgrain/capillary/young_laplace.hpp"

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

bool all_finite(const BridgeState& b) {
  for (double v : {b.volume, b.suction, b.force, b.psi1, b.psi2, b.meridian_radius,
                   b.neck_radius, b.neck_position, b.interface_area, b.overlap_radius}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Volume of a spherical cap of sphere r cut at filling angle psi.
double cap(double r, double psi) {
  const double h = r * (1.0 - std::cos(psi));
  return pi * h * h * (3.0 * r - h) / 3.0;
}

// Overlap lens and overlap-disc radius of two spheres at centre distance d (gap < 0), computed
// here independently of the solver.
void lens_of(const PairGeometry& g, double& lens, double& rc) {
  lens = 0.0;
  rc = 0.0;
  if (g.gap >= 0.0) return;
  const double d = g.centre_distance();
  const double a = (d * d + g.r1 * g.r1 - g.r2 * g.r2) / (2.0 * d);
  rc = std::sqrt(g.r1 * g.r1 - a * a);
  const double h1 = g.r1 - a, h2 = g.r2 - (d - a);
  lens = pi * h1 * h1 * (3.0 * g.r1 - h1) / 3.0 + pi * h2 * h2 * (3.0 * g.r2 - h2) / 3.0;
}

double simpson(const std::function<double(double)>& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

// Independent reference for two EQUAL spheres (any gap, contact angle), not using the solver's
// shooting: the Young-Laplace equation has the exact first integral
//   y cos(phi) + K y^2 / 2 = C,   K = s/sigma,   C = F / (2 pi sigma) (+ r_c^2 K / 2),
// so for K > 0 the meridian is known in closed form as y(phi) = (sqrt(cos^2 phi + 2 K C) - cos
// phi)/K, with ds/dphi = 1/phi' = y / sqrt(cos^2 phi + 2 K C). By symmetry the neck is midway and
// the right half runs from phi = 0 to the contact angle condition phi = pi/2 - psi - theta; the
// contact point y = R sin psi fixes C, and the half-width R + D/2 - R cos psi fixes psi:
//   int_0^{pi/2 - psi - theta} cos(phi) ds/dphi dphi = R + D/2 - R cos(psi).
// Solved by a scan from large psi (the physical, larger root first) and bisection, integrals by
// composite Simpson (smooth integrands; 4000 panels: error ~1e-14).
struct Reference {
  bool found = false;
  double psi = 0.0, force = 0.0, volume = 0.0, area = 0.0, neck = 0.0;
};

Reference equal_sphere_reference(double R, double D, double theta, double s) {
  const double sigma = surface_tension, K = s / sigma;
  auto C_of = [&](double psi) {
    const double yc = R * std::sin(psi);
    return K * yc * yc / 2.0 + yc * std::sin(psi + theta);
  };
  auto residual = [&](double psi, int n) {
    const double C = C_of(psi);
    const double half = simpson(
        [&](double p) {
          const double c = std::cos(p), q = std::sqrt(c * c + 2.0 * K * C);
          return c * (1.0 - c / q) / K;
        },
        0.0, 0.5 * pi - psi - theta, n);
    return half - (R + D / 2.0 - R * std::cos(psi));
  };
  Reference ref;
  const double top = 0.5 * pi - theta - 1e-6;
  double prev_psi = top, prev = residual(top, 400);
  for (int i = 1; i <= 400 && !ref.found; ++i) {
    const double psi = top * (1.0 - i / 400.0) + 1e-6;
    const double r = residual(psi, 400);
    if ((r > 0.0) != (prev > 0.0)) {
      double a = psi, b = prev_psi;
      const bool a_positive = residual(a, 4000) > 0.0;
      for (int it = 0; it < 80; ++it) {
        const double m = 0.5 * (a + b);
        ((residual(m, 4000) > 0.0) == a_positive ? a : b) = m;
      }
      ref.found = true;
      ref.psi = 0.5 * (a + b);
    }
    prev = r;
    prev_psi = psi;
  }
  if (!ref.found) return ref;
  const double C = C_of(ref.psi), end = 0.5 * pi - ref.psi - theta;
  auto y_of = [&](double p) {
    const double c = std::cos(p);
    return (std::sqrt(c * c + 2.0 * K * C) - c) / K;
  };
  auto ds = [&](double p) {
    const double c = std::cos(p);
    return (1.0 - c / std::sqrt(c * c + 2.0 * K * C)) / K;
  };
  double lens, rc;
  lens_of(pair(R, R, D, theta), lens, rc);
  ref.neck = y_of(0.0);
  ref.force = 2.0 * pi * sigma * C - pi * rc * rc * s;
  ref.volume = 2.0 * simpson([&](double p) { return pi * std::pow(y_of(p), 2) * std::cos(p) * ds(p); },
                             0.0, end, 4000) -
               2.0 * cap(R, ref.psi) + lens;
  ref.area = 2.0 * simpson([&](double p) { return 2.0 * pi * y_of(p) * ds(p); }, 0.0, end, 4000);
  return ref;
}

// Force from the contact line on sphere i (radius r, filling angle psi): surface tension along
// the interface plus the suction on the wetted area (the overlap disc is not wetted).
double contact_line_force(double r, double psi, double theta, double s, double rc) {
  const double y = r * std::sin(psi);
  return 2.0 * pi * surface_tension * y * std::sin(psi + theta) + pi * (y * y - rc * rc) * s;
}

// A spread of geometries: equal and unequal, over-, strict and quasi-contact, two angles.
std::vector<PairGeometry> geometries() {
  std::vector<PairGeometry> out;
  for (double r2 : {20e-6, 12.5e-6}) {
    for (double gap : {-0.3e-6, 0.0, 0.5e-6}) {
      for (double angle : {0.0, 0.3}) out.push_back(pair(20e-6, r2, gap, angle));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Young-Laplace: strict contact at high suction, F -> 2 pi sigma R (eq 2)",
          "[bridge][young_laplace]") {
  const double R = 20e-6;
  const double limit = 2.0 * pi * surface_tension * R;
  double previous = 1.0;
  for (double s : {1e6, 1e7, 1e8}) {
    const BridgeState b = young_laplace_from_suction(pair(R, R, 0.0), s);
    const double error = 1.0 - b.force / limit;
    CAPTURE(s, b.psi1, error);
    // The approach is first order in the filling angle. Measured: error = 0.385-0.392 psi for
    // the exact profile (the toroidal arc gives 0.5 psi); the band 0.3-0.45 psi checks both the
    // limit and its rate.
    CHECK(error > 0.30 * b.psi1);
    CHECK(error < 0.45 * b.psi1);
    CHECK(error < previous);
    previous = error;
  }
  CHECK(previous < 4e-3);  // psi = 0.0085 at 1e8 Pa

  // Unequal spheres: 4 pi sigma R1 R2/(R1 + R2) (docs/theory/capillary_bridge.md, "Limits the model reproduces"), same first-order approach
  // (measured 0.31 max(psi1, psi2)).
  const double r1 = 15e-6, r2 = 25e-6;
  const double limit2 = 4.0 * pi * surface_tension * r1 * r2 / (r1 + r2);
  const BridgeState u = young_laplace_from_suction(pair(r1, r2, 0.0), 1e8);
  CHECK(1.0 - u.force / limit2 > 0.0);
  CHECK(1.0 - u.force / limit2 < 0.4 * std::fmax(u.psi1, u.psi2));
  CHECK(1.0 - u.force / limit2 < 5e-3);
}

TEST_CASE("Young-Laplace: equal spheres agree with the closed-form first integral",
          "[bridge][young_laplace]") {
  const double R = 20e-6;
  struct Case { double gap, theta, s; };
  for (const Case c : {Case{0.0, 0.0, 1e3}, Case{0.0, 0.0, 9e4}, Case{0.0, 0.0, 1e7},
                       Case{0.0, 0.3, 9e4}, Case{-0.3e-6, 0.0, 1e4}, Case{-0.3e-6, 0.3, 1e6},
                       Case{1e-6, 0.0, 3e4}, Case{1e-6, 0.3, 1e3}}) {
    const Reference ref = equal_sphere_reference(R, c.gap, c.theta, c.s);
    REQUIRE(ref.found);
    const PairGeometry g = pair(R, R, c.gap, c.theta);
    const BridgeState b = young_laplace_from_suction(g, c.s);
    CAPTURE(c.gap, c.theta, c.s, ref.psi, b.psi1);
    CHECK(all_finite(b));
    CHECK(rel(b.psi1, ref.psi) < 1e-9);
    CHECK(rel(b.psi2, ref.psi) < 1e-9);
    CHECK(rel(b.force, ref.force) < 1e-9);
    CHECK(rel(b.neck_radius, ref.neck) < 1e-9);
    CHECK(rel(b.volume, ref.volume) < 1e-9);
    CHECK(rel(b.interface_area, ref.area) < 1e-9);
    CHECK(rel(b.suction, c.s) < 1e-14);
    CHECK(rel(b.neck_position, g.centre_distance() / 2.0) < 1e-12);
    // s = sigma (1/rho - 1/r_n) at the neck, with rho the meridian radius there.
    CHECK(rel(surface_tension * (1.0 / b.meridian_radius - 1.0 / b.neck_radius), c.s) < 1e-10);
  }
}

TEST_CASE("Young-Laplace: swapping the spheres mirrors the bridge", "[bridge][young_laplace]") {
  for (double gap : {-0.3e-6, 0.0, 0.5e-6}) {
    for (double angle : {0.0, 0.2}) {
      for (double s : {1e4, 1e5}) {
        const PairGeometry a = pair(20e-6, 12.5e-6, gap, angle);
        const PairGeometry b = pair(12.5e-6, 20e-6, gap, angle);
        const BridgeState x = young_laplace_from_suction(a, s);
        const BridgeState y = young_laplace_from_suction(b, s);
        CAPTURE(gap, angle, s);
        // Both solves integrate the same half-profile; only the roles of the two contact events
        // swap, so agreement is at the root tolerance.
        CHECK(rel(x.volume, y.volume) < 1e-10);
        CHECK(rel(x.force, y.force) < 1e-10);
        CHECK(rel(x.interface_area, y.interface_area) < 1e-10);
        CHECK(rel(x.psi1, y.psi2) < 1e-10);
        CHECK(rel(x.psi2, y.psi1) < 1e-10);
        CHECK(rel(x.neck_position, a.centre_distance() - y.neck_position) < 1e-10);
        const BridgeState xv = young_laplace_from_volume(a, x.volume);
        const BridgeState yv = young_laplace_from_volume(b, x.volume);
        CHECK(rel(xv.suction, yv.suction) < 1e-8);
        CHECK(rel(xv.force, yv.force) < 1e-10);
      }
    }
  }
}

TEST_CASE("Young-Laplace: the volume-given solve inverts the suction-given one",
          "[bridge][young_laplace]") {
  int inverted = 0;
  for (const PairGeometry& g : geometries()) {
    for (double s : {2e3, 3e4, 3e5}) {
      BridgeState b;
      try {
        b = young_laplace_from_suction(g, s);
      } catch (const NoBridge&) {
        CHECK(g.gap > 0.0);  // only a quasi-contact has a largest suction
        continue;
      }
      const BridgeState v = young_laplace_from_volume(g, b.volume);
      CAPTURE(g.r2, g.gap, g.contact_angle, s);
      CHECK(rel(v.suction, s) < 1e-8);
      CHECK(rel(v.volume, b.volume) < 1e-8);
      CHECK(rel(v.neck_radius, b.neck_radius) < 1e-8);
      // V -> s -> V, the brief's direction.
      const BridgeState back = young_laplace_from_suction(g, v.suction);
      CHECK(rel(back.volume, b.volume) < 1e-8);
      ++inverted;
    }
  }
  CHECK(inverted >= 30);  // of 36: only quasi-contacts above their largest suction are skipped
}

TEST_CASE("Young-Laplace: a quasi-contact returns the larger of the two menisci at one suction",
          "[bridge][young_laplace]") {
  // 20 um spheres 1 um apart: the family of bridges has a largest suction (~83 kPa) and two
  // bridges below it. A small volume lies on the small-neck branch; at its suction the
  // suction-given solve must return the other, larger-volume bridge (docs/theory/capillary_bridge.md, "Where a bridge exists").
  const PairGeometry g = pair(20e-6, 20e-6, 1e-6);
  const BridgeState small = young_laplace_from_volume(g, 3e-18);
  CHECK(small.suction > 0.0);
  const BridgeState big = young_laplace_from_suction(g, small.suction);
  CHECK(big.volume > 5.0 * small.volume);
  CHECK(big.neck_radius > small.neck_radius);
  CHECK(rel(big.suction, small.suction) < 1e-15);
}

TEST_CASE("Young-Laplace: gorge force at the neck equals the force at either contact line",
          "[bridge][young_laplace]") {
  // 2 pi sigma y cos(phi) + pi y^2 s is a first integral of the Young-Laplace equation, so the
  // force evaluated at the neck (phi = 0) equals the one evaluated at each contact line, where
  // cos(phi) = sin(psi + theta) (minus pi r_c^2 s on both sides for an over-contact). This ties
  // the integrated profile to the placement of both spheres. Measured agreement ~1e-13.
  for (const PairGeometry& g : geometries()) {
    for (double s : {0.0, 1e4, 1e5, 1e7}) {
      BridgeState b;
      try {
        b = young_laplace_from_suction(g, s);
      } catch (const NoBridge&) {
        CHECK(g.gap > 0.0);
        continue;
      }
      CAPTURE(g.r2, g.gap, g.contact_angle, s);
      CHECK(all_finite(b));
      const double rc = b.overlap_radius;
      CHECK(rel(b.force, contact_line_force(g.r1, b.psi1, g.contact_angle, s, rc)) < 1e-10);
      CHECK(rel(b.force, contact_line_force(g.r2, b.psi2, g.contact_angle, s, rc)) < 1e-10);
    }
  }
}

TEST_CASE("Young-Laplace: the mean curvature is constant along the computed meridian",
          "[bridge][young_laplace]") {
  // Curvatures from the sampled positions alone, by 5-point central differences in arc length:
  // meridian curvature k_m = x' y'' - y' x'', azimuthal k_a = x'/y; eq 1 requires
  // sigma (k_m - k_a) = s everywhere. With 401 points the differencing error is ~(h/rho)^4 ~ 1e-9
  // and rounding of the stored positions (~1e-16 of x) amplified by 1/h^2 stays below ~1e-8 of
  // 1/rho_neck (measured worst 6e-10): tolerance 1e-7 of the neck's meridian curvature.
  for (const PairGeometry& g : {pair(20e-6, 20e-6, 0.0), pair(20e-6, 12.5e-6, -0.3e-6, 0.3),
                                pair(20e-6, 12.5e-6, 0.5e-6)}) {
    for (double s : {1e3, 9e4}) {
      const BridgeState b = young_laplace_from_suction(g, s);
      const auto m = young_laplace_meridian(g, b, 401);
      REQUIRE(m.size() == 401);
      // End points are the contact lines.
      CHECK(std::hypot(m.front().x, m.front().y) == Approx(g.r1).epsilon(1e-10));
      CHECK(std::hypot(m.back().x - g.centre_distance(), m.back().y) ==
            Approx(g.r2).epsilon(1e-10));
      const double h = m[1].arc_length - m[0].arc_length;
      const double scale = 1.0 / b.meridian_radius;
      double worst = 0.0, worst_integral = 0.0;
      for (std::size_t i = 2; i + 2 < m.size(); ++i) {
        auto d1 = [&](auto get) {
          return (get(m[i - 2]) - 8.0 * get(m[i - 1]) + 8.0 * get(m[i + 1]) - get(m[i + 2])) /
                 (12.0 * h);
        };
        auto d2 = [&](auto get) {
          return (-get(m[i - 2]) + 16.0 * get(m[i - 1]) - 30.0 * get(m[i]) +
                  16.0 * get(m[i + 1]) - get(m[i + 2])) /
                 (12.0 * h * h);
        };
        auto X = [](const MeridianPoint& p) { return p.x; };
        auto Y = [](const MeridianPoint& p) { return p.y; };
        const double xp = d1(X), yp = d1(Y), xpp = d2(X), ypp = d2(Y);
        const double km = xp * ypp - yp * xpp;
        const double ka = xp / m[i].y;
        worst = std::fmax(worst, std::fabs(surface_tension * (km - ka) - s) /
                                     (surface_tension * scale));
        // First integral along the whole profile, from the reported slope angle.
        const double F = 2.0 * pi * surface_tension * m[i].y * std::cos(m[i].angle) +
                         pi * (m[i].y * m[i].y - b.overlap_radius * b.overlap_radius) * s;
        worst_integral = std::fmax(worst_integral, rel(F, b.force));
      }
      CAPTURE(g.r2, g.gap, s);
      CHECK(worst < 1e-7);
      CHECK(worst_integral < 1e-10);
    }
  }
}

TEST_CASE("Young-Laplace: volume and area agree with quadrature of the sampled meridian",
          "[bridge][young_laplace]") {
  // An independent assembly of the liquid volume (docs/theory/capillary_bridge.md, "Geometry", the volume row): Simpson quadrature of
  // pi y^2 dx and 2 pi y ds over 2001 samples, minus both caps, plus the lens. Simpson's error
  // ~(h/rho)^4 ~ 1e-12 relative; the caps subtract a comparable volume (measured agreement
  // 1e-11): tolerance 1e-9.
  for (const PairGeometry& g : geometries()) {
    for (double s : {1e3, 1e5}) {
      BridgeState b;
      try {
        b = young_laplace_from_suction(g, s);
      } catch (const NoBridge&) {
        CHECK(g.gap > 0.0);
        continue;
      }
      const auto m = young_laplace_meridian(g, b, 2001);
      const double h = m[1].arc_length - m[0].arc_length;
      double vol = 0.0, area = 0.0;
      for (std::size_t i = 0; i < m.size(); ++i) {
        const double w = (i == 0 || i + 1 == m.size()) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        vol += w * pi * m[i].y * m[i].y * std::cos(m[i].angle);
        area += w * 2.0 * pi * m[i].y;
      }
      double lens, rc;
      lens_of(g, lens, rc);
      vol = vol * h / 3.0 - cap(g.r1, b.psi1) - cap(g.r2, b.psi2) + lens;
      area *= h / 3.0;
      CAPTURE(g.r2, g.gap, g.contact_angle, s);
      CHECK(rel(b.volume, vol) < 1e-9);
      CHECK(rel(b.interface_area, area) < 1e-9);
      CHECK(rel(b.overlap_radius + 1e-30, rc + 1e-30) < 1e-12);
    }
  }
}

TEST_CASE("Young-Laplace: the discretisation is converged", "[bridge][young_laplace]") {
  // Halving the RK4 step (error ~ step^4) changes every quantity by < 1e-9 relative (measured
  // <= 1.5e-11 up to 1e7 Pa).
  YoungLaplaceOptions fine;
  fine.step_fraction = 0.0015;
  for (const PairGeometry& g : {pair(20e-6, 20e-6, 0.0), pair(20e-6, 12.5e-6, -0.3e-6, 0.3)}) {
    for (double s : {1e3, 1e5, 1e7}) {
      const BridgeState a = young_laplace_from_suction(g, s);
      const BridgeState b = young_laplace_from_suction(g, s, fine);
      CAPTURE(g.r2, s);
      CHECK(rel(a.volume, b.volume) < 1e-9);
      CHECK(rel(a.force, b.force) < 1e-9);
      CHECK(rel(a.psi1, b.psi1) < 1e-9);
      CHECK(rel(a.interface_area, b.interface_area) < 1e-9);
    }
  }
}

TEST_CASE("Young-Laplace vs toroidal: force within a few percent at small filling angles",
          "[bridge][young_laplace][toroidal]") {
  // Equal 20 um spheres in contact (docs/theory/capillary_bridge.md, "Scales"). Measured: the toroidal force is low by
  // 0.28% (psi 0.027), 0.81% (0.084), 1.3% (0.15), 2.0% (0.26): about 0.08-0.11 psi; its volume
  // is low by about 0.2 psi. Bands: force 0.15 psi, volume 0.25 psi.
  const PairGeometry contact = pair(20e-6, 20e-6, 0.0);
  for (double s : {9e4, 3e5, 1e6, 1e7}) {
    const BridgeState y = young_laplace_from_suction(contact, s);
    const BridgeState t = toroidal_from_suction(contact, s);
    CAPTURE(s, y.psi1, t.force / y.force - 1.0, t.volume / y.volume - 1.0);
    CHECK(y.psi1 < 0.3);
    CHECK(t.force < y.force);
    CHECK(rel(t.force, y.force) < 0.15 * y.psi1);
    CHECK(t.volume < y.volume);
    CHECK(rel(t.volume, y.volume) < 0.25 * y.psi1);
    // The two models meet as psi -> 0: same filling angle to first order.
    CHECK(rel(t.psi1, y.psi1) < 0.1 * y.psi1);
  }
  // Over the spread of geometries, wherever both filling angles are below 0.3 rad and the
  // suction is at most half the toroidal model's largest (28 cases): measured worst 1.9% in
  // force, 4.7% in volume (2.75% and 5.6% over a wider survey with gaps up to 1 um,
  // docs/theory/young_laplace.md). Bands: 3% in force, 6% in volume.
  int compared = 0;
  for (const PairGeometry& g : geometries()) {
    const double smax = toroidal_max_suction(g);
    for (double s : {1e5, 3e5, 1e6, 1e7}) {
      if (s > 0.5 * smax) continue;
      const BridgeState y = young_laplace_from_suction(g, s);
      if (std::fmax(y.psi1, y.psi2) >= 0.3) continue;
      const BridgeState t = toroidal_from_suction(g, s);
      CAPTURE(g.r2, g.gap, g.contact_angle, s, y.psi1, y.psi2);
      CHECK(rel(t.force, y.force) < 0.03);
      CHECK(rel(t.volume, y.volume) < 0.06);
      ++compared;
    }
  }
  CHECK(compared == 28);
}

TEST_CASE("Young-Laplace: NoBridge where no bridge exists, never NaN",
          "[bridge][young_laplace]") {
  // 20 um spheres 1 um apart. Measured largest suctions: Young-Laplace ~83.1 kPa, toroidal
  // ~72.3 kPa (the exact meniscus holds more). Above both: neither model has a bridge.
  const PairGeometry g = pair(20e-6, 20e-6, 1e-6);
  CHECK_THROWS_AS(young_laplace_from_suction(g, 1e5), NoBridge);
  CHECK_THROWS_AS(toroidal_from_suction(g, 1e5), NoBridge);
  CHECK_THROWS_AS(young_laplace_from_suction(g, 1e7), NoBridge);
  // Between the two: only the exact profile holds the water.
  CHECK_THROWS_AS(toroidal_from_suction(g, 7.8e4), NoBridge);
  const BridgeState b = young_laplace_from_suction(g, 7.8e4);
  CHECK(all_finite(b));
  CHECK(b.volume > 0.0);
  // Strict and over-contacts hold any suction (finite force as s -> infinity, Figure 4).
  CHECK(all_finite(young_laplace_from_suction(pair(20e-6, 20e-6, 0.0), 1e9)));
  CHECK(all_finite(young_laplace_from_suction(pair(20e-6, 20e-6, -0.2e-6), 1e9)));

  // Volumes: none, negative, below the smallest bridge of the gap, beyond the supported range.
  CHECK_THROWS_AS(young_laplace_from_volume(g, 0.0), NoBridge);
  CHECK_THROWS_AS(young_laplace_from_volume(g, -1e-18), NoBridge);
  CHECK_THROWS_AS(young_laplace_from_volume(g, 1e-19), NoBridge);
  CHECK_THROWS_AS(young_laplace_from_volume(pair(20e-6, 20e-6, 0.0), 1e-13), NoBridge);

  // Inadmissible input is a programming error, not a missing bridge.
  CHECK_THROWS_AS(young_laplace_from_suction(pair(-1e-6, 20e-6, 0.0), 1e4), std::invalid_argument);
  CHECK_THROWS_AS(young_laplace_from_suction(pair(20e-6, 20e-6, 0.0, 1.6), 1e4),
                  std::invalid_argument);
  CHECK_THROWS_AS(young_laplace_from_suction(pair(20e-6, 20e-6, 0.0), std::nan("")),
                  std::invalid_argument);
  CHECK_THROWS_AS(young_laplace_from_volume(pair(20e-6, 20e-6, 0.0), INFINITY),
                  std::invalid_argument);
}
