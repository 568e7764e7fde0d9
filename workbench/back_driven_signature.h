#pragma once
// Does the residual show a back-driven efficiency of its own? The physical signature test explain
// applies before it names an effect that acts only while the load back-drives the screw
// (efficiency asymmetry).
//
// A back-driven efficiency the model lacks changes the screw's torque by tau_s (eta_b' - eta_b)
// wherever the load back-drives the motor, in proportion to the load torque tau_s, far from the
// power flow's switch as much as near it. A misfit of the switch itself (a sharper or shifted
// switch) acts only within a few watts of P = tau_s omega = 0. So the test takes the rows whose
// power is back-driven beyond `far_power_W` and asks whether the weighted one-step speed residual
// there correlates with the load torque's sign: z = mean(r sign(tau_s)) / (s / sqrt(f n)).
#include "estimation/model_fit.h"

namespace emadiag {

struct BackDrivenSignature {
  double far_power_W = 0;
  std::size_t rows = 0;  ///< back-driven speed rows beyond far_power_W
  double z = 0;          ///< of r sign(tau_s) over them
  bool holds(double z_accept = 3.0) const { return std::abs(z) > z_accept; }
};

/// rod_per_radian l / 2 pi turns the load into the load torque tau_s.
BackDrivenSignature back_driven_signature(const ModelFit& fit, double rod_per_radian,
                                          double far_power_W, double effective_fraction);

}  // namespace emadiag
