#pragma once
// The scalars the residual passes are templated on (EmaOutputError): double where nothing is
// differentiated, a Dual (fixed or dynamic width) for Jacobians, a LaneDual for four one-step
// segments at once; how the model's parameters become such scalars, and the dispatch to the
// cheapest one for a number of derivative directions. Internal to the estimation layer.
#include <Eigen/Core>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "lib/error.h"
#include "lib/model/ema_model.h"
#include "lib/numerics/lane_dual.h"

namespace emadiag::detail {

// The free parameters' indices 0 .. n-1.
inline std::vector<int> all_columns(int n) {
  std::vector<int> c(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) c[static_cast<std::size_t>(j)] = j;
  return c;
}

// Two states stepped together by rk4_step (lib/numerics/runge_kutta.h): the winding and nut
// temperatures.
template <class S>
struct StatePair {
  S first, second;
};
template <class S>
StatePair<S> operator+(const StatePair<S>& x, const StatePair<S>& y) {
  return {x.first + y.first, x.second + y.second};
}
template <class S>
StatePair<S> operator*(double c, const StatePair<S>& x) {
  return {c * x.first, c * x.second};
}

// A scalar of the pass: double where nothing is differentiated, a Dual with nd zero directions
// (a fixed-width Dual has all its N).
template <class S>
S constant(double v, int nd) {
  if constexpr (std::is_same_v<S, double> || kIsLaneDual<S>) {
    return S(v);
  } else {
    using D = typename S::DerType;
    if constexpr (D::SizeAtCompileTime == Eigen::Dynamic)
      return S(v, D::Zero(nd));
    else
      return S(v, D::Zero());
  }
}

// Model parameter vector as scalars, the free ones at q; free parameter columns[d] seeded with
// direction d.
template <class S>
std::vector<S> pass_parameters(const EmaModel& m, const Eigen::VectorXd& q,
                               const std::vector<int>& free, int nd,
                               const std::vector<int>& columns) {
  std::vector<double> values = m.parameters().values();
  for (std::size_t j = 0; j < free.size(); ++j)
    values[static_cast<std::size_t>(free[j])] = q[static_cast<Eigen::Index>(j)];
  std::vector<S> p;
  for (double v : values) p.push_back(constant<S>(v, nd));
  if constexpr (kIsLaneDual<S>)
    EMADIAG_CHECK(columns.size() <= static_cast<std::size_t>(S::kDirections),
                  "one lane direction per seeded parameter");
  for (std::size_t d = 0; d < columns.size(); ++d) {
    S& x = p[static_cast<std::size_t>(free[static_cast<std::size_t>(columns[d])])];
    if constexpr (kIsLaneDual<S>) {
      if constexpr (S::kDirections > 0) x.d[d] = Lanes::Ones();
    } else if constexpr (!std::is_same_v<S, double>) {
      x.derivatives()[static_cast<Eigen::Index>(d)] = 1.0;
    }
  }
  return p;
}

// Calls pass(S{}) with the cheapest scalar that carries `width` derivative directions.
template <class Pass>
auto with_directions(int width, Pass pass) {
  if (width == 0) return pass(0.0);
  if (width <= 8) return pass(Dual8());
  if (width <= 16) return pass(Dual16());
  return pass(Dual());
}

// The value of a parameter scalar (the same in every lane of a LaneDual).
template <class S>
double parameter_value(const S& x) {
  if constexpr (kIsLaneDual<S>)
    return x.v[0];
  else
    return value_of(x);
}

// A sum's value and derivative d (over the four lanes of a LaneDual).
template <class S>
double total_value(const S& x) {
  if constexpr (kIsLaneDual<S>)
    return x.v.sum();
  else
    return value_of(x);
}
template <class S>
double total_derivative(const S& x, int d) {
  if constexpr (kIsLaneDual<S>)
    return x.d[static_cast<std::size_t>(d)].sum();
  else
    return x.derivatives()[d];
}

// f() with everything it calls inlined into it (GCC's flatten). Not in the sanitizer build
// (EMADIAG_SANITIZE): flattening the instrumented Jacobian passes made this file take over 40 CPU
// minutes to compile, and the attribute changes speed only.
template <class F>
#ifndef EMADIAG_NO_FLATTEN
[[gnu::flatten]]
#endif
bool flattened(const F& f) {
  return f();
}

// Calls f(std::integral_constant<int, n>) for n in [N, 8]. With directions (n > 0) the call is
// flattened: the LaneDual arithmetic of a Jacobian pass inlined into one loop runs twice as fast;
// the plain pass (n = 0) runs 10 % slower so (both measured, doc/performance.md), and is not.
template <int N = 0, class F>
bool with_lane_width(int n, F f) {
  if constexpr (N > 8) {
    EMADIAG_CHECK(false, "at most 8 lane directions");
    return false;
  } else {
    if (n != N) return with_lane_width<N + 1>(n, f);
    const auto call = [&] { return f(std::integral_constant<int, N>()); };
    if constexpr (N > 0)
      return flattened(call);
    else
      return call();
  }
}

}  // namespace emadiag::detail
