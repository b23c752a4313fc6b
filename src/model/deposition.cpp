#include "wetgrain/model/deposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace wetgrain {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Intersections of the circles (a, ra) and (b, rb); returns how many (0, 1 or 2). Nearly
// tangent circles (within rounding) give their touching point.
int circle_intersections(Vec2 a, double ra, Vec2 b, double rb, Vec2& p, Vec2& q) {
  const Vec2 ab = b - a;
  const double D = norm(ab);
  if (!(D > 0.0)) return 0;
  const Vec2 u = (1.0 / D) * ab;
  const double l = (D * D + ra * ra - rb * rb) / (2.0 * D);
  double h2 = ra * ra - l * l;
  if (h2 < 0.0) {
    if (h2 < -1e-12 * ra * ra) return 0;
    h2 = 0.0;
  }
  const double h = std::sqrt(h2);
  p = a + l * u + h * perp(u);
  q = a + l * u - h * perp(u);
  return h > 0.0 ? 2 : 1;
}

// Angle travelled from unit vector e0 to unit vector e turning in sense s (+1 counterclockwise),
// in [0, 2 pi).
double travel(Vec2 e0, Vec2 e, int s) {
  double a = std::atan2(s * cross(e0, e), dot(e0, e));
  if (a < 0.0) a += 2.0 * kPi;
  return a;
}

// Area of the intersection of the disc (|c|, r) with the disc (0, R).
double lens_area(double d, double r, double R) {
  if (d >= r + R) return 0.0;
  if (d <= std::fabs(R - r)) return kPi * std::min(r, R) * std::min(r, R);
  const double a1 = std::acos(std::clamp((d * d + r * r - R * R) / (2.0 * d * r), -1.0, 1.0));
  const double a2 = std::acos(std::clamp((d * d + R * R - r * r) / (2.0 * d * R), -1.0, 1.0));
  const double k = (-d + r + R) * (d + r - R) * (d - r + R) * (d + r + R);
  return r * r * a1 + R * R * a2 - 0.5 * std::sqrt(std::max(0.0, k));
}

}  // namespace

RadialDeposit::RadialDeposit(double largest_radius, double overlap_fraction, int max_moves)
    : largest_(largest_radius), overlap_(overlap_fraction), cell_(2.0 * largest_radius),
      max_moves_(max_moves) {
  if (!(largest_radius > 0.0) || !std::isfinite(largest_radius)) {
    throw std::invalid_argument("deposition: the largest radius must be positive and finite");
  }
  if (!(overlap_fraction >= 0.0 && overlap_fraction < 0.1)) {
    throw std::invalid_argument("deposition: overlap_fraction must be in [0, 0.1)");
  }
  if (max_moves < 1) throw std::invalid_argument("deposition: max_moves must be >= 1");
  cells_.assign(static_cast<std::size_t>(2 * half_) * static_cast<std::size_t>(2 * half_), {});
}

void RadialDeposit::grow(int needed_half) {
  while (half_ < needed_half) half_ *= 2;
  cells_.assign(static_cast<std::size_t>(2 * half_) * static_cast<std::size_t>(2 * half_), {});
  for (int i = 0; i < static_cast<int>(centre_.size()); ++i) insert(i);
}

void RadialDeposit::insert(int i) {
  const long ix = static_cast<long>(std::floor(centre_[i].x / cell_));
  const long iy = static_cast<long>(std::floor(centre_[i].y / cell_));
  const long reach = std::max(std::labs(ix), std::labs(iy)) + 1;
  if (reach > half_) {
    if (reach > (1L << 20)) throw std::runtime_error("deposition: a disc lies too far from the origin");
    grow(static_cast<int>(reach));  // re-inserts every disc, i included
    return;
  }
  const std::size_t side = static_cast<std::size_t>(2 * half_);
  cells_[static_cast<std::size_t>(iy + half_) * side + static_cast<std::size_t>(ix + half_)].push_back(i);
}

template <class F>
void RadialDeposit::for_each_near(Vec2 lo, Vec2 hi, F&& f) const {
  const double lim = static_cast<double>(half_);
  const auto index = [&](double v) {
    return static_cast<int>(std::clamp(std::floor(v / cell_), -lim, lim - 1.0)) + half_;
  };
  const int x0 = index(lo.x), x1 = index(hi.x), y0 = index(lo.y), y1 = index(hi.y);
  const std::size_t side = static_cast<std::size_t>(2 * half_);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      for (int m : cells_[static_cast<std::size_t>(iy) * side + static_cast<std::size_t>(ix)]) f(m);
    }
  }
}

int RadialDeposit::add_fixed(Vec2 centre, double radius) {
  if (!(radius > 0.0) || radius > largest_) {
    throw std::invalid_argument("deposition: a fixed disc's radius must be in (0, largest radius]");
  }
  centre_.push_back(centre);
  radius_.push_back(radius);
  const int i = static_cast<int>(centre_.size()) - 1;
  insert(i);
  extent_ = std::max(extent_, norm(centre) + radius);
  return i;
}

int RadialDeposit::first_hit(Vec2 x, double r, const std::array<int, 2>& exclude, double& t) const {
  const double L = norm(x);
  t = kInf;
  if (!(L > 0.0)) return -1;
  const Vec2 u = (-1.0 / L) * x;
  const double reach = r + largest_;  // the largest contact distance
  int best = -1;
  // March along the ray one cell at a time; a disc whose contact circle meets the segment
  // [t0, t1] has its centre in the segment's bounding box grown by `reach`.
  for (double t0 = 0.0; t0 < L + reach; t0 += cell_) {
    const double t1 = t0 + cell_;
    const Vec2 a = x + t0 * u, b = x + t1 * u;
    const Vec2 lo{std::min(a.x, b.x) - reach, std::min(a.y, b.y) - reach};
    const Vec2 hi{std::max(a.x, b.x) + reach, std::max(a.y, b.y) + reach};
    for_each_near(lo, hi, [&](int m) {
      if (m == exclude[0] || m == exclude[1]) return;
      const double d = contact_distance(r, m);
      const Vec2 w = x - centre_[m];
      const double bw = dot(w, u);
      const double c = norm2(w) - d * d;
      double tm;
      if (c <= 0.0) {
        if (bw >= 0.0) return;  // touching and moving away
        tm = 0.0;
      } else {
        if (bw >= 0.0) return;
        const double disc = bw * bw - c;
        if (disc < 0.0) return;
        tm = c / (-bw + std::sqrt(disc));
      }
      if (tm < t || (tm == t && m < best)) {
        t = tm;
        best = m;
      }
    });
    if (best >= 0 && t <= t1) return best;
  }
  return best;
}

RadialDeposit::Landing RadialDeposit::drop(double r, double theta) {
  if (!(r > 0.0) || r > largest_) {
    throw std::invalid_argument("deposition: a dropped disc's radius must be in (0, largest radius]");
  }
  Landing out;
  const int n = static_cast<int>(centre_.size());
  const Vec2 dir{std::cos(theta), std::sin(theta)};
  if (n == 0) {
    out.index = add_fixed({0.0, 0.0}, r);
    return out;
  }
  if (n == 1) {
    out.index = add_fixed(centre_[0] + contact_distance(r, 0) * dir, r);
    out.supports[0] = 0;
    out.n_supports = 1;
    return out;
  }

  Vec2 x = (extent_ + 2.0 * r + cell_) * dir;
  std::array<int, 2> sup{{-1, -1}};
  int nsup = 0;
  bool falling = true;
  std::array<int, 2> exclude{{-1, -1}};
  int roll_on = -1;
  const auto next_move = [&] {  // false once the bound is reached: the disc stays where it is
    if (out.moves >= max_moves_) {
      out.move_bound = true;
      return false;
    }
    ++out.moves;
    return true;
  };
  bool done = false;
  while (!done) {
    if (falling) {
      if (!next_move()) break;
      double t;
      const int m = first_hit(x, r, exclude, t);
      if (m < 0) break;  // nothing in the way down to the origin (not with a disc at the origin)
      x = x + t * ((-1.0 / norm(x)) * x);
      sup = {{m, -1}};
      nsup = 1;
      roll_on = m;
      falling = false;
      continue;
    }

    // Roll on support j, leaving any other support.
    const int j = roll_on;
    const Vec2 xj = centre_[j];
    const double dj = contact_distance(r, j);
    const Vec2 e0 = (1.0 / norm(x - xj)) * (x - xj);
    const double c = norm(xj);
    if (!(c > 1e-12 * dj)) {  // j at the origin: every point of the circle is as close; it stays
      sup = {{j, -1}};
      nsup = 1;
      break;
    }
    if (!next_move()) break;
    const Vec2 xh = (1.0 / c) * xj;
    const int s = dot(xj, perp(e0)) > 0.0 ? -1 : 1;  // the sense that brings x closer to the origin
    const double psi0 = std::atan2(dot(e0, perp(xh)), dot(e0, xh));
    enum { kLoss, kBottom, kHit } kind;
    double best;
    Vec2 P;
    int hit = -1;
    if (c > dj) {  // the support is lost at the tangent point from the origin
      const double a = -dj / c;
      best = std::max(0.0, std::acos(a) - s * psi0);
      P = xj + dj * (a * xh + (s * std::sqrt(1.0 - a * a)) * perp(xh));
      kind = kLoss;
    } else {  // the origin inside the rolling circle: it rolls to the closest point at most
      best = std::max(0.0, kPi - s * psi0);
      P = xj - dj * xh;
      kind = kBottom;
    }
    const Vec2 motion = s * perp(e0);
    const double reach = dj + r + largest_;
    for_each_near(xj - Vec2{reach, reach}, xj + Vec2{reach, reach}, [&](int k) {
      if (k == j) return;
      const double dk = contact_distance(r, k);
      Vec2 p[2];
      const int cnt = circle_intersections(xj, dj, centre_[k], dk, p[0], p[1]);
      for (int q = 0; q < cnt; ++q) {
        double delta;
        if (norm(p[q] - x) <= 1e-9 * dj) {  // here already (a support, or a tie)
          if (dot(x - centre_[k], motion) >= 0.0) continue;  // leaving k, or tangent
          delta = 0.0;
        } else {
          delta = travel(e0, (1.0 / dj) * (p[q] - xj), s);
        }
        if (delta < best || (delta == best && kind == kHit && k < hit)) {
          best = delta;
          P = p[q];
          kind = kHit;
          hit = k;
        }
      }
    });
    x = P;
    if (kind == kBottom) {  // resting on j alone, g along its normal
      sup = {{j, -1}};
      nsup = 1;
      break;
    }
    if (kind == kLoss) {
      sup = {{j, -1}};
      nsup = 1;
      falling = true;
      exclude = {{j, -1}};  // the ray is tangent to j's circle: it cannot meet it again
      continue;
    }
    // Two supports: stable if g = a n_j + b n_k with a, b >= 0.
    sup = {{j, hit}};
    nsup = 2;
    const Vec2 g = (-1.0 / norm(x)) * x;
    const Vec2 nj = (1.0 / norm(xj - x)) * (xj - x);
    const Vec2 nk = (1.0 / norm(centre_[hit] - x)) * (centre_[hit] - x);
    const double det = cross(nj, nk);
    double a = -1.0, b = -1.0;
    if (std::fabs(det) > 1e-14) {
      a = cross(g, nk) / det;
      b = cross(nj, g) / det;
    }
    // A rounding tolerance: a disc touching the disc at the origin has g along that normal exactly.
    if (a >= -1e-12 && b >= -1e-12) {
      out.stable = true;
      done = true;
      continue;
    }
    // The support that carries it (positive coefficient and pressed on); else any pressed on.
    int carrier = -1;
    if (a > 0.0 && dot(g, nj) > 0.0) carrier = j;
    else if (b > 0.0 && dot(g, nk) > 0.0) carrier = hit;
    else if (dot(g, nj) > 0.0) carrier = j;
    else if (dot(g, nk) > 0.0) carrier = hit;
    if (carrier >= 0) {
      roll_on = carrier;
    } else {
      falling = true;
      exclude = {{j, hit}};
    }
  }

  out.index = add_fixed(x, r);
  out.n_supports = nsup;
  out.supports = sup;
  // Every candidate, not only the supports: nothing may be closer than touching. Rounding alone
  // leaves ~1e-15 relative; where the two supports' circles are nearly tangent (a disc filling a
  // gap just its size, as in a crystal of equal discs) the intersection is ill-conditioned and a
  // third disc that it touches there too can come out up to ~1e-8 closer. More is a bug.
  const double reach = r + largest_;
  for_each_near(x - Vec2{reach, reach}, x + Vec2{reach, reach}, [&](int m) {
    if (m == out.index) return;
    const double d = contact_distance(r, m);
    if (norm(x - centre_[m]) < d * (1.0 - 1e-7)) {
      std::ostringstream msg;
      msg << "deposition: disc " << out.index << " overlaps disc " << m << " (internal error)";
      throw std::logic_error(msg.str());
    }
  });
  return out;
}

DepositionResult deposit_towards_centre(const std::vector<double>& radii, std::mt19937_64& rng,
                                        double overlap_fraction) {
  double largest = 0.0;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    if (!(radii[i] > 0.0) || !std::isfinite(radii[i])) {
      std::ostringstream msg;
      msg << "deposit_towards_centre: radius " << i << " is " << radii[i] << " (must be positive and finite)";
      throw std::invalid_argument(msg.str());
    }
    largest = std::max(largest, radii[i]);
  }
  DepositionResult res;
  if (radii.empty()) return res;
  RadialDeposit dep(largest, overlap_fraction);
  for (std::size_t i = 0; i < radii.size(); ++i) {
    // Uniform in [0, 2 pi) from the top 53 bits: the same on every standard library.
    const double theta = 2.0 * kPi * static_cast<double>(rng() >> 11) * 0x1.0p-53;
    const RadialDeposit::Landing l = dep.drop(radii[i], theta);
    for (int q = 0; q < l.n_supports; ++q) res.contacts.emplace_back(l.supports[q], l.index);
    if (i >= 2 && !l.stable) ++res.unstable;
    if (l.move_bound) ++res.move_bound;
  }
  res.centres = dep.centres();
  std::sort(res.contacts.begin(), res.contacts.end());
  return res;
}

double area_fraction_within(const std::vector<Vec2>& centres, const std::vector<double>& radii,
                            double R) {
  if (!(R > 0.0)) throw std::invalid_argument("area_fraction_within: the radius must be positive");
  if (centres.size() != radii.size()) throw std::invalid_argument("area_fraction_within: sizes differ");
  double area = 0.0;
  for (std::size_t i = 0; i < centres.size(); ++i) area += lens_area(norm(centres[i]), radii[i], R);
  return area / (kPi * R * R);
}

}  // namespace wetgrain
