#pragma once
// The classical fourth-order Runge-Kutta step, for fixed-step simulation at the sensors' rate.
//
// x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4); the global error is O(h^4) for smooth f. State is
// any type with + and scalar * (fixed-size Eigen vectors in emadiag), so a step allocates nothing.
namespace emadiag {

template <class State, class Derivative>
State rk4_step(const Derivative& f, double t, const State& x, double h) {
  const State k1 = f(t, x);
  const State k2 = f(t + 0.5 * h, State(x + (0.5 * h) * k1));
  const State k3 = f(t + 0.5 * h, State(x + (0.5 * h) * k2));
  const State k4 = f(t + h, State(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace emadiag
