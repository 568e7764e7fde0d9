#pragma once
// Lanes and LaneDual: four independent evaluations of the same arithmetic at once.
//
// Lanes is Eigen's fixed-size Array of 4 doubles: element-wise arithmetic and exp in one AVX
// register (two SSE2 ones without AVX). LaneDual<N> is a forward-mode dual number over Lanes: the
// value v and N derivative directions d[k], each per lane,
//
//   (a b)' = a' b + a b',   (a / b)' = (a' - (a / b) b') / b,   exp(a)' = exp(a) a',
//
// so one evaluation of a model over LaneDual<N> gives four values and their N-direction
// gradients. Identification runs its one-step predictions four segments at a time in them: the
// segments are independent, and computing them together is what makes the pass as vectorized as
// numpy's whole-array evaluation, without its temporaries (doc/performance.md).
//
// LaneDual<0> carries no derivatives: the plain four-lane value, with the dual's interface.
// Branches on a value do not exist here: where(mask, a, b) selects per lane.
#include <Eigen/Core>
#include <array>
#include <type_traits>

namespace emadiag {

using Lanes = Eigen::Array<double, 4, 1>;
using LaneMask = Eigen::Array<bool, 4, 1>;

template <int N>
struct LaneDual {
  static constexpr int kDirections = N;
  Lanes v;
  std::array<Lanes, N> d;

  LaneDual() = default;
  LaneDual(double c) : v(Lanes::Constant(c)) { zero_derivatives(); }  // NOLINT: a constant
  LaneDual(const Lanes& c) : v(c) { zero_derivatives(); }             // NOLINT: a constant
  void zero_derivatives() {
    for (Lanes& x : d) x.setZero();
  }
};

template <class T>
inline constexpr bool kIsLaneDual = false;
template <int N>
inline constexpr bool kIsLaneDual<LaneDual<N>> = true;

/// A constant operand of a LaneDual (no derivative): a double, Lanes or an expression of Lanes.
template <class C>
concept LaneConstant = std::is_same_v<C, double> || std::is_base_of_v<Eigen::ArrayBase<C>, C>;

/// The constant as a double or evaluated Lanes.
template <LaneConstant C>
EIGEN_STRONG_INLINE auto lane_constant(const C& c) {
  if constexpr (std::is_same_v<C, double>)
    return c;
  else
    return Lanes(c);
}

template <int N>
EIGEN_STRONG_INLINE LaneDual<N> operator-(const LaneDual<N>& a) {
  LaneDual<N> r;
  r.v = -a.v;
  for (int k = 0; k < N; ++k) r.d[k] = -a.d[k];
  return r;
}

template <int N>
EIGEN_STRONG_INLINE LaneDual<N> operator+(const LaneDual<N>& a, const LaneDual<N>& b) {
  LaneDual<N> r;
  r.v = a.v + b.v;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] + b.d[k];
  return r;
}
template <int N>
EIGEN_STRONG_INLINE LaneDual<N> operator-(const LaneDual<N>& a, const LaneDual<N>& b) {
  LaneDual<N> r;
  r.v = a.v - b.v;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] - b.d[k];
  return r;
}
template <int N>
EIGEN_STRONG_INLINE LaneDual<N> operator*(const LaneDual<N>& a, const LaneDual<N>& b) {
  LaneDual<N> r;
  r.v = a.v * b.v;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * b.v + b.d[k] * a.v;
  return r;
}
template <int N>
EIGEN_STRONG_INLINE LaneDual<N> operator/(const LaneDual<N>& a, const LaneDual<N>& b) {
  LaneDual<N> r;
  const Lanes inv = b.v.inverse();
  r.v = a.v * inv;
  for (int k = 0; k < N; ++k) r.d[k] = (a.d[k] - r.v * b.d[k]) * inv;
  return r;
}

template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator+(const LaneDual<N>& a, const C& c) {
  LaneDual<N> r = a;
  r.v = a.v + lane_constant(c);
  return r;
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator+(const C& c, const LaneDual<N>& a) {
  return a + c;
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator-(const LaneDual<N>& a, const C& c) {
  LaneDual<N> r = a;
  r.v = a.v - lane_constant(c);
  return r;
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator-(const C& c, const LaneDual<N>& a) {
  LaneDual<N> r = -a;
  r.v = lane_constant(c) - a.v;
  return r;
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator*(const LaneDual<N>& a, const C& c) {
  const auto m = lane_constant(c);
  LaneDual<N> r;
  r.v = a.v * m;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * m;
  return r;
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator*(const C& c, const LaneDual<N>& a) {
  return a * c;
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator/(const LaneDual<N>& a, const C& c) {
  if constexpr (std::is_same_v<C, double>)
    return a * (1.0 / c);
  else
    return a * Lanes(Lanes(c).inverse());
}
template <int N, LaneConstant C>
EIGEN_STRONG_INLINE LaneDual<N> operator/(const C& c, const LaneDual<N>& a) {
  LaneDual<N> r;
  const Lanes inv = a.v.inverse();
  r.v = lane_constant(c) * inv;
  for (int k = 0; k < N; ++k) r.d[k] = -r.v * inv * a.d[k];
  return r;
}

template <int N>
EIGEN_STRONG_INLINE LaneDual<N> exp(const LaneDual<N>& a) {
  LaneDual<N> r;
  r.v = a.v.exp();
  for (int k = 0; k < N; ++k) r.d[k] = r.v * a.d[k];
  return r;
}

/// |a|, with the derivative of the lane's sign (+1 at 0).
template <int N>
EIGEN_STRONG_INLINE LaneDual<N> abs(const LaneDual<N>& a) {
  return a * Lanes((a.v >= 0.0).select(Lanes::Constant(1.0), Lanes::Constant(-1.0)));
}

/// Per lane: a where mask holds, else b (value and derivatives).
template <int N>
EIGEN_STRONG_INLINE LaneDual<N> where(const LaneMask& mask, const LaneDual<N>& a,
                                      const LaneDual<N>& b) {
  LaneDual<N> r;
  r.v = mask.select(a.v, b.v);
  for (int k = 0; k < N; ++k) r.d[k] = mask.select(a.d[k], b.d[k]);
  return r;
}

}  // namespace emadiag
