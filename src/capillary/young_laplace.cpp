// Exact axisymmetric Young-Laplace liquid bridge between two spheres (paper eqs 1 and 18). Theory and verification: docs/theory/young_laplace.md.
//
// Method, in brief (each step is explained where it is coded):
//  1. Lengths are scaled by L = min(r1, r2) so that every tolerance below is relative.
//  2. A bridge is fixed by its neck radius r_n and curvature k = s/sigma. The meridian through
//     the neck (x0, r_n, phi = 0) is symmetric about it, so one half-profile, integrated with
//     fixed-step RK4 from the neck, meets both spheres: at the arc length where
//     y = r_i cos(theta + phi) a sphere of radius r_i can touch the profile at the contact angle,
//     its centre lying D_i = X + r_i sin(theta + phi) from the neck along the axis.
//  3. The bridge exists where D_1 + D_2 = r1 + r2 + gap: one scalar equation G(r_n, k) = 0.
//     Given the suction, it is solved for r_n (the physical, larger-volume root is the one where
//     G falls through zero as r_n grows); given the volume, the family r_n -> k(r_n) is followed
//     and V(r_n) = V solved for r_n. Both are bracketed Brent iterations, seeded with the
//     toroidal model written in the same neck variables (closed form), and every bracket is
//     verified on the exact G, so the branch is chosen by the criterion, not by the seed.
#include "wetgrain/capillary/young_laplace.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace wetgrain::capillary {
namespace {

// Work budget of one public solve: the nested searches of a hard geometry (a large contact angle
// on an over-contact, say) could otherwise run for minutes. Past the budget the solve ends with
// NoBridge saying so, never with a hang. Checked every 4096 integration steps.
constexpr double kWallBudgetSeconds = 5.0;
thread_local std::chrono::steady_clock::time_point solve_started;
thread_local unsigned long steps_taken = 0;
struct BudgetScope {
  BudgetScope() {
    solve_started = std::chrono::steady_clock::now();
    steps_taken = 0;
  }
};
void spend_step() {
  if ((++steps_taken & 4095u) != 0u) return;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_started).count();
  if (seconds > kWallBudgetSeconds) {
    throw NoBridge("Young-Laplace solver: no converged profile within its " + std::to_string(static_cast<int>(kWallBudgetSeconds)) +
                   " s budget (this geometry is outside its reliable range)");
  }
}

using constants::pi;

std::string num(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Geometry in units of L.

struct Geometry {
  double L = 1.0;          // length unit [m]
  double sigma = 0.0;      // [N/m]
  double r[2] = {1.0, 1.0};
  double d = 2.0;          // centre distance
  double cos_t = 1.0, sin_t = 0.0;
  double rc = 0.0;         // overlap disc radius (gap < 0)
  double lens = 0.0;       // overlap lens volume (gap < 0)
  bool overlap = false;    // gap < 0
  double a_plane = 0.0;    // x of the overlap plane (gap < 0)
  double rn_max = 1.0;     // neck radius at which the neck reaches a contact line
};

// Volume of a spherical cap of radius r and height h.
double cap_volume_h(double r, double h) { return pi * h * h * (3.0 * r - h) / 3.0; }

Geometry make_geometry(const PairGeometry& pg) {
  pg.validate();  // std::invalid_argument naming the field (bridge.cpp)
  Geometry g;
  g.L = std::min(pg.r1, pg.r2);
  g.sigma = pg.surface_tension;
  g.r[0] = pg.r1 / g.L;
  g.r[1] = pg.r2 / g.L;
  g.d = pg.centre_distance() / g.L;
  g.cos_t = std::cos(pg.contact_angle);
  g.sin_t = std::sin(pg.contact_angle);
  if (pg.gap < 0.0) {
    // Plane of the overlap circle, a from sphere 1's centre; the lens is the two caps beyond it.
    const double a = (g.d * g.d + g.r[0] * g.r[0] - g.r[1] * g.r[1]) / (2.0 * g.d);
    g.rc = std::sqrt(std::max(0.0, g.r[0] * g.r[0] - a * a));
    g.overlap = true;
    g.a_plane = a;
    g.lens = cap_volume_h(g.r[0], g.r[0] - a) + cap_volume_h(g.r[1], g.r[1] - (g.d - a));
  }
  // At r_n = r_i cos(theta) the contact condition y = r_i cos(theta + phi) holds at the neck
  // itself (psi_i + theta = pi/2): larger necks would lie outside the liquid, beyond the
  // supported range (young_laplace.hpp).
  g.rn_max = std::min(g.r[0], g.r[1]) * g.cos_t;
  return g;
}

// ---------------------------------------------------------------------------------------------
// Half-profile integration.
//
// State: position (x, y) relative to the neck, unit tangent (c, s) = (cos phi, sin phi), the
// interface area  int 2 pi y ds, and for each side i the liquid volume relative to sphere i
// continued through the neck plane,
//   w_i = int pi (y^2 - [r_i^2 - (D_i - x)^2]) dx,
// with D_i the axial distance from the neck to sphere i's centre (known from a first shot at the
// same neck and curvature; zero, and w_i unused, while solving). The integrand is the liquid's
// cross-section and vanishes at the contact line, so the volume of a small bridge is not the
// difference of two large solids of revolution (which loses ~1e-6 of it in an over-contact at
// high suction). Carrying the tangent instead of phi keeps trigonometric functions out of the
// right-hand side (a solve is a few hundred integrations). phi' = k + c/y is the Young-Laplace
// equation (eq 1) for a surface of revolution: meridian curvature minus azimuthal curvature
// cos(phi)/y equals k = s/sigma.

struct State {
  double x, y, c, s, w1, w2, area;
};

struct Params {
  double k;      // s/sigma
  double r1sq, r2sq, D1, D2;
};

// W: whether the volume quadratures w_i are wanted (only in the final pass; skipping them
// makes the solving shots about a third cheaper).
template <bool W>
State rhs(const State& q, const Params& p) {
  const double phidot = p.k + q.c / q.y;
  State f{q.c, q.s, -q.s * phidot, q.c * phidot, 0.0, 0.0, 2.0 * pi * q.y};
  if constexpr (W) {
    const double y2 = q.y * q.y;
    const double a1 = p.D1 - q.x, a2 = p.D2 - q.x;
    f.w1 = pi * (y2 - p.r1sq + a1 * a1) * q.c;
    f.w2 = pi * (y2 - p.r2sq + a2 * a2) * q.c;
  }
  return f;
}

template <bool W>
State add(const State& q, double h, const State& f) {
  State r{q.x + h * f.x, q.y + h * f.y, q.c + h * f.c, q.s + h * f.s, q.w1, q.w2,
          q.area + h * f.area};
  if constexpr (W) {
    r.w1 += h * f.w1;
    r.w2 += h * f.w2;
  }
  return r;
}

template <bool W>
State rk4_step(const State& q, double h, const Params& p) {
  const State k1 = rhs<W>(q, p);
  const State k2 = rhs<W>(add<W>(q, 0.5 * h, k1), p);
  const State k3 = rhs<W>(add<W>(q, 0.5 * h, k2), p);
  const State k4 = rhs<W>(add<W>(q, h, k3), p);
  const double w = h / 6.0;
  State r{q.x + w * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
          q.y + w * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y),
          q.c + w * (k1.c + 2.0 * k2.c + 2.0 * k3.c + k4.c),
          q.s + w * (k1.s + 2.0 * k2.s + 2.0 * k3.s + k4.s),
          q.w1,
          q.w2,
          q.area + w * (k1.area + 2.0 * k2.area + 2.0 * k3.area + k4.area)};
  if constexpr (W) {
    r.w1 += w * (k1.w1 + 2.0 * k2.w1 + 2.0 * k3.w1 + k4.w1);
    r.w2 += w * (k1.w2 + 2.0 * k2.w2 + 2.0 * k3.w2 + k4.w2);
  }
  return r;
}

// Contact condition for sphere i: e = y - r_i cos(theta + phi). It is negative at the neck
// (r_n < r_i cos theta) and rises monotonically while 0 < phi < pi/2 - theta; its zero is the
// point where sphere i meets the profile at the contact angle.
double contact_function(const Geometry& g, int i, const State& q) {
  return q.y - g.r[i] * (g.cos_t * q.c - g.sin_t * q.s);
}

struct Contact {
  bool found = false;
  double t = 0.0;  // arc length from the neck
  State q{};
};

struct Shot {
  bool ok = false;
  Contact at[2];
};

struct Stops {
  const std::vector<double>* t = nullptr;  // increasing arc lengths at which to record the state
  std::vector<State>* states = nullptr;
  std::vector<std::pair<double, State>>* trace = nullptr;  // every step point, if wanted
};

// Locate the zero of the contact function inside the step [q, q + h]. The state inside the
// step is the RK4 step of length tau from q: it has the same O(tau^5) local error as a full
// step, so the contact point is as accurate as the profile. Newton (derivative of e along the
// flow), safeguarded by the bracket [0, h].
template <bool W>
Contact locate_contact(const Geometry& g, int i, const State& q, double t, double h,
                       const Params& p, double e0, double e1) {
  double a = 0.0, b = h;
  double tau = h * (-e0) / (e1 - e0);
  State qt = rk4_step<W>(q, tau, p);
  for (int it = 0; it < 40; ++it) {
    const double e = contact_function(g, i, qt);
    if (e < 0.0) a = tau; else b = tau;
    const double phidot = p.k + qt.c / qt.y;
    const double de = qt.s + g.r[i] * (g.cos_t * qt.s + g.sin_t * qt.c) * phidot;
    double next = tau - e / de;
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    const bool done = std::abs(next - tau) <= 1e-15 * h;
    tau = next;
    qt = rk4_step<W>(q, tau, p);
    if (done || b - a <= 1e-15 * h) break;
  }
  return {true, t + tau, qt};
}

// Integrate the half-profile of neck radius rn and curvature k until both contact lines are
// found (and every requested stop recorded). Fails (ok = false) if a contact condition already
// holds at the neck, or if the profile turns back towards the axis before meeting a sphere: the
// bridge would then bulge, with psi_i + theta > pi/2, outside the supported range.
template <bool W>
Shot shoot_impl(const Geometry& g, double rn, double k, double frac, Stops stops,
                const double* D) {
  Shot shot;
  const Params par{k, g.r[0] * g.r[0], g.r[1] * g.r[1], D ? D[0] : 0.0, D ? D[1] : 0.0};
  State q{0.0, rn, 1.0, 0.0, 0.0, 0.0, 0.0};
  double t = 0.0;
  double e[2];
  for (int i = 0; i < 2; ++i) {
    e[i] = contact_function(g, i, q);
    if (!(e[i] < 0.0)) return shot;
  }
  if (!(k + 1.0 / rn > 0.0)) return shot;  // the neck must be a minimum of y (phi' > 0)
  if (k < 0.0) {
    // Positive water pressure: the profile is an unduloid, y cos(phi) + k y^2/2 = C (first
    // integral) oscillating between r_n and the bulge y_b = -2/k - r_n, with cos(phi) >=
    // sqrt(2 C |k|) on the way. If even y_b stays below r_i cos(theta + phi_max) for both spheres,
    // no contact can occur before the profile turns back: fail without integrating.
    const double C = rn + 0.5 * k * rn * rn;
    const double y_bulge = -2.0 / k - rn;
    const double cmin = std::min(1.0, std::sqrt(2.0 * C * (-k)));
    const double cos_reach = g.cos_t * cmin - g.sin_t * std::sqrt(1.0 - cmin * cmin);
    if (y_bulge < (1.0 - 1e-9) * std::min(g.r[0], g.r[1]) * cos_reach) return shot;
  }
  std::size_t next = 0;
  const std::size_t nstops = stops.t ? stops.t->size() : 0;
  while (next < nstops && (*stops.t)[next] <= 0.0) {
    stops.states->push_back(q);
    ++next;
  }
  const double t_max = 10.0 * g.d;
  const long max_steps = static_cast<long>(50.0 / frac) + 100000;
  for (long n = 0; n < max_steps; ++n) {
    // Step on the local length scale: the azimuthal radius y and the meridian radius 1/|phi'|.
    const double phidot = k + q.c / q.y;
    double h = frac * std::min(q.y, 1.0 / std::abs(phidot));
    bool land = false;
    if (next < nstops && (*stops.t)[next] - t <= h) {
      h = (*stops.t)[next] - t;
      land = true;
    }
    spend_step();
    const State qn = rk4_step<W>(q, h, par);
    for (int i = 0; i < 2; ++i) {
      if (shot.at[i].found) continue;
      const double en = contact_function(g, i, qn);
      if (en >= 0.0) shot.at[i] = locate_contact<W>(g, i, q, t, h, par, e[i], en);
      e[i] = en;
    }
    q = qn;
    t = land ? (*stops.t)[next] : t + h;
    if (land) {
      stops.states->push_back(q);
      ++next;
    }
    if (stops.trace) stops.trace->emplace_back(t, q);
    if (shot.at[0].found && shot.at[1].found && next == nstops) {
      shot.ok = true;
      return shot;
    }
    const bool turned_back = q.s <= 0.0 && !(shot.at[0].found && shot.at[1].found);
    if (turned_back || q.y <= 0.0 || t > t_max) return shot;
  }
  return shot;
}

Shot shoot(const Geometry& g, double rn, double k, double frac, Stops stops = {},
           const double* D = nullptr) {
  return D ? shoot_impl<true>(g, rn, k, frac, stops, D)
           : shoot_impl<false>(g, rn, k, frac, stops, D);
}

// What a successful shot means geometrically.
struct Placed {
  double D[2];       // axial distance from the neck to sphere i's centre
  double cos_psi[2];
  double sin_psi[2];
  double G;          // D_1 + D_2 - d: zero for a bridge
};

Placed place(const Geometry& g, const Shot& shot) {
  Placed p{};
  for (int i = 0; i < 2; ++i) {
    const State& q = shot.at[i].q;
    // psi_i = pi/2 - theta - phi_i (the interface leaves sphere i at the contact angle).
    p.cos_psi[i] = g.sin_t * q.c + g.cos_t * q.s;
    p.sin_psi[i] = g.cos_t * q.c - g.sin_t * q.s;
    p.D[i] = q.x + g.r[i] * p.cos_psi[i];
  }
  p.G = p.D[0] + p.D[1] - g.d;
  return p;
}

// Cap of sphere r cut at filling angle psi, from cos/sin of psi; 1 - cos psi is evaluated as
// sin^2/(1 + cos) to keep small caps accurate.
double cap_volume(double r, double cos_psi, double sin_psi) {
  const double omc = cos_psi > 0.0 ? sin_psi * sin_psi / (1.0 + cos_psi) : 1.0 - cos_psi;
  return cap_volume_h(r, r * omc);
}

// Liquid volume (docs/theory/young_laplace.md, "Volume": revolution solid under the meridian
// between the contact lines, minus both caps, plus the overlap lens), from a shot made with D = placed.D:
//   V = w_1 + w_2 + C,
// where w_i measures the liquid against sphere i continued up to the neck plane x0 (State) and C
// corrects that continuation for the solid actually present between x0 and the poles (or the
// overlap plane). With e_1(x) = r1^2 - x^2 and e_2(x) = r2^2 - (d - x)^2 (squared radii of the
// continued spheres):
//   gap >= 0:  C = pi [ int_{r1}^{x0} e_1 dx - int_{d-r2}^{x0} e_2 dx ],
//   gap <  0:  C = pi int_{a}^{x0} (e_1 - e_2) dx = -pi d (x0 - a)^2   (a: overlap plane),
// both integrals over short intervals, in variables that vanish at their lower ends.
double liquid_volume(const Geometry& g, const Shot& shot, double x0) {
  double C;
  if (g.overlap) {
    C = -pi * g.d * (x0 - g.a_plane) * (x0 - g.a_plane);
  } else {
    const double u = x0 - g.r[0];            // e_1 = -u (u + 2 r1)
    const double w = x0 - (g.d - g.r[1]);    // e_2 = w (2 r2 - w)
    C = pi * (-(u * u * u / 3.0 + g.r[0] * u * u) - (g.r[1] * w * w - w * w * w / 3.0));
  }
  return shot.at[0].q.w1 + shot.at[1].q.w2 + C;
}

// G of the bridge candidate (rn, k); false if the shot fails (no profile meets the spheres
// within the supported range).
bool try_G(const Geometry& g, double rn, double k, double frac, double& G) {
  // Every trial profile counts against the solve's budget, so that no search can loop forever,
  // and a non-finite trial (a search that ran off its range) is a failed shot.
  for (int tick = 0; tick < 4096; ++tick) spend_step();
  if (!std::isfinite(rn) || !std::isfinite(k) || !(rn > 0.0)) return false;
  const Shot shot = shoot(g, rn, k, frac);
  if (!shot.ok) return false;
  G = place(g, shot).G;
  return true;
}

// G for bracketing, where a failed shot counts as positive: the profile never meets the spheres
// at the contact angle, which is where the spheres would have to be infinitely far apart
// (D -> infinity); a positive value of the order of the geometry keeps the sign of G right.
double shot_G(const Geometry& g, double rn, double k, double frac) {
  double G;
  return try_G(g, rn, k, frac, G) ? G : g.d;
}

// ---------------------------------------------------------------------------------------------
// Toroidal model in neck variables, used only to seed the brackets. A circular meridian of
// radius rho through the neck has its centre C = (x0, r_n + rho); sphere i touches it at the
// contact angle when |C - O_i|^2 = r_i^2 + rho^2 + 2 r_i rho cos(theta) (toroidal_bridge.hpp),
// i.e. at axial distance D_i = sqrt(r_i^2 - r_n^2 + 2 rho (r_i cos theta - r_n)).

double toroidal_D(const Geometry& g, int i, double rn, double rho) {
  return std::sqrt(std::max(0.0, g.r[i] * g.r[i] - rn * rn +
                                     2.0 * rho * (g.r[i] * g.cos_t - rn)));
}

// Toroidal G at fixed curvature k (rho = 1/(k + 1/rn)).
double toroidal_G(const Geometry& g, double rn, double k) {
  const double u = k + 1.0 / rn;
  if (!(u > 0.0)) return g.d;
  const double rho = 1.0 / u;
  return toroidal_D(g, 0, rn, rho) + toroidal_D(g, 1, rn, rho) - g.d;
}

// Toroidal rho at fixed neck: sum_i D_i(rho) = d. The left side is increasing and concave in
// rho, so Newton from rho = 0 climbs monotonically to the root.
double toroidal_rho(const Geometry& g, double rn) {
  double rho = 0.0;
  for (int it = 0; it < 200; ++it) {
    double f = -g.d, df = 0.0;
    for (int i = 0; i < 2; ++i) {
      const double Di = std::max(toroidal_D(g, i, rn, rho), 1e-300);
      f += Di;
      df += (g.r[i] * g.cos_t - rn) / Di;
    }
    if (!(df > 0.0)) break;
    const double step = -f / df;
    rho += step;
    if (std::abs(step) <= 1e-15 * rho) break;
  }
  return std::max(rho, 1e-12 * rn);
}

// Toroidal volume at fixed neck (the revolution solid of the arc, closed form, minus caps plus
// lens), to seed the volume-given solve.
double toroidal_volume(const Geometry& g, double rn) {
  const double rho = toroidal_rho(g, rn);
  const double yc = rn + rho;
  double v = g.lens;
  for (int i = 0; i < 2; ++i) {
    const double Di = toroidal_D(g, i, rn, rho);
    const double beta = std::atan2(rho * g.sin_t, g.r[i] + rho * g.cos_t);
    const double psi = std::atan2(yc, Di) - beta;
    const double theta = std::atan2(g.sin_t, g.cos_t);
    const double a = std::clamp(rho * std::cos(psi + theta), 0.0, rho);
    // int_0^a pi (yc - sqrt(rho^2 - u^2))^2 du
    v += pi * ((yc * yc + rho * rho) * a - a * a * a / 3.0 -
               yc * (a * std::sqrt(rho * rho - a * a) + rho * rho * std::asin(a / rho)));
    v -= cap_volume(g.r[i], std::cos(psi), std::sin(psi));
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Scalar root finding and maximisation.

// Brent's method on [a, b] with f(a) f(b) < 0: inverse quadratic or secant steps when they stay
// well inside the bracket and shrink it fast enough, bisection otherwise, and never a step
// shorter than the tolerance (which collapses the bracket once the root is resolved). Returns
// the best estimate, to within xtol (plus a few ulps).
template <class F>
double brent(F&& f, double a, double b, double fa, double fb, double xtol) {
  double c = b, fc = fb, d = b - a, e = d;
  for (int it = 0; it < 200; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {  // keep the root between b and c
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {  // b is the best estimate
      a = b; b = c; c = a;
      fa = fb; fb = fc; fc = fa;
    }
    const double tol = 4.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * xtol;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) return b;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q;
      const double sr = fb / fa;
      if (a == c) {  // secant
        p = 2.0 * m * sr;
        q = 1.0 - sr;
      } else {       // inverse quadratic interpolation through a, b, c
        const double qa = fa / fc, rb = fb / fc;
        p = sr * (2.0 * m * qa * (qa - rb) - (b - a) * (rb - 1.0));
        q = (qa - 1.0) * (rb - 1.0) * (sr - 1.0);
      }
      if (p > 0.0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = e = m;
      }
    } else {
      d = e = m;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

// Golden-section search for a point where f > 0 inside [a, b], assuming f unimodal there.
// Returns the best point found; stops early at the first positive value (a bracket is all the
// caller needs).
template <class F>
std::pair<double, double> golden_positive(F&& f, double a, double b, double xtol) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = f(x1), f2 = f(x2);
  while (f1 <= 0.0 && f2 <= 0.0 && b - a > xtol) {
    if (f1 > f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = f(x2);
    }
  }
  return f1 > f2 ? std::make_pair(x1, f1) : std::make_pair(x2, f2);
}

// Tolerances (dimensionless, lengths in units of L = min(r1, r2)):
// the neck variable z = ln(r_n - r_c) is resolved to 1e-13 (relative 1e-13 in the neck radius),
// far below the ~1e-11 discretisation error, and a converged root must satisfy |G| < 1e-8
// (a jump of G, where a shot fails, is O(1)).
constexpr double kZTol = 1e-13;
constexpr double kRootG = 1e-8;

// ---------------------------------------------------------------------------------------------
// The bridge at (rn, k), in SI units, with the checks that make it a valid bridge.

BridgeState assemble(const Geometry& g, double rn, double k, double frac) {
  const Shot shot = shoot(g, rn, k, frac);
  if (!shot.ok)
    throw NoBridge("young_laplace: the profile does not meet both spheres with the neck inside "
                   "the liquid (psi + theta_c would exceed pi/2)");
  const Placed p = place(g, shot);
  if (!(std::abs(p.G) < kRootG))
    throw NoBridge("young_laplace: no equilibrium profile (the contact conditions cannot both be "
                   "met; residual " + num(p.G) + ")");
  const double x0 = p.D[0];
  // The contact line on each sphere must lie outside the other one (over-contact).
  const double cx[2] = {x0 - shot.at[0].q.x, x0 + shot.at[1].q.x};
  const double cy[2] = {shot.at[0].q.y, shot.at[1].q.y};
  const double ox[2] = {0.0, g.d};
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    const double dist = std::hypot(cx[i] - ox[j], cy[i]);
    if (dist < g.r[j] * (1.0 - 1e-12))
      throw NoBridge("young_laplace: the contact line on sphere " + std::to_string(i + 1) +
                     " would lie inside sphere " + std::to_string(j + 1));
  }
  BridgeState b;
  const double L = g.L;
  b.suction = g.sigma * k / L;
  b.neck_radius = rn * L;
  b.overlap_radius = g.rc * L;
  b.neck_position = x0 * L;
  b.meridian_radius = L / (k + 1.0 / rn);
  b.psi1 = std::atan2(p.sin_psi[0], p.cos_psi[0]);
  b.psi2 = std::atan2(p.sin_psi[1], p.cos_psi[1]);
  std::vector<std::pair<double, State>> trace;
  trace.reserve(4096);
  const Shot with_volume = shoot(g, rn, k, frac, Stops{nullptr, nullptr, &trace}, p.D);
  if (!with_volume.ok) throw std::logic_error("young_laplace: repeated integration failed");
  // The liquid must lie outside both solids: no step point of either half-profile inside a
  // sphere (the tolerance admits the contact lines themselves).
  for (const auto& [t, q] : trace) {
    for (int side = 0; side < 2; ++side) {
      if (t > with_volume.at[side].t) continue;
      const double x = side == 0 ? x0 - q.x : x0 + q.x;
      for (int i = 0; i < 2; ++i) {
        const double dx = x - ox[i];
        if (dx * dx + q.y * q.y < g.r[i] * g.r[i] * (1.0 - 1e-9))
          throw NoBridge("young_laplace: the equilibrium profile would cut through sphere " +
                         std::to_string(i + 1));
      }
    }
  }
  b.volume = liquid_volume(g, with_volume, x0) * L * L * L;
  b.interface_area = (shot.at[0].q.area + shot.at[1].q.area) * L * L;
  // Gorge method at the neck (eq 18, gauge air pressure).
  b.force = 2.0 * pi * g.sigma * b.neck_radius +
            pi * (b.neck_radius * b.neck_radius - b.overlap_radius * b.overlap_radius) *
                b.suction;
  if (!(b.volume > 0.0))
    throw NoBridge("young_laplace: the computed bridge has no positive volume");
  return b;
}

// ---------------------------------------------------------------------------------------------
// Suction given: G(r_n; k) = 0 for r_n in (r_c, r_n,max). G > 0 exactly where the bridge of neck
// r_n would need a curvature above k; the physical (larger-volume) root is where G falls through
// zero as r_n grows. On a quasi-contact G < 0 at both ends with a single maximum: no root above
// the largest suction the gap holds.

BridgeState solve_suction(const Geometry& g, double k, double frac) {
  double rn_hi = g.rn_max;
  if (k < 0.0) rn_hi = std::min(rn_hi, -1.0 / k);  // the neck must be concave (phi' > 0)
  const double span = rn_hi - g.rc;
  if (!(span > 0.0))
    throw NoBridge("young_laplace_from_suction: no bridge (no admissible neck radius)");
  // z = ln(r_n - r_c): resolves small necks (high suction) and necks just above the overlap
  // disc. The bottom, r_n - r_c = 1e-9 of the range, lies beyond a suction of 1e9 sigma/L
  // (4e12 Pa for 20 um grains), beyond any use.
  const double z_top = std::log(span) + std::log1p(-1e-9);
  const double z_bot = std::log(span) + std::log(1e-9);
  auto rn_of = [&](double z) { return g.rc + std::exp(z); };
  auto f = [&](double z) { return shot_G(g, rn_of(z), k, frac); };

  // Seed: the toroidal root with the same criterion (cheap closed form, downward scan).
  double z0 = 0.5 * (z_top + z_bot);
  {
    const int n = 400;
    double best = -std::numeric_limits<double>::infinity(), zbest = z0;
    bool seen_negative = false;
    double zprev = z_top, fprev = toroidal_G(g, rn_of(z_top), k);
    for (int j = 0; j <= n; ++j) {
      const double z = z_top + (z_bot - z_top) * j / n;
      const double fz = toroidal_G(g, rn_of(z), k);
      if (fz > best) { best = fz; zbest = z; }
      if (fz < 0.0) seen_negative = true;
      if (seen_negative && fz > 0.0 && fprev < 0.0) {
        double a = z, b = zprev;  // f(a) > 0 > f(b)
        for (int it = 0; it < 60; ++it) {
          const double m = 0.5 * (a + b);
          (toroidal_G(g, rn_of(m), k) > 0.0 ? a : b) = m;
        }
        zbest = 0.5 * (a + b);
        break;
      }
      zprev = z;
      fprev = fz;
    }
    z0 = zbest;
  }
  z0 = std::clamp(z0, z_bot, z_top);

  const std::string too_high = "young_laplace_from_suction: no bridge at suction " +
                               num(g.sigma * k / g.L) +
                               " Pa: above the largest this gap can hold";
  const std::string too_big = "young_laplace_from_suction: at suction " +
                              num(g.sigma * k / g.L) +
                              " Pa the bridge would reach psi + theta_c = pi/2 (outside the "
                              "supported range)";
  // Bracket [zp, zn] with f(zp) > 0 > f(zn), zp < zn.
  double zp = 0.0, fp = 0.0, zn = 0.0, fn = 0.0;
  auto march_up = [&](double z, double fz) {  // from f(z) > 0 upwards to the descending root
    double step = 0.01;
    for (;;) {
      const double znext = std::min(z_top, z + step);
      const double fnext = f(znext);
      if (fnext < 0.0) {
        zp = z; fp = fz; zn = znext; fn = fnext;
        return;
      }
      if (znext >= z_top) throw NoBridge(too_big);
      z = znext;
      fz = fnext;
      step *= 2.0;
    }
  };
  // From f(z) <= 0 in direction dir, until f > 0 or a maximum of the (negative) f is passed.
  auto march_negative = [&](double z, double fz, double dir) {
    double step = 0.01;
    double zb = z, fb = fz;  // the point before z
    bool have_before = false;
    for (;;) {
      const double znext = std::clamp(z + dir * step, z_bot, z_top);
      const double fnext = f(znext);
      if (fnext > 0.0) {
        if (dir < 0.0) { zp = znext; fp = fnext; zn = z; fn = fz; return; }
        march_up(znext, fnext);
        return;
      }
      if (have_before && fz > fnext && fz > fb) {
        // Maximum between znext and zb: look for a positive value there.
        const auto [zm, fm] = golden_positive(f, std::min(znext, zb), std::max(znext, zb), 1e-10);
        if (!(fm > 0.0)) throw NoBridge(too_high);
        march_up(zm, fm);
        return;
      }
      if (znext <= z_bot || znext >= z_top) throw NoBridge(too_high);
      zb = z; fb = fz; have_before = true;
      z = znext; fz = fnext;
      step *= 2.0;
    }
  };

  const double f0 = f(z0);
  if (f0 > 0.0) {
    march_up(z0, f0);
  } else {
    // Which way does f grow? Towards the positive region (or its maximum).
    const double dz = 0.01;
    const double zu = std::min(z_top, z0 + dz), fu = f(zu);
    if (fu > 0.0) {
      march_up(zu, fu);
    } else {
      const double zd = std::max(z_bot, z0 - dz), fd = f(zd);
      if (fd > 0.0) {
        zp = zd; fp = fd; zn = z0; fn = f0;
      } else if (fd >= fu) {
        march_negative(zd, fd, -1.0);
      } else {
        march_negative(zu, fu, +1.0);
      }
    }
  }
  const double z = brent(f, zp, zn, fp, fn, kZTol);
  return assemble(g, rn_of(z), k, frac);
}

// ---------------------------------------------------------------------------------------------
// Volume given: the family of bridges of this geometry, parameterised by the neck radius.

struct Family {
  const Geometry& g;
  double frac;
  double u_ratio = 1.0;  // exact / toroidal neck curvature at the last solve: a better seed

  // The curvature k of the bridge of neck rn, or false if none within the supported range.
  // G(rn, u) falls with the neck curvature u = k + 1/rn > 0 (a tighter meridian brings the
  // spheres closer), from +(shot fails) as u -> 0 to sum sqrt(r_i^2 - rn^2) - d < 0 as u -> inf.
  bool curvature(double rn, double& k) {
    for (int tick = 0; tick < 4096; ++tick) spend_step();  // every search step counts
    if (!std::isfinite(rn) || !(rn > 0.0)) return false;  // a search past the family's range
    const double u_seed = u_ratio / toroidal_rho(g, rn);
    // G as a function of w = ln u; `ok` false where the shot fails (counted as G > 0).
    auto eval = [&](double w, bool& ok) {
      double G = 0.0;
      ok = try_G(g, rn, std::exp(w) - 1.0 / rn, frac, G);
      return ok ? G : g.d;
    };
    bool ok0, ok1;
    double w0 = std::log(u_seed), f0 = eval(w0, ok0);
    double step = 0.02, w1 = w0, f1 = f0;
    ok1 = ok0;
    const double w_seed = w0;
    while ((f1 > 0.0) == (f0 > 0.0)) {
      w0 = w1;
      f0 = f1;
      ok0 = ok1;
      w1 = w0 + (f0 > 0.0 ? step : -step);
      if (std::abs(w1 - w_seed) > 40.0) return false;  // curvature e^{+-40} off the seed
      f1 = eval(w1, ok1);
      step *= 2.0;
    }
    // Order the bracket: wp (G > 0 or failed shot) below wn (G < 0).
    double wp = w0, fp = f0, wn = w1, fn = f1;
    bool okp = ok0;
    if (f0 < 0.0) {
      std::swap(wp, wn);
      std::swap(fp, fn);
      okp = ok1;
    }
    // Where the positive end is a failed shot, G may jump from "no profile" straight to
    // negative values (the family ends): bisect until a successful shot with G > 0 is found,
    // or the bracket has shrunk to nothing (no bridge of this neck radius).
    while (!okp) {
      if (!(wn - wp >= 1e-7)) return false;  // also when a bound is not finite
      const double wm = 0.5 * (wp + wn);
      bool okm;
      const double fm = eval(wm, okm);
      if (!okm || fm > 0.0) {
        wp = wm;
        fp = fm;
        okp = okm;
      } else {
        wn = wm;
        fn = fm;
      }
    }
    const double w = brent([&](double x) { bool ok; return eval(x, ok); }, wp, wn, fp, fn, kZTol);
    bool okw;
    if (!(std::abs(eval(w, okw)) < kRootG) || !okw) return false;
    const double u = std::exp(w);
    u_ratio = u / u_seed * u_ratio;
    k = u - 1.0 / rn;
    return true;
  }

  bool volume(double rn, double& v, double& k) {
    if (!curvature(rn, k)) return false;
    const Shot shot = shoot(g, rn, k, frac);
    if (!shot.ok) return false;
    const Placed p = place(g, shot);
    const Shot with_volume = shoot(g, rn, k, frac, Stops{}, p.D);
    if (!with_volume.ok) return false;
    v = liquid_volume(g, with_volume, p.D[0]);
    return v > 0.0;
  }
};

BridgeState solve_volume(const Geometry& g, double volume, double frac) {
  const double V = volume / (g.L * g.L * g.L);
  const double span = g.rn_max - g.rc;
  const double z_top = std::log(span) + std::log1p(-1e-9);
  const double z_bot = std::log(span) + std::log(1e-6);
  auto rn_of = [&](double z) { return g.rc + std::exp(z); };

  // Seed from the toroidal volume (monotone in the neck radius): bisection on z.
  double z0;
  {
    double a = z_bot, b = z_top;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (a + b);
      (toroidal_volume(g, rn_of(m)) < V ? a : b) = m;
    }
    z0 = std::clamp(0.5 * (a + b), z_bot + 0.05, z_top - 0.05);
  }

  Family fam{g, frac};
  const std::string too_small =
      "young_laplace_from_volume: volume " + num(volume) +
      " m^3 is below the smallest bridge this gap can hold with a neck at its middle (smaller "
      "ones pinch off or would need a central bulge, outside the supported range)";
  const std::string too_big = "young_laplace_from_volume: volume " + num(volume) +
                              " m^3 would need psi + theta_c >= pi/2 (outside the supported range)";
  // ln(V(z)/V), increasing in z; false where the family has no bridge of that neck radius.
  auto eval = [&](double z, double& fz) {
    double v, k;
    if (!fam.volume(rn_of(z), v, k)) return false;
    fz = std::log(v / V);
    return true;
  };
  double fa;
  double za = z0;
  if (!eval(za, fa)) {
    // The seed lies where the family does not exist (a quasi-contact below its pinch-off):
    // climb to where it does.
    double step = 0.02;
    do {
      za = std::min(z_top, za + step);
      step *= 2.0;
      if (eval(za, fa)) break;
      if (za >= z_top) throw NoBridge(too_small);
    } while (true);
  }
  const double dir = fa < 0.0 ? 1.0 : -1.0;
  const std::string& beyond = dir > 0.0 ? too_big : too_small;
  double zb = za, fb = fa, step = 0.02;
  for (;;) {
    zb = std::clamp(za + dir * step, z_bot, z_top);
    if (!eval(zb, fb)) {
      // The family ends between za and zb: locate its end by bisection on existence, to 1e-3
      // in z, or to 1e-7 if the volume there is within 1% of the target, and see whether the
      // volume is reached before it.
      double z_in = za, z_out = zb, f_in = fa;
      while (std::abs(z_out - z_in) > (std::abs(f_in) < 0.01 ? 1e-7 : 1e-3) &&
             (f_in > 0.0) == (fa > 0.0)) {
        const double zm = 0.5 * (z_in + z_out);
        double fm;
        if (eval(zm, fm)) {
          z_in = zm;
          f_in = fm;
        } else {
          z_out = zm;
        }
      }
      if ((f_in > 0.0) == (fa > 0.0)) throw NoBridge(beyond);
      zb = z_in;
      fb = f_in;
      break;
    }
    if ((fb > 0.0) != (fa > 0.0)) break;
    if (zb <= z_bot || zb >= z_top) throw NoBridge(beyond);
    za = zb;
    fa = fb;
    step *= 2.0;
  }
  // Inside [za, zb] the family exists and ln(V/V_target) is continuous.
  auto f = [&](double z) {
    double fz;
    return eval(z, fz) ? fz : (z < za ? -1e3 : 1e3) * dir;
  };
  const double z = brent(f, za, zb, fa, fb, kZTol);
  double v, k;
  if (!fam.volume(rn_of(z), v, k) || !(std::abs(v / V - 1.0) < 1e-9)) throw NoBridge(beyond);
  return assemble(g, rn_of(z), k, frac);
}

void check_options(const YoungLaplaceOptions& o) {
  if (!(o.step_fraction > 0.0 && o.step_fraction <= 0.05))
    throw std::invalid_argument("YoungLaplaceOptions.step_fraction must lie in (0, 0.05], got " +
                                num(o.step_fraction));
}

}  // namespace

BridgeState young_laplace_from_suction(const PairGeometry& geometry, double suction,
                                       const YoungLaplaceOptions& options) {
  const BudgetScope budget;
  check_options(options);
  const Geometry g = make_geometry(geometry);
  if (!std::isfinite(suction))
    throw std::invalid_argument("young_laplace_from_suction: suction must be finite, got " +
                                num(suction));
  return solve_suction(g, suction * g.L / g.sigma, options.step_fraction);
}

BridgeState young_laplace_from_volume(const PairGeometry& geometry, double volume,
                                      const YoungLaplaceOptions& options) {
  const BudgetScope budget;
  check_options(options);
  const Geometry g = make_geometry(geometry);
  if (!std::isfinite(volume))
    throw std::invalid_argument("young_laplace_from_volume: volume must be finite, got " +
                                num(volume));
  if (!(volume > 0.0))
    throw NoBridge("young_laplace_from_volume: no bridge holds a volume of " + num(volume) +
                   " m^3");
  return solve_volume(g, volume, options.step_fraction);
}

std::vector<MeridianPoint> young_laplace_meridian(const PairGeometry& geometry,
                                                  const BridgeState& state, std::size_t points,
                                                  const YoungLaplaceOptions& options) {
  check_options(options);
  const Geometry g = make_geometry(geometry);
  if (points < 3) throw std::invalid_argument("young_laplace_meridian: points must be >= 3");
  const double rn = state.neck_radius / g.L;
  const double k = state.suction * g.L / g.sigma;
  const Shot shot = shoot(g, rn, k, options.step_fraction);
  if (!shot.ok || !(std::abs(place(g, shot).G) < 1e-6))
    throw std::invalid_argument(
        "young_laplace_meridian: state is not a Young-Laplace bridge of this geometry");
  const double x0 = place(g, shot).D[0];
  const double t1 = shot.at[0].t, t2 = shot.at[1].t, total = t1 + t2;
  // Sample i sits at arc length a_i = total i/(n-1) from contact line 1: on the sphere-1 half
  // at t = t1 - a_i from the neck, on the sphere-2 half at t = a_i - t1.
  std::vector<double> t(points);
  for (std::size_t i = 0; i < points; ++i) {
    const double a = i + 1 == points ? total : total * static_cast<double>(i) /
                                                   static_cast<double>(points - 1);
    t[i] = a <= t1 ? t1 - a : a - t1;
  }
  std::vector<double> stops = t;
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  std::vector<State> states;
  states.reserve(stops.size());
  const Shot traced = shoot(g, rn, k, options.step_fraction, Stops{&stops, &states});
  if (!traced.ok || states.size() != stops.size())
    throw std::runtime_error("young_laplace_meridian: re-integration failed");
  std::vector<MeridianPoint> out(points);
  for (std::size_t i = 0; i < points; ++i) {
    const auto it = std::lower_bound(stops.begin(), stops.end(), t[i]);
    const State& q = states[static_cast<std::size_t>(it - stops.begin())];
    const double a = total * static_cast<double>(i) / static_cast<double>(points - 1);
    const bool left = a <= t1;
    out[i].arc_length = a * g.L;
    out[i].x = (left ? x0 - q.x : x0 + q.x) * g.L;
    out[i].y = q.y * g.L;
    const double phi = std::atan2(q.s, q.c);
    out[i].angle = left ? -phi : phi;
  }
  return out;
}

}  // namespace wetgrain::capillary
