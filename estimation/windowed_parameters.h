#pragma once
// The screw's efficiency and the friction re-identified in every window (1 s every 0.5 s, the
// papers' grid), against an identified model: the hybrid classifier's "identified parameters".
//
// With K_t and J from the model and the measured current i, shaft speed omega (omega' by central
// difference) and load F, the torque balance K_t i - J omega' = tau_screw + tau_f is linear in
//   theta = (1 / eta_drive, eta_back, b, tau_c):
//   y = K_t i - J omega' = theta_1 tau_s [motoring] + theta_2 tau_s [back-driven] + theta_3 omega
//                          + theta_4 tanh(omega / omega_eps)
// with tau_s = l F / (2 pi) and "motoring" where tau_s omega >= 0 (the load opposes the motion).
// Least squares per window, with a weak prior at the model's values (precision ridge x the
// diagonal of Phi'Phi) so that a window without back-driving (a constant opposing load) or
// without reversals still has an answer: its eta_back or tau_c stays at the prior.
// A jam or a spall moves eta_drive and the friction; a sensor fault on a thermocouple or an
// accelerometer does not, which is what the classifier can use to tell them apart.
#include <array>
#include <vector>

#include "lib/io/recording_sink.h"
#include "lib/model/ema_model.h"

namespace emadiag {

struct WindowedParameters {
  double end_s = 0;
  double efficiency_drive = 0, efficiency_back = 0;  ///< [-]
  double viscous_friction = 0;                       ///< b [N m s/rad]
  double coulomb_friction = 0;                       ///< tau_c [N m]
};

struct WindowedParameterOptions {
  double hop_s = 0.5;
  double ridge = 1e-3;             ///< prior precision, relative to diag(Phi'Phi)
  double coulomb_smoothing = 1.0;  ///< omega_eps [rad/s]
};

class WindowedParameterEstimator : public RecordingSink {
 public:
  explicit WindowedParameterEstimator(const EmaModel& model, WindowedParameterOptions options = {});
  void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) override;
  void write(std::size_t g, const std::vector<std::span<const double>>& columns) override;
  /// The last sample (backward difference) completes the last hop.
  void end() override;
  const std::vector<WindowedParameters>& windows() const { return windows_; }

 private:
  struct Sums {
    std::array<double, 16> A{};  // Phi'Phi, row-major 4 x 4
    std::array<double, 4> b{};   // Phi'y
  };
  void add_sample(double i, double omega_dot, double omega, double F);
  void close_hop();
  WindowedParameterOptions options_;
  double Kt_, J_, lead_;
  std::array<double, 4> prior_;
  std::size_t group_ = 0, col_i_ = 0, col_w_ = 0, col_F_ = 0;
  double rate_ = 0;
  std::size_t hop_samples_ = 0, in_hop_ = 0, seen_ = 0;
  std::array<double, 3> last_i_{}, last_w_{}, last_F_{};  // samples k-1, k (newest last)
  Sums hop_, previous_;
  bool have_previous_ = false;
  std::vector<WindowedParameters> windows_;
};

}  // namespace emadiag
