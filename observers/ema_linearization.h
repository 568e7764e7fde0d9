#pragma once
// The EMA model linearized about an operating point, by forward-mode automatic differentiation
// through the same code the simulator runs (lib/model/ema_model.h):
//   d/dt [theta, omega, T_w, T_n] = f(x, u),  u = [current, load force]
//   A = df/dx,  B = df/du  (exact to rounding)
//   y = [rod position, shaft speed, T_w, T_n] = C x  (C = diag(l / 2 pi, 1, 1, 1)), D = 0.
#include "lib/model/ema_model.h"
#include "observers/state_space.h"

namespace emadiag {

using EmaLinearModel = ContinuousStateSpace<4, 2, 4>;

EmaLinearModel linearize(const EmaModel& model, const EmaState<double>& x,
                         const EmaInputs<double>& u);

/// f(x, u) at a point, as a vector (the operating point's drift, for the affine term).
Eigen::Vector4d ema_derivative(const EmaModel& model, const EmaState<double>& x,
                               const EmaInputs<double>& u);

}  // namespace emadiag
