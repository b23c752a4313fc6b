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

template <typename T>
Closed<T> closed_form(const PairGeometry& g, const T& psi1, const T& gap) {
  using std::cos; using std::sin; using std::sqrt; using std::atan2; using std::asin;
  using math::cos; using math::sin; using math::sqrt; using math::atan2; using math::asin;
  Closed<T> c;
  const double r1 = g.r1, r2 = g.r2, th = g.contact_angle, sigma = g.surface_tension;
  const double cth = std::cos(th), sth = std::sin(th);
  const T d = r1 + r2 + gap;
  const T beta1 = psi1 + th;
  // r1^2 + d^2 - 2 r1 d cos(psi1) - r2^2, written without the cancellation of 1 - cos(psi1) at
  // small filling angles (psi1 ~ 1e-5 at 1e12 Pa would lose all digits otherwise).
  const T half_sin = sin(0.5 * psi1);
  const T num = gap * (gap + 2.0 * r2) + 4.0 * r1 * d * half_sin * half_sin;
  const T den = 2.0 * (r2 * cth + d * cos(beta1) - r1 * cth);
  if (math::value_of(psi1) >= kHalfPi || math::value_of(den) <= 0.0) {
    c.where = Where::above;
    return c;
  }
  // num <= 0: the contact line on sphere 1 lies inside sphere 2 (over-contact, below the overlap).
  if (math::value_of(num) <= 0.0) {
    c.where = Where::below;
    return c;
  }
  c.rho = num / den;
  c.xc = r1 * cos(psi1) + c.rho * cos(beta1);
  c.yc = r1 * sin(psi1) + c.rho * sin(beta1);
  c.neck = c.yc - c.rho;
  if (math::value_of(c.neck) <= 0.0) {  // the arc crosses the axis: the bridge has pinched off
    c.where = Where::below;
    return c;
  }
  // Sphere 2: the arc centre lies at distance b from O2; the contact line is rotated from the
  // direction O2->C by alpha2 (zero for a zero contact angle).
  const T dx2 = d - c.xc;
  const T b = sqrt(dx2 * dx2 + c.yc * c.yc);
  c.psi2 = atan2(c.yc, dx2) - asin(c.rho * sth / b);
  if (math::value_of(c.psi2) >= kHalfPi) {
    c.where = Where::above;
    return c;
  }
  const T beta2 = c.psi2 + th;
  // Solid of revolution under the arc y = yc - sqrt(rho^2 - u^2), u = x - xc, between the contact
  // lines u1 = -rho cos(beta1) and u2 = rho cos(beta2), written with the exact trigonometric
  // forms of sqrt(rho^2 - u^2) and asin(u/rho) at the ends (no asin near +-1).
  const T rho2 = c.rho * c.rho;
  const T k = c.yc * c.yc + rho2;
  const T cb1 = cos(beta1), sb1 = sin(beta1), cb2 = cos(beta2), sb2 = sin(beta2);
  const T g2 = k * (c.rho * cb2) - rho2 * c.rho * cb2 * cb2 * cb2 / 3.0 -
               c.yc * (rho2 * cb2 * sb2 + rho2 * (kHalfPi - beta2));
  const T g1 = k * (-c.rho * cb1) + rho2 * c.rho * cb1 * cb1 * cb1 / 3.0 -
               c.yc * (-rho2 * cb1 * sb1 + rho2 * (beta1 - kHalfPi));
  const T h1 = 2.0 * r1 * half_sin * half_sin;  // cap heights r (1 - cos psi)
  const T half_sin2 = sin(0.5 * c.psi2);
  const T h2 = 2.0 * r2 * half_sin2 * half_sin2;
  const T caps = pi / 3.0 * (h1 * h1 * (3.0 * r1 - h1) + h2 * h2 * (3.0 * r2 - h2));
  T overlap_sq, lens;
  overlap_lens(r1, r2, d, math::value_of(gap), overlap_sq, lens);
  c.volume = pi * (g2 - g1) - caps + lens;
  c.area = 2.0 * pi * c.rho * (c.yc * (pi - beta1 - beta2) - c.rho * (cb1 + cb2));
  c.suction = sigma * (1.0 / c.rho - 1.0 / c.neck);                        // eq 1
  c.force = 2.0 * pi * sigma * c.neck + pi * (c.neck * c.neck - overlap_sq) * c.suction;  // eq 18
  c.overlap_radius = std::sqrt(std::fmax(math::value_of(overlap_sq), 0.0));
  return c;
}

Closed<D2> closed_with_derivatives(const PairGeometry& g, double psi1) {
  return closed_form(g, D2::variable(psi1, kPsi), D2::variable(g.gap, kGap));
}

BridgeState to_state(const Closed<D2>& c, double psi1) {
  BridgeState s;
  s.volume = c.volume.value;
  s.suction = c.suction.value;
  s.force = c.force.value;
  s.psi1 = psi1;
  s.psi2 = c.psi2.value;
  s.meridian_radius = c.rho.value;
  s.neck_radius = c.neck.value;
  s.neck_position = c.xc.value;
  s.interface_area = c.area.value;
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

// Which side of the sought root a point lies on; Newton's f and f' when it is admissible.
struct Probe {
  bool left = true;  // the root lies to the right of this point
  bool newton_ok = false;
  double f = 0.0, df = 0.0;
};

// Bracketed Newton: bisection on the side classification, accelerated by Newton steps that stay
// strictly inside the bracket. Converges to the boundary of the classification when there is no
// root; the caller checks the residual.
template <typename Classify>
double bracketed_root(double lo, double hi, double guess, Classify&& classify) {
  double x = (guess > lo && guess < hi) ? guess : 0.5 * (lo + hi);
  for (int iter = 0; iter < 200; ++iter) {
    const Probe p = classify(x);
    if (p.left) lo = x; else hi = x;
    double next = 0.5 * (lo + hi);
    if (p.newton_ok && p.df != 0.0) {
      const double step = -p.f / p.df;
      const double candidate = x + step;
      if (std::fabs(step) <= 4.0 * std::numeric_limits<double>::epsilon() * std::fabs(x)) {
        return candidate;
      }
      if (candidate > lo && candidate < hi) next = candidate;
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

// Small-bridge estimate of psi1 for a target volume: the film between two paraboloids,
// V ~ pi a^2 D + pi a^4 / (2 R_eff), a = r1 psi1. Only a starting point for the iteration.
double volume_guess(const PairGeometry& g, double volume) {
  const double reff = 2.0 * g.r1 * g.r2 / (g.r1 + g.r2);
  const double qa = pi / (2.0 * reff), qb = pi * g.gap;
  const double a2 = (-qb + std::sqrt(qb * qb + 4.0 * qa * volume)) / (2.0 * qa);
  return std::sqrt(std::fmax(a2, 0.0)) / g.r1;
}

}  // namespace

BridgeState toroidal_from_filling_angle(const PairGeometry& geometry, double psi1) {
  geometry.validate();
  const Closed<D2> c = closed_with_derivatives(geometry, psi1);
  if (c.where != Where::valid) {
    no_bridge(geometry, "filling angle", psi1,
              c.where == Where::below ? "the meniscus neck closes (angle too small)"
                                      : "the meniscus would pass the spheres' equators (angle too large)");
  }
  return to_state(c, psi1);
}

BridgeState toroidal_from_volume(const PairGeometry& geometry, double volume,
                                 BridgeDerivatives* derivatives) {
  geometry.validate();
  if (!(std::isfinite(volume) && volume > 0.0)) no_bridge(geometry, "volume", volume, "volume must be positive");
  const double log_target = std::log(volume);
  // V grows with psi1: Newton on ln V, which is nearly linear in psi1 over the useful range.
  const double psi = bracketed_root(psi_floor(geometry), kHalfPi, volume_guess(geometry, volume),
                                    [&](double x) {
    Probe p;
    const Closed<D2> c = closed_with_derivatives(geometry, x);
    if (c.where != Where::valid) {
      p.left = c.where == Where::below;
      return p;
    }
    p.left = c.volume.value < volume;
    p.newton_ok = true;
    p.f = std::log(c.volume.value) - log_target;
    p.df = c.volume.d(kPsi) / c.volume.value;
    return p;
  });
  const Closed<D2> c = closed_with_derivatives(geometry, psi);
  if (c.where != Where::valid || std::fabs(c.volume.value - volume) > 1e-9 * volume) {
    const bool small = c.where == Where::below || c.volume.value < volume ? false : true;
    no_bridge(geometry, "volume", volume,
              (c.where == Where::below || !small)
                  ? "the gap is too wide for this volume: the neck would close (beyond rupture)"
                  : "the volume is larger than the bridge can hold below the spheres' equators");
  }
  if (derivatives) fill_derivatives(c, *derivatives);
  return to_state(c, psi);
}

BridgeState toroidal_from_suction(const PairGeometry& geometry, double suction,
                                  BridgeDerivatives* derivatives) {
  geometry.validate();
  if (!std::isfinite(suction)) no_bridge(geometry, "suction", suction, "suction must be finite");
  // Start from the small-bridge estimate rho ~ sigma/s, the gap half-width at the contact line,
  // which lies on the physical (large-volume) side of the root.
  double guess = 1.0;
  if (suction > 0.0) {
    const double reff = 2.0 * geometry.r1 * geometry.r2 / (geometry.r1 + geometry.r2);
    const double rho = geometry.surface_tension / suction;
    guess = std::sqrt(std::fmax(reff * (2.0 * rho - geometry.gap), 0.0)) / geometry.r1;
  }
  // Physical branch: s decreases with psi1. A point is left of the root if the bridge is too small,
  // if s is still rising (left of the largest suction, on a quasi-contact), or if s is too high.
  const double psi = bracketed_root(psi_floor(geometry), kHalfPi, guess, [&](double x) {
    Probe p;
    const Closed<D2> c = closed_with_derivatives(geometry, x);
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
    p.f = c.suction.value - suction;
    p.df = slope;
    return p;
  });
  const Closed<D2> c = closed_with_derivatives(geometry, psi);
  const double tolerance = 1e-9 * std::fmax(std::fabs(suction), geometry.surface_tension / geometry.r1);
  if (c.where != Where::valid || std::fabs(c.suction.value - suction) > tolerance) {
    if (c.where == Where::above || (c.where == Where::valid && c.suction.value > suction)) {
      no_bridge(geometry, "suction", suction,
                "the suction is too low: the meniscus would pass the spheres' equators");
    }
    std::ostringstream why;
    why << "a quasi-contact at this gap holds at most " << toroidal_max_suction(geometry)
        << " Pa (Figure 4: the bridge vanishes at a finite suction)";
    no_bridge(geometry, "suction", suction, why.str().c_str());
  }
  if (derivatives) fill_derivatives(c, *derivatives);
  return to_state(c, psi);
}

double toroidal_max_suction(const PairGeometry& geometry) {
  geometry.validate();
  if (geometry.gap <= 0.0) return std::numeric_limits<double>::infinity();
  // Largest suction: where ds/dpsi1 changes sign on the admissible interval (bisection).
  double lo = 0.0, hi = kHalfPi;
  for (int iter = 0; iter < 200 && hi - lo > 1e-15 * hi; ++iter) {
    const double x = 0.5 * (lo + hi);
    const Closed<D2> c = closed_with_derivatives(geometry, x);
    const bool left = c.where == Where::below || (c.where == Where::valid && c.suction.d(kPsi) > 0.0);
    if (left) lo = x; else hi = x;
  }
  const Closed<D2> c = closed_with_derivatives(geometry, 0.5 * (lo + hi));
  if (c.where != Where::valid) return -std::numeric_limits<double>::infinity();
  return c.suction.value;
}

namespace {
// Smallest volume a toroidal bridge can have at a quasi-contact gap: where its neck closes.
double pinch_volume(const PairGeometry& g) {
  double lo = 0.0, hi = kHalfPi;
  for (int iter = 0; iter < 200 && hi - lo > 1e-15 * hi; ++iter) {
    const double x = 0.5 * (lo + hi);
    const Closed<double> c = closed_form(g, x, g.gap);
    if (c.where == Where::below) lo = x; else hi = x;
  }
  const Closed<double> c = closed_form(g, hi, g.gap);
  return c.where == Where::valid ? c.volume : std::numeric_limits<double>::infinity();
}
}  // namespace

double rupture_distance(double r1, double r2, double volume, double contact_angle,
                        bool* governed_by_geometry) {
  PairGeometry g{r1, r2, 0.0, contact_angle};
  g.validate();
  if (!(std::isfinite(volume) && volume > 0.0)) {
    throw std::invalid_argument("rupture_distance: volume must be positive");
  }
  const double lian = (1.0 + 0.5 * contact_angle) * std::cbrt(volume);  // Lian et al. (1993)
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
