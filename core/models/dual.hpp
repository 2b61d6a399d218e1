#pragma once
/// @file dual.hpp
/// The scalars of the models' automatic differentiation (ad_model.hpp, docs/models.md
/// "Adding a model"): forward mode over N variables with every size fixed at compile time
/// and no nested vectors, so that the compiler unrolls each operation into plain
/// arithmetic on a few arrays.
///
/// - Dual<N>: a value and its N first derivatives.
/// - HyperDual<N>: a value, its N first derivatives and the upper triangle of its N x N
///   second derivatives (N (N + 1) / 2 numbers, row by row: (0,0), (0,1), ..., (0,N-1),
///   (1,1), ...).
///
/// Both support + - * / between themselves and with double, unary -, and sin, cos, tan,
/// exp, log, sqrt (found unqualified, after `using std::sin;` for double). Every operation
/// is exact (no truncation): the derivatives are those of the expression evaluated.

#include <cmath>

/// Every loop over the derivatives is unrolled completely (N is small and fixed): the
/// arrays are then indexed by constants and the compiler keeps them in registers instead of
/// copying whole scalars through memory (several times faster at -O2, docs/benchmarks.md).
#define TLQR_UNROLL _Pragma("GCC unroll 64")
/// On the function that evaluates a step in these scalars: every call inside it (the
/// model's Rate, the operators) is inlined into it, so that no scalar crosses a call.
#if defined(__GNUC__)
#define TLQR_FLATTEN __attribute__((flatten))
#else
#define TLQR_FLATTEN
#endif

namespace tlqr {

template <int N>
struct Dual {
  double v;
  double g[N];

  /// Uninitialized, as a double (no zeroing of the temporaries in the inner loops).
  Dual() = default;
  /// A constant.
  Dual(double value) : v(value) {  // NOLINT: implicit, as a double
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) g[i] = 0.0;
  }
  /// Variable k of the N (derivative 1 along k).
  static Dual Variable(double value, int k) {
    Dual d(value);
    d.g[k] = 1.0;
    return d;
  }
  double value() const { return v; }

  /// f(a) from f(a.v) and f'(a.v).
  static Dual Chain(const Dual& a, double f0, double f1) {
    Dual r;
    r.v = f0;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = f1 * a.g[i];
    return r;
  }
  friend Dual operator+(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v + b.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] + b.g[i];
    return r;
  }
  friend Dual operator-(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v - b.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] - b.g[i];
    return r;
  }
  friend Dual operator-(const Dual& a) {
    Dual r;
    r.v = -a.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = -a.g[i];
    return r;
  }
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v * b.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.v * b.g[i] + b.v * a.g[i];
    return r;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    const double inv = 1.0 / b.v;
    Dual r;
    r.v = a.v * inv;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = (a.g[i] - r.v * b.g[i]) * inv;
    return r;
  }
  friend Dual operator+(const Dual& a, double b) {
    Dual r = a;
    r.v += b;
    return r;
  }
  friend Dual operator+(double a, const Dual& b) { return b + a; }
  friend Dual operator-(const Dual& a, double b) { return a + (-b); }
  friend Dual operator-(double a, const Dual& b) { return (-b) + a; }
  friend Dual operator*(const Dual& a, double b) {
    Dual r;
    r.v = a.v * b;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] * b;
    return r;
  }
  friend Dual operator*(double a, const Dual& b) { return b * a; }
  friend Dual operator/(const Dual& a, double b) { return a * (1.0 / b); }
  friend Dual operator/(double a, const Dual& b) {
    const double inv = 1.0 / b.v;
    return Chain(b, a * inv, -a * inv * inv);
  }
  Dual& operator+=(const Dual& b) { return *this = *this + b; }
  Dual& operator-=(const Dual& b) { return *this = *this - b; }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }
  Dual& operator/=(const Dual& b) { return *this = *this / b; }

  friend Dual sin(const Dual& a) { return Chain(a, std::sin(a.v), std::cos(a.v)); }
  friend Dual cos(const Dual& a) { return Chain(a, std::cos(a.v), -std::sin(a.v)); }
  friend Dual tan(const Dual& a) {
    const double c = std::cos(a.v), t = std::sin(a.v) / c;
    return Chain(a, t, 1.0 / (c * c));
  }
  friend Dual exp(const Dual& a) {
    const double e = std::exp(a.v);
    return Chain(a, e, e);
  }
  friend Dual log(const Dual& a) { return Chain(a, std::log(a.v), 1.0 / a.v); }
  friend Dual sqrt(const Dual& a) {
    const double s = std::sqrt(a.v);
    return Chain(a, s, 0.5 / s);
  }
};

template <int N>
struct HyperDual {
  static constexpr int kTriangle = N * (N + 1) / 2;
  double v;
  double g[N];
  double h[kTriangle];  ///< the upper triangle of the second derivatives, row by row

  /// Uninitialized, as a double.
  HyperDual() = default;
  HyperDual(double value) : v(value) {  // NOLINT: implicit, as a double
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) g[i] = 0.0;
    TLQR_UNROLL
    for (int k = 0; k < kTriangle; ++k) h[k] = 0.0;
  }
  static HyperDual Variable(double value, int k) {
    HyperDual d(value);
    d.g[k] = 1.0;
    return d;
  }
  double value() const { return v; }
  /// d^2 / dz_i dz_j, any order of i and j.
  double second(int i, int j) const {
    if (i > j) {
      const int t = i;
      i = j;
      j = t;
    }
    return h[i * N - i * (i - 1) / 2 + (j - i)];
  }

  /// f(a) from f(a.v), f'(a.v) and f''(a.v).
  static HyperDual Chain(const HyperDual& a, double f0, double f1, double f2) {
    HyperDual r;
    r.v = f0;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = f1 * a.g[i];
    int k = 0;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) {
      const double gi = f2 * a.g[i];
      TLQR_UNROLL
      for (int j = i; j < N; ++j, ++k) r.h[k] = f1 * a.h[k] + gi * a.g[j];
    }
    return r;
  }
  friend HyperDual operator+(const HyperDual& a, const HyperDual& b) {
    HyperDual r;
    r.v = a.v + b.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] + b.g[i];
    TLQR_UNROLL
    for (int k = 0; k < kTriangle; ++k) r.h[k] = a.h[k] + b.h[k];
    return r;
  }
  friend HyperDual operator-(const HyperDual& a, const HyperDual& b) {
    HyperDual r;
    r.v = a.v - b.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] - b.g[i];
    TLQR_UNROLL
    for (int k = 0; k < kTriangle; ++k) r.h[k] = a.h[k] - b.h[k];
    return r;
  }
  friend HyperDual operator-(const HyperDual& a) { return a * -1.0; }
  friend HyperDual operator*(const HyperDual& a, const HyperDual& b) {
    HyperDual r;
    r.v = a.v * b.v;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.v * b.g[i] + b.v * a.g[i];
    int k = 0;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) {
      const double ai = a.g[i], bi = b.g[i];
      TLQR_UNROLL
      for (int j = i; j < N; ++j, ++k) r.h[k] = a.v * b.h[k] + b.v * a.h[k] + ai * b.g[j] + bi * a.g[j];
    }
    return r;
  }
  friend HyperDual operator/(const HyperDual& a, const HyperDual& b) {
    const double inv = 1.0 / b.v;
    return a * Chain(b, inv, -inv * inv, 2.0 * inv * inv * inv);
  }
  friend HyperDual operator+(const HyperDual& a, double b) {
    HyperDual r = a;
    r.v += b;
    return r;
  }
  friend HyperDual operator+(double a, const HyperDual& b) { return b + a; }
  friend HyperDual operator-(const HyperDual& a, double b) { return a + (-b); }
  friend HyperDual operator-(double a, const HyperDual& b) { return (-b) + a; }
  friend HyperDual operator*(const HyperDual& a, double b) {
    HyperDual r;
    r.v = a.v * b;
    TLQR_UNROLL
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] * b;
    TLQR_UNROLL
    for (int k = 0; k < kTriangle; ++k) r.h[k] = a.h[k] * b;
    return r;
  }
  friend HyperDual operator*(double a, const HyperDual& b) { return b * a; }
  friend HyperDual operator/(const HyperDual& a, double b) { return a * (1.0 / b); }
  friend HyperDual operator/(double a, const HyperDual& b) {
    const double inv = 1.0 / b.v;
    return Chain(b, a * inv, -a * inv * inv, 2.0 * a * inv * inv * inv);
  }
  HyperDual& operator+=(const HyperDual& b) { return *this = *this + b; }
  HyperDual& operator-=(const HyperDual& b) { return *this = *this - b; }
  HyperDual& operator*=(const HyperDual& b) { return *this = *this * b; }
  HyperDual& operator/=(const HyperDual& b) { return *this = *this / b; }

  friend HyperDual sin(const HyperDual& a) {
    const double s = std::sin(a.v), c = std::cos(a.v);
    return Chain(a, s, c, -s);
  }
  friend HyperDual cos(const HyperDual& a) {
    const double s = std::sin(a.v), c = std::cos(a.v);
    return Chain(a, c, -s, -c);
  }
  friend HyperDual tan(const HyperDual& a) {
    const double c = std::cos(a.v), t = std::sin(a.v) / c, sec2 = 1.0 / (c * c);
    return Chain(a, t, sec2, 2.0 * sec2 * t);
  }
  friend HyperDual exp(const HyperDual& a) {
    const double e = std::exp(a.v);
    return Chain(a, e, e, e);
  }
  friend HyperDual log(const HyperDual& a) {
    const double inv = 1.0 / a.v;
    return Chain(a, std::log(a.v), inv, -inv * inv);
  }
  friend HyperDual sqrt(const HyperDual& a) {
    const double s = std::sqrt(a.v);
    return Chain(a, s, 0.5 / s, -0.25 / (s * a.v));
  }
};

}  // namespace tlqr
