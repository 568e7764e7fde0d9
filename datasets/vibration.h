#pragma once
// Vibration at the accelerometers, synthesized from the mechanics at the fast (24 kHz) rate.
//
// Sources, each a physical consequence of the simulated state:
//   ball pass   a tone at N_bp omega / 2 pi (balls rolling over the raceway), amplitude growing
//               with speed and with the load carried by the balls;
//   motor       torque ripple at 6 p omega / 2 pi (p pole pairs), amplitude proportional to
//   current; friction    broadband excitation with variance proportional to the dissipated power
//               (screw loss + friction): a jam, which lowers the efficiency, raises it;
//   spall       an impulse each time a ball crosses the spall (the shaft angle passes a multiple of
//               2 pi / N_sp), scaled by the load, ringing the structure.
// Friction and spall excitation drive two structural modes (second-order resonators, unit
// white-noise gain); each accelerometer sees every source through its own gain (housing X, Y, Z,
// nut Z) plus its own white sensor noise. Outputs are in m/s^2. doc/model.md lists the values.
#include <array>

#include "lib/random.h"

namespace emadiag {

struct StructuralMode {
  double frequency_hz;
  double damping_ratio;
};

struct VibrationParams {
  double ball_pass_per_rev = 10.4;  ///< ball-pass order of the screw
  int pole_pairs = 4;
  double ripple_order = 6.0;                  ///< torque ripple per electrical revolution
  double ball_pass_g = 0.02;                  ///< at 100 rad/s and no load [g]
  double ball_pass_reference_force_N = 4000;  ///< the tone doubles at this load
  double motor_ripple_g_per_A = 0.0015;
  double friction_g_per_sqrt_W = 0.0063;  ///< broadband excitation sigma per sqrt(dissipated W)
  double spall_impulse_g = 0.6;           ///< impulse at the reference load [g]
  double sensor_noise_g = 0.003;
  std::array<StructuralMode, 2> modes{{{1800.0, 0.04}, {4100.0, 0.03}}};
  /// Gains [axis][source] for axes (x, y, z, nut) and sources (ball pass, motor, mode 1, mode 2).
  std::array<std::array<double, 4>, 4> gains{
      {{0.5, 1.0, 0.8, 0.4}, {0.4, 0.8, 0.6, 0.5}, {0.8, 0.6, 1.0, 0.6}, {1.5, 0.3, 1.2, 1.0}}};
};

struct VibrationInputs {
  double theta, omega, current, load_force;
  double dissipated_power;  ///< screw loss + friction [W]
  double spall_impulse;     ///< 0, or the number of spall crossings in this step (signed ok)
};

class VibrationSynthesizer {
 public:
  VibrationSynthesizer(const VibrationParams& params, double sample_rate_hz, Rng rng);
  /// One fast sample: accelerations (x, y, z, nut) [m/s^2].
  std::array<double, 4> step(const VibrationInputs& in);

 private:
  struct Resonator {
    double a1, a2, b, y1 = 0.0, y2 = 0.0;
    double step(double x) {
      const double y = a1 * y1 + a2 * y2 + b * x;
      y2 = y1;
      y1 = y;
      return y;
    }
  };
  VibrationParams p_;
  Rng rng_;
  std::array<Resonator, 2> modes_;
};

}  // namespace emadiag
