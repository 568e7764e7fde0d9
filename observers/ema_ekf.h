#pragma once
// An extended Kalman filter on the nonlinear EMA model.
//
// State x = [theta, omega, T_w, T_n]; inputs the measured current and load (held over a step);
// measurements y = [rod position, shaft speed, T_w (RTD), T_n (thermocouple)] = C x.
//   predict  x^- = RK4 of f(x, u) over h;  F = I + A h + (A h)^2 / 2, A = df/dx by automatic
//            differentiation at x;  Q = G Sigma_u G' h + Q_model h, G = df/du (the inputs' sensor
//            noise enters as process noise)
//   update   the Joseph-form update of KalmanFilter with H = C
// The innovations are the filter's residuals: with the model right and the noise levels right, the
// NIS is chi-square with 4 degrees of freedom.
#include "lib/model/ema_model.h"
#include "observers/kalman_filter.h"

namespace emadiag {

struct EmaEkfOptions {
  double current_noise_A = 0.05;  ///< sigma of the current input's sensor
  double load_noise_N = 20.0;     ///< sigma of the load input's sensor
  Eigen::Vector4d measurement_sigma{5e-6, 0.05, 0.05, 0.1};  ///< position, speed, T_w, T_n
  /// Model error spectral densities per state [unit^2/s]: small, for unmodelled drift.
  Eigen::Vector4d model_noise{1e-12, 1e-2, 1e-6, 1e-6};
};

class EmaExtendedKalmanFilter {
 public:
  EmaExtendedKalmanFilter(const EmaModel& model, const Eigen::Vector4d& x0,
                          const Eigen::Matrix4d& P0, EmaEkfOptions options = {});
  /// One sample: predict over h with inputs (current, load), then update with y.
  void step(double h, double current, double load, const Eigen::Vector4d& y);
  const KalmanFilter<4, 4>& filter() const { return kf_; }

 private:
  const EmaModel& model_;
  std::vector<double> p_;
  EmaEkfOptions options_;
  KalmanFilter<4, 4> kf_;
  Eigen::Matrix4d C_ = Eigen::Matrix4d::Identity();
};

}  // namespace emadiag
