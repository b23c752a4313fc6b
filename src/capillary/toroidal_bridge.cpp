// Toroidal liquid bridge: closed forms in the filling angle psi1, solved for a given volume or
// suction by a bracketed Newton iteration. See toroidal_bridge.hpp and docs/theory/capillary_bridge.md.
#include "wetgrain/capillary/toroidal_bridge.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "wetgrain/math/dual.hpp"

namespace wetgrain::capillary {

namespace {

using constants::pi;
using D2 = math::Dual<2>;  // directions: 0 = psi1, 1 = gap
using D1 = math::Dual<1>;  // direction 0 = psi1: all the iterations need
constexpr int kPsi = 0;
constexpr int kGap = 1;
constexpr double kHalfPi = 0.5 * pi;

enum class Where { valid, below, above };  // below: bridge too small; above: too large

// Every quantity of the toroidal meniscus at filling angle psi1, as a function of (psi1, gap).
template <typename T>
struct Closed {
  Where where = Where::valid;
  T rho, neck, xc, yc, psi2, volume, area, suction, force;
  double overlap_radius = 0.0;
};

// Radius of the solids' overlap disc and the lens volume for gap < 0 (both zero otherwise).
template <typename T>
void overlap_lens(double r1, double r2, const T& d, double gap, T& radius_sq, T& lens) {
  radius_sq = T(0.0);
  lens = T(0.0);
  if (gap >= 0.0) return;
  const T xr = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);  // radical plane, from sphere 1
  radius_sq = r1 * r1 - xr * xr;
  const T h1 = r1 - xr;          // cap heights beyond the radical plane
  const T h2 = r2 - (d - xr);
  lens = pi / 3.0 * (h1 * h1 * (3.0 * r1 - h1) + h2 * h2 * (3.0 * r2 - h2));
}

// The pair's constants, with the contact angle's sine and cosine computed once per solve rather
// than once per iteration.
struct Pair {
  double r1, r2, th, cth, sth, sigma;
  explicit Pair(const PairGeometry& g)
      : r1(g.r1), r2(g.r2), th(g.contact_angle), cth(std::cos(g.contact_angle)),
        sth(std::sin(g.contact_angle)), sigma(g.surface_tension) {}
};

template <typename T>
Closed<T> closed_form(const Pair& g, const T& psi1, const T& gap) {
  using std::sin; using std::cos; using std::sqrt; using std::atan2;
  using math::sin; using math::cos; using math::sqrt; using math::atan2;
  Closed<T> c;
  const double r1 = g.r1, r2 = g.r2, th = g.th, sigma = g.sigma;
  const double cth = g.cth, sth = g.sth;
  if (math::value_of(psi1) >= kHalfPi) {
    c.where = Where::above;
    return c;
  }
  const T d = r1 + r2 + gap;
  const T sp1 = sin(psi1), cp1 = cos(psi1);
  // sin^2(psi/2) = (1 - cos psi)/2 without its cancellation at small angles (psi1 ~ 1e-5 at
  // 1e12 Pa would lose every digit otherwise).
  const T half_sq1 = sp1 * sp1 / (2.0 * (1.0 + cp1));
  const T cb1 = cp1 * cth - sp1 * sth;  // beta1 = psi1 + theta_c
  const T sb1 = sp1 * cth + cp1 * sth;
  // r1^2 + d^2 - 2 r1 d cos(psi1) - r2^2, regrouped the same way.
  const T num = gap * (gap + 2.0 * r2) + 4.0 * r1 * d * half_sq1;
  const T den = 2.0 * ((r2 - r1) * cth + d * cb1);
  if (math::value_of(den) <= 0.0) {
    c.where = Where::above;
    return c;
  }
  // num <= 0: the contact line on sphere 1 lies inside sphere 2 (over-contact, below the overlap).
  if (math::value_of(num) <= 0.0) {
    c.where = Where::below;
    return c;
  }
  c.rho = num / den;
  c.xc = r1 * cp1 + c.rho * cb1;
  c.yc = r1 * sp1 + c.rho * sb1;
  c.neck = c.yc - c.rho;
  if (math::value_of(c.neck) <= 0.0) {  // the arc crosses the axis: the bridge has pinched off
    c.where = Where::below;
    return c;
  }
  // Sphere 2: the arc centre C lies at distance b from O2, in direction phi2 from the axis; the
  // contact line is rotated back from it by alpha2, sin(alpha2) = rho sin(theta_c) / b (zero for a
  // zero contact angle). Sines and cosines by the addition formulas: one atan2 for the angle.
  const T dx2 = d - c.xc;
  const T b = sqrt(dx2 * dx2 + c.yc * c.yc);
  const T cphi2 = dx2 / b, sphi2 = c.yc / b;
  const T salpha2 = c.rho * sth / b;
  const T calpha2 = sqrt(1.0 - salpha2 * salpha2);
  const T cp2 = cphi2 * calpha2 + sphi2 * salpha2;  // psi2 = phi2 - alpha2
  const T sp2 = sphi2 * calpha2 - cphi2 * salpha2;
  if (math::value_of(cp2) <= 0.0) {
    c.where = Where::above;
    return c;
  }
  c.psi2 = atan2(sp2, cp2);
  const T beta_sum = psi1 + c.psi2 + 2.0 * th;
  const T cb2 = cp2 * cth - sp2 * sth;
  const T sb2 = sp2 * cth + cp2 * sth;
  const T half_sq2 = sp2 * sp2 / (2.0 * (1.0 + cp2));
  // Solid of revolution under the arc y = yc - sqrt(rho^2 - u^2), u = x - xc, between the contact
  // lines u1 = -rho cos(beta1) and u2 = rho cos(beta2), with the exact trigonometric forms of
  // sqrt(rho^2 - u^2) and asin(u/rho) at the ends (no asin near +-1):
  //   V_rev / pi = (yc^2 + rho^2) rho (cb1 + cb2) - rho^3 (cb1^3 + cb2^3) / 3
  //                - yc rho^2 (cb1 sb1 + cb2 sb2) - yc rho^2 (pi - beta1 - beta2)
  const T rho2 = c.rho * c.rho;
  const T k = c.yc * c.yc + rho2;
  const T v_rev = pi * (k * c.rho * (cb1 + cb2) - rho2 * c.rho * (cb1 * cb1 * cb1 + cb2 * cb2 * cb2) / 3.0 -
                        c.yc * rho2 * (cb1 * sb1 + cb2 * sb2 + (pi - beta_sum)));
  const T h1 = 2.0 * r1 * half_sq1;  // cap heights r (1 - cos psi)
  const T h2 = 2.0 * r2 * half_sq2;
  const T caps = pi / 3.0 * (h1 * h1 * (3.0 * r1 - h1) + h2 * h2 * (3.0 * r2 - h2));
  T overlap_sq, lens;
  overlap_lens(r1, r2, d, math::value_of(gap), overlap_sq, lens);
  c.volume = v_rev - caps + lens;
  c.area = 2.0 * pi * c.rho * (c.yc * (pi - beta_sum) - c.rho * (cb1 + cb2));
  c.suction = sigma * (1.0 / c.rho - 1.0 / c.neck);                                      // eq 1
  c.force = 2.0 * pi * sigma * c.neck + pi * (c.neck * c.neck - overlap_sq) * c.suction;  // eq 18
  c.overlap_radius = std::sqrt(std::fmax(math::value_of(overlap_sq), 0.0));
  return c;
}

Closed<D2> closed_with_derivatives(const Pair& pair, double gap, double psi1) {
  return closed_form(pair, D2::variable(psi1, kPsi), D2::variable(gap, kGap));
}

Closed<D1> closed_with_psi_derivative(const Pair& pair, double gap, double psi1) {
  return closed_form(pair, D1::variable(psi1, kPsi), D1(gap));
}

// The closed forms at the solved angle: with their (psi1, gap) derivatives when the caller asks
// for them, else on plain doubles (the values are the same to the bit: a dual's value is computed
// by the same operations as the double's).
template <typename T>
BridgeState to_state(const Closed<T>& c, double psi1) {
  using math::value_of;
  BridgeState s;
  s.volume = value_of(c.volume);
  s.suction = value_of(c.suction);
  s.force = value_of(c.force);
  s.psi1 = psi1;
  s.psi2 = value_of(c.psi2);
  s.meridian_radius = value_of(c.rho);
  s.neck_radius = value_of(c.neck);
  s.neck_position = value_of(c.xc);
  s.interface_area = value_of(c.area);
  s.overlap_radius = c.overlap_radius;
  return s;
}

void fill_derivatives(const Closed<D2>& c, BridgeDerivatives& out) {
  const double v_p = c.volume.d(kPsi), v_g = c.volume.d(kGap);
  const double s_p = c.suction.d(kPsi), s_g = c.suction.d(kGap);
  const double f_p = c.force.d(kPsi), f_g = c.force.d(kGap);
  const double a_p = c.area.d(kPsi), a_g = c.area.d(kGap);
  // Fixed volume: psi1 moves with the gap by dpsi/dgap = -V_gap / V_psi (implicit function).
  const double dpsi_dgap_v = -v_g / v_p;
  out.dforce_dgap_at_volume = f_g + f_p * dpsi_dgap_v;
  out.dforce_dvolume = f_p / v_p;
  out.dsuction_dgap_at_volume = s_g + s_p * dpsi_dgap_v;
  out.dsuction_dvolume = s_p / v_p;
  out.darea_dgap_at_volume = a_g + a_p * dpsi_dgap_v;
  out.darea_dvolume = a_p / v_p;
  out.dpsi1_dgap_at_volume = dpsi_dgap_v;
  out.dpsi1_dvolume = 1.0 / v_p;
  out.dpsi2_dgap_at_volume = c.psi2.d(kGap) + c.psi2.d(kPsi) * dpsi_dgap_v;
  out.dpsi2_dvolume = c.psi2.d(kPsi) / v_p;
  // Fixed suction: dpsi/dgap = -s_gap / s_psi.
  const double dpsi_dgap_s = -s_g / s_p;
  out.dforce_dgap_at_suction = f_g + f_p * dpsi_dgap_s;
  out.dforce_dsuction = f_p / s_p;
  out.dvolume_dgap_at_suction = v_g + v_p * dpsi_dgap_s;
  out.dvolume_dsuction = v_p / s_p;
}

// Lowest admissible filling angle known in closed form: the overlap circle for gap < 0 (where
// rho = 0), zero otherwise (for gap > 0 the true bound, where the neck closes, lies above it and is
// found by the bracketing itself).
double psi_floor(const PairGeometry& g) {
  if (g.gap >= 0.0) return 0.0;
  const double d = g.centre_distance();
  const double xr = (d * d + g.r1 * g.r1 - g.r2 * g.r2) / (2.0 * d);
  return std::acos(std::fmin(xr / g.r1, 1.0));
}

// Which side of the sought root a point lies on; Newton's f and f' = df/dpsi when admissible.
// With `log_variable`, f is a logarithm (ln V or ln s) and the step is taken in
// t = ln(psi - floor): near the floor the bridge quantities behave like powers of psi - floor, so
// f is nearly linear in t and Newton converges in two or three steps from a rough start.
struct Probe {
  bool left = true;  // the root lies to the right of this point
  bool newton_ok = false;
  bool log_variable = false;
  double f = 0.0, df = 0.0;
};

// Bracketed Newton: bisection on the side classification, accelerated by Newton steps that stay
// strictly inside the bracket. Converges to the boundary of the classification when there is no
// root; the caller checks the residual.
template <typename Classify>
double bracketed_root(double lo, double hi, double guess, Classify&& classify) {
  const double floor = lo;
  double x = (guess > lo && guess < hi) ? guess : 0.5 * (lo + hi);
  for (int iter = 0; iter < 200; ++iter) {
    const Probe p = classify(x);
    if (p.left) lo = x; else hi = x;
    double next = 0.5 * (lo + hi);
    if (p.newton_ok && p.df != 0.0) {
      const double distance = x - floor;
      // relative step: the Newton step as a fraction of the distance to the floor
      double relative = -p.f / (p.df * distance);
      double candidate = x + relative * distance;
      if (p.log_variable) {
        candidate = floor + distance * std::exp(std::fmax(std::fmin(relative, 5.0), -30.0));
      }
      // Newton converges quadratically: after a step of 1e-7 of the distance to the floor the
      // remaining error is ~1e-14 of it (f''/f' ~ 1/(x - floor) for these functions), so the
      // returned bridge matches its volume or suction to ~1e-13 relative or better.
      const bool inside = candidate > lo && candidate < hi;
      if (std::fabs(relative) <= 1e-7 && inside) return candidate;
      if (inside) next = candidate;
    }
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::fabs(hi)) return 0.5 * (lo + hi);
    x = next;
  }
  return x;
}

[[noreturn]] void no_bridge(const PairGeometry& g, const char* what, double value, const char* why) {
  std::ostringstream msg;
  msg << "no toroidal bridge at gap " << g.gap << " m with " << what << " " << value << ": " << why;
  throw NoBridge(msg.str());
}

// Small-bridge estimate of psi1 for a target volume: the liquid film between two paraboloids,
// gap h(r) = D + r^2 / R_eff, filled out to the contact radius a = r1 psi1:
//   V ~ pi a^2 D + pi a^4 / (2 R_eff)            (D >= 0)
//   V ~ pi (a^2 - r_c^2)^2 / (2 R_eff), r_c^2 = -D R_eff   (D < 0, outside the overlap disc)
// Only a starting point for the iteration.
double volume_guess(const PairGeometry& g, double volume) {
  const double reff = 2.0 * g.r1 * g.r2 / (g.r1 + g.r2);
  double a2 = 0.0;
  if (g.gap < 0.0) {
    a2 = -g.gap * reff + std::sqrt(2.0 * reff * volume / pi);
  } else {
    const double qa = pi / (2.0 * reff), qb = pi * g.gap;
    a2 = (-qb + std::sqrt(qb * qb + 4.0 * qa * volume)) / (2.0 * qa);
  }
  // The concave meniscus holds less than the paraboloid film: the true angle is larger, by a factor
  // close to 1 + psi/2 over the whole useful range (measured for 15-25 um grains, 5-200 kPa).
  const double psi = std::sqrt(std::fmax(a2, 0.0)) / g.r1;
  return psi * (1.0 + 0.5 * psi);
}

// Starting filling angle for a target suction: the same bridge between two equal spheres of the
// pair's effective radius R_eff = 2 r1 r2 / (r1 + r2) (exact for equal spheres with a zero contact
// angle), solved by a few Newton steps on ln s in closed form, mapped back through the contact
// radius a = R_eff psi ~ r1 psi1. Only a starting point: the iteration proper corrects it.
double suction_guess(const PairGeometry& g, double suction) {
  using math::sin; using math::cos;
  if (!(suction > 0.0)) return 1.0;
  const double reff = 2.0 * g.r1 * g.r2 / (g.r1 + g.r2);
  const double cth = std::cos(g.contact_angle);
  // Small-bridge start: rho ~ sigma/s is the gap's half-width at the contact line.
  double psi = std::sqrt(std::fmax(reff * (2.0 * cth * g.surface_tension / suction - g.gap), 0.0)) / reff;
  psi = std::fmin(std::fmax(psi, 1e-6), 1.2);
  const double log_target = std::log(suction);
  for (int k = 0; k < 6; ++k) {
    const D1 x = D1::variable(psi, 0);
    const D1 rho = (0.5 * g.gap + reff * (1.0 - cos(x))) / (cos(x) * cth);
    const D1 neck = reff * sin(x) - rho * (1.0 - sin(x));
    if (!(neck.value > 0.0 && rho.value > 0.0)) {
      psi *= 1.5;  // below the pinch: move out
      continue;
    }
    const D1 s = g.surface_tension * (1.0 / rho - 1.0 / neck);
    if (!(s.value > 0.0) || s.d(0) >= 0.0) break;
    const double step = -(std::log(s.value) - log_target) / (s.d(0) / s.value);
    psi = std::fmin(std::fmax(psi + step, 0.5 * psi), 1.2);
    if (std::fabs(step) < 1e-3 * psi) break;
  }
  return psi * reff / g.r1;
}

}  // namespace

BridgeState toroidal_from_filling_angle(const PairGeometry& geometry, double psi1) {
  geometry.validate();
  const Pair pair(geometry);
  const Closed<double> c = closed_form(pair, psi1, geometry.gap);
  if (c.where != Where::valid) {
    no_bridge(geometry, "filling angle", psi1,
              c.where == Where::below ? "the meniscus neck closes (angle too small)"
                                      : "the meniscus would pass the spheres' equators (angle too large)");
  }
  return to_state(c, psi1);
}

BridgeState toroidal_from_volume(const PairGeometry& geometry, double volume,
                                 BridgeDerivatives* derivatives, double psi_hint) {
  geometry.validate();
  const Pair pair(geometry);
  if (!(std::isfinite(volume) && volume > 0.0)) no_bridge(geometry, "volume", volume, "volume must be positive");
  const double log_target = std::log(volume);
  // V grows with psi1: Newton on ln V, which is nearly linear in psi1 over the useful range.
  const double guess = psi_hint > 0.0 ? psi_hint : volume_guess(geometry, volume);
  const double psi = bracketed_root(psi_floor(geometry), kHalfPi, guess,
                                    [&](double x) {
    Probe p;
    const Closed<D1> c = closed_with_psi_derivative(pair, geometry.gap, x);
    if (c.where != Where::valid) {
      p.left = c.where == Where::below;
      return p;
    }
    p.left = c.volume.value < volume;
    p.newton_ok = true;
    p.log_variable = false;
    p.f = std::log(c.volume.value) - log_target;
    p.df = c.volume.d(kPsi) / c.volume.value;
    return p;
  });
  auto finish = [&](const auto& c) {
  if (c.where != Where::valid || std::fabs(math::value_of(c.volume) - volume) > 1e-9 * volume) {
    // The iteration ends at an edge of the admissible angles. Which one: compare with the largest
    // bridge, just below the equators (the closed forms lose their digits close to pi/2, where
    // rho grows without bound; 1e-3 rad below it they are sound, and hold all but ~1e-3 of it).
    const Closed<D1> top = closed_with_psi_derivative(pair, geometry.gap, kHalfPi - 1e-3);
    const bool too_large = c.where == Where::above || (top.where == Where::valid && volume > top.volume.value);
    no_bridge(geometry, "volume", volume,
              too_large ? "the volume is larger than the bridge can hold before its contact lines pass the "
                          "spheres' equators"
                        : (geometry.gap > 0.0 ? "the gap is too wide for this volume: the neck would close "
                                                "(beyond rupture)"
                                              : "the volume is smaller than the overlap admits"));
  }
  return to_state(c, psi);
  };
  if (!derivatives) return finish(closed_form(pair, psi, geometry.gap));
  const Closed<D2> c = closed_with_derivatives(pair, geometry.gap, psi);
  const BridgeState state = finish(c);
  fill_derivatives(c, *derivatives);
  return state;
}

BridgeState toroidal_from_suction(const PairGeometry& geometry, double suction,
                                  BridgeDerivatives* derivatives, double psi_hint) {
  geometry.validate();
  const Pair pair(geometry);
  if (!std::isfinite(suction)) no_bridge(geometry, "suction", suction, "suction must be finite");
  const double guess = psi_hint > 0.0 ? psi_hint : suction_guess(geometry, suction);
  // Physical branch: s decreases with psi1. A point is left of the root if the bridge is too small,
  // if s is still rising (left of the largest suction, on a quasi-contact), or if s is too high.
  const double psi = bracketed_root(psi_floor(geometry), kHalfPi, guess, [&](double x) {
    Probe p;
    const Closed<D1> c = closed_with_psi_derivative(pair, geometry.gap, x);
    if (c.where != Where::valid) {
      p.left = c.where == Where::below;
      return p;
    }
    const double slope = c.suction.d(kPsi);
    if (slope >= 0.0) {
      p.left = true;
      return p;
    }
    p.left = c.suction.value > suction;
    p.newton_ok = true;
    if (suction > 0.0 && c.suction.value > 0.0) {  // s ~ (psi - floor)^-k at high suction
      p.log_variable = true;
      p.f = std::log(c.suction.value / suction);
      p.df = slope / c.suction.value;
    } else {
      p.f = c.suction.value - suction;
      p.df = slope;
    }
    return p;
  });
  const double tolerance = 1e-9 * std::fmax(std::fabs(suction), geometry.surface_tension / geometry.r1);
  auto finish = [&](const auto& c) {
  if (c.where != Where::valid || std::fabs(math::value_of(c.suction) - suction) > tolerance) {
    if (c.where == Where::above || (c.where == Where::valid && math::value_of(c.suction) > suction)) {
      no_bridge(geometry, "suction", suction,
                "the suction is too low: the meniscus would pass the spheres' equators");
    }
    std::ostringstream why;
    why << "a quasi-contact at this gap holds at most " << toroidal_max_suction(geometry)
        << " Pa (Figure 4: the bridge vanishes at a finite suction)";
    no_bridge(geometry, "suction", suction, why.str().c_str());
  }
  return to_state(c, psi);
  };
  if (!derivatives) return finish(closed_form(pair, psi, geometry.gap));
  const Closed<D2> c = closed_with_derivatives(pair, geometry.gap, psi);
  const BridgeState state = finish(c);
  fill_derivatives(c, *derivatives);
  return state;
}

double toroidal_max_suction(const PairGeometry& geometry) {
  geometry.validate();
  const Pair pair(geometry);
  if (geometry.gap <= 0.0) return std::numeric_limits<double>::infinity();
  // Largest suction: where ds/dpsi1 changes sign on the admissible interval (bisection).
  double lo = 0.0, hi = kHalfPi;
  for (int iter = 0; iter < 200 && hi - lo > 1e-15 * hi; ++iter) {
    const double x = 0.5 * (lo + hi);
    const Closed<D1> c = closed_with_psi_derivative(pair, geometry.gap, x);
    const bool left = c.where == Where::below || (c.where == Where::valid && c.suction.d(kPsi) > 0.0);
    if (left) lo = x; else hi = x;
  }
  const Closed<double> c = closed_form(pair, 0.5 * (lo + hi), geometry.gap);
  if (c.where != Where::valid) return -std::numeric_limits<double>::infinity();
  return c.suction;
}

namespace {
// Smallest volume a toroidal bridge can have at a quasi-contact gap: where its neck closes.
double pinch_volume(const PairGeometry& g) {
  double lo = 0.0, hi = kHalfPi;
  for (int iter = 0; iter < 200 && hi - lo > 1e-15 * hi; ++iter) {
    const double x = 0.5 * (lo + hi);
    const Closed<double> c = closed_form(Pair(g), x, g.gap);
    if (c.where == Where::below) lo = x; else hi = x;
  }
  const Closed<double> c = closed_form(Pair(g), hi, g.gap);
  return c.where == Where::valid ? c.volume : std::numeric_limits<double>::infinity();
}
}  // namespace

double lian_rupture_distance(double volume, double contact_angle) {
  return (1.0 + 0.5 * contact_angle) * std::cbrt(volume);
}

double rupture_distance(double r1, double r2, double volume, double contact_angle,
                        bool* governed_by_geometry) {
  PairGeometry g{r1, r2, 0.0, contact_angle};
  g.validate();
  if (!(std::isfinite(volume) && volume > 0.0)) {
    throw std::invalid_argument("rupture_distance: volume must be positive");
  }
  const double lian = lian_rupture_distance(volume, contact_angle);
  g.gap = lian;
  if (pinch_volume(g) <= volume) {
    if (governed_by_geometry) *governed_by_geometry = false;
    return lian;
  }
  // The neck closes before Lian's distance: find the gap where the pinch volume equals `volume`.
  double lo = 0.0, hi = lian;
  for (int iter = 0; iter < 200 && hi - lo > 1e-14 * hi; ++iter) {
    g.gap = 0.5 * (lo + hi);
    if (pinch_volume(g) <= volume) lo = g.gap; else hi = g.gap;
  }
  if (governed_by_geometry) *governed_by_geometry = true;
  return lo;
}

}  // namespace wetgrain::capillary
