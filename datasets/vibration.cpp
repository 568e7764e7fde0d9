#include "datasets/vibration.h"

#include <cmath>

#include "lib/units.h"

namespace emadiag {

VibrationSynthesizer::VibrationSynthesizer(const VibrationParams& params, double sample_rate_hz,
                                           Rng rng)
    : p_(params), rng_(rng) {
  for (std::size_t m = 0; m < modes_.size(); ++m) {
    const double w = 2.0 * M_PI * p_.modes[m].frequency_hz / sample_rate_hz;
    const double r = std::exp(-p_.modes[m].damping_ratio * w);
    const double a1 = 2.0 * r * std::cos(w), a2 = -r * r;
    // White-noise variance gain of 1 / (1 - a1 z^-1 - a2 z^-2) is
    // (1 - a2) / ((1 + a2) ((1 - a2)^2 - a1^2)); b normalizes it to one.
    const double gain = (1.0 - a2) / ((1.0 + a2) * ((1.0 - a2) * (1.0 - a2) - a1 * a1));
    modes_[m] = Resonator{a1, a2, 1.0 / std::sqrt(gain)};
  }
}

std::array<double, 4> VibrationSynthesizer::step(const VibrationInputs& in) {
  const double speed = std::abs(in.omega);
  const double load = std::abs(in.load_force) / p_.ball_pass_reference_force_N;
  const double ball =
      p_.ball_pass_g * (speed / 100.0) * (1.0 + load) * std::sin(p_.ball_pass_per_rev * in.theta);
  const double motor = p_.motor_ripple_g_per_A * std::abs(in.current) *
                       std::sin(p_.ripple_order * p_.pole_pairs * in.theta);
  const double excitation =
      p_.friction_g_per_sqrt_W * std::sqrt(std::max(in.dissipated_power, 0.0)) * rng_.normal() +
      p_.spall_impulse_g * (1.0 + load) * std::abs(in.spall_impulse);
  const double m1 = modes_[0].step(excitation);
  const double m2 = modes_[1].step(excitation);
  std::array<double, 4> out{};
  for (std::size_t axis = 0; axis < 4; ++axis) {
    const auto& g = p_.gains[axis];
    out[axis] = kStandardGravity * (g[0] * ball + g[1] * motor + g[2] * m1 + g[3] * m2 +
                                    p_.sensor_noise_g * rng_.normal());
  }
  return out;
}

}  // namespace emadiag
