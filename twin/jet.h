#pragma once
// A scalar with its first two time derivatives (forward-mode, second order):
// what the avatar's chest model is written in, so its velocity and
// acceleration are exact derivatives of its position.

#include <cmath>

namespace safecell::twin {

struct Jet2 {
  double v = 0.0, d = 0.0, dd = 0.0;  // value, d/dt, d2/dt2

  static Jet2 Constant(double c) { return {c, 0.0, 0.0}; }
  friend Jet2 operator+(const Jet2& a, const Jet2& b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
  friend Jet2 operator-(const Jet2& a, const Jet2& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
  friend Jet2 operator*(double s, const Jet2& a) { return {s * a.v, s * a.d, s * a.dd}; }
  friend Jet2 operator*(const Jet2& a, const Jet2& b) {
    return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
  }
};

// f(u) with f, f', f'' given at u.v: chain rule to second order.
inline Jet2 Apply(const Jet2& u, double f, double df, double ddf) {
  return {f, df * u.d, ddf * u.d * u.d + df * u.dd};
}
inline Jet2 Sin(const Jet2& u) { return Apply(u, std::sin(u.v), std::cos(u.v), -std::sin(u.v)); }
inline Jet2 Cos(const Jet2& u) { return Apply(u, std::cos(u.v), -std::sin(u.v), -std::cos(u.v)); }

}  // namespace safecell::twin
