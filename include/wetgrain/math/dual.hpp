#pragma once
// Forward-mode automatic differentiation with a fixed number of directions.
// Dual<N> carries a value and its partial derivatives with respect to N independent inputs; the
// arithmetic below propagates them by the chain rule, so derivatives are exact to rounding.
// Kept deliberately small (the bridge needs +,-,*,/,sin,cos,sqrt,asin,atan2): a fixed-size,
// allocation-free type is several times faster here than a general AutoDiff scalar.
#include <array>
#include <cmath>

namespace wetgrain::math {

template <int N>
struct Dual {
  double value = 0.0;
  std::array<double, N> grad{};

  Dual() = default;
  Dual(double v) : value(v) {}  // NOLINT: constants promote implicitly, as in arithmetic
  static Dual variable(double v, int direction) {
    Dual x(v);
    x.grad[static_cast<std::size_t>(direction)] = 1.0;
    return x;
  }
  double d(int direction) const { return grad[static_cast<std::size_t>(direction)]; }
};

namespace detail {
// Result with value f and derivative factor df applied to x's gradient.
template <int N>
inline Dual<N> chain(const Dual<N>& x, double f, double df) {
  Dual<N> r(f);
  for (int i = 0; i < N; ++i) r.grad[i] = df * x.grad[i];
  return r;
}
}  // namespace detail

template <int N>
inline Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.value + b.value);
  for (int i = 0; i < N; ++i) r.grad[i] = a.grad[i] + b.grad[i];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.value - b.value);
  for (int i = 0; i < N; ++i) r.grad[i] = a.grad[i] - b.grad[i];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a) {
  return detail::chain(a, -a.value, -1.0);
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.value * b.value);
  for (int i = 0; i < N; ++i) r.grad[i] = a.grad[i] * b.value + a.value * b.grad[i];
  return r;
}
template <int N>
inline Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double q = a.value / b.value;
  Dual<N> r(q);
  for (int i = 0; i < N; ++i) r.grad[i] = (a.grad[i] - q * b.grad[i]) / b.value;
  return r;
}
template <int N> inline Dual<N> operator+(const Dual<N>& a, double b) { return a + Dual<N>(b); }
template <int N> inline Dual<N> operator+(double a, const Dual<N>& b) { return Dual<N>(a) + b; }
template <int N> inline Dual<N> operator-(const Dual<N>& a, double b) { return a - Dual<N>(b); }
template <int N> inline Dual<N> operator-(double a, const Dual<N>& b) { return Dual<N>(a) - b; }
template <int N> inline Dual<N> operator*(const Dual<N>& a, double b) { return detail::chain(a, a.value * b, b); }
template <int N> inline Dual<N> operator*(double a, const Dual<N>& b) { return detail::chain(b, a * b.value, a); }
template <int N> inline Dual<N> operator/(const Dual<N>& a, double b) { return detail::chain(a, a.value / b, 1.0 / b); }
template <int N> inline Dual<N> operator/(double a, const Dual<N>& b) {
  const double q = a / b.value;
  return detail::chain(b, q, -q / b.value);
}

template <int N> inline Dual<N> sin(const Dual<N>& x) { return detail::chain(x, std::sin(x.value), std::cos(x.value)); }
template <int N> inline Dual<N> cos(const Dual<N>& x) { return detail::chain(x, std::cos(x.value), -std::sin(x.value)); }
template <int N> inline Dual<N> sqrt(const Dual<N>& x) {
  const double r = std::sqrt(x.value);
  return detail::chain(x, r, 0.5 / r);
}
// sqrt(x^2 + y^2) without overflow or underflow in the value (std::hypot), as Vec2's norm has it.
template <int N> inline Dual<N> hypot(const Dual<N>& x, const Dual<N>& y) {
  const double r = std::hypot(x.value, y.value);
  Dual<N> out(r);
  for (int i = 0; i < N; ++i) out.grad[i] = (x.value * x.grad[i] + y.value * y.grad[i]) / r;
  return out;
}
template <int N> inline Dual<N> asin(const Dual<N>& x) {
  return detail::chain(x, std::asin(x.value), 1.0 / std::sqrt(1.0 - x.value * x.value));
}
template <int N> inline Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double r2 = x.value * x.value + y.value * y.value;
  Dual<N> r(std::atan2(y.value, x.value));
  for (int i = 0; i < N; ++i) r.grad[i] = (x.value * y.grad[i] - y.value * x.grad[i]) / r2;
  return r;
}

inline double value_of(double x) { return x; }
template <int N> inline double value_of(const Dual<N>& x) { return x.value; }
// f(x) for a function known by its value and slope at value_of(x) (a law solved on doubles, such
// as a bridge), on doubles or carrying x's gradient through the chain rule.
inline double function_of(double /*x*/, double value, double /*slope*/) { return value; }
template <int N> inline Dual<N> function_of(const Dual<N>& x, double value, double slope) {
  return detail::chain(x, value, slope);
}

}  // namespace wetgrain::math
