#include "observers/ema_ekf.h"

#include "lib/numerics/runge_kutta.h"
#include "observers/ema_linearization.h"

namespace emadiag {

EmaExtendedKalmanFilter::EmaExtendedKalmanFilter(const EmaModel& model, const Eigen::Vector4d& x0,
                                                 const Eigen::Matrix4d& P0, EmaEkfOptions options)
    : model_(model), p_(model.parameters().values()), options_(options), kf_(x0, P0) {
  C_(0, 0) = model.rod_per_radian();
}

void EmaExtendedKalmanFilter::step(double h, double current, double load,
                                   const Eigen::Vector4d& y) {
  const Eigen::Vector4d x = kf_.x();
  auto f = [&](double, const Eigen::Vector4d& s) {
    const auto r = model_.rates<double>(p_, EmaState<double>{s[0], s[1], s[2], s[3]},
                                        EmaInputs<double>{current, load});
    return Eigen::Vector4d(r.derivative.theta, r.derivative.omega, r.derivative.winding_temperature,
                           r.derivative.nut_temperature);
  };
  const Eigen::Vector4d x_pred = rk4_step(f, 0.0, x, h);
  const EmaLinearModel lin = linearize(model_, {x[0], x[1], x[2], x[3]}, {current, load});
  const Eigen::Matrix4d Ah = lin.A * h;
  const Eigen::Matrix4d F = Eigen::Matrix4d::Identity() + Ah + 0.5 * Ah * Ah;
  const Eigen::Vector2d input_var(options_.current_noise_A * options_.current_noise_A,
                                  options_.load_noise_N * options_.load_noise_N);
  // The inputs' sensor noise is white at the sample rate: over a step it adds G Sigma_u G' h^2.
  const Eigen::Matrix4d Q = lin.B * input_var.asDiagonal() * lin.B.transpose() * (h * h) +
                            Eigen::Matrix4d(options_.model_noise.asDiagonal()) * h;
  kf_.predict_nonlinear(x_pred, F, Q);
  const Eigen::Matrix4d R = options_.measurement_sigma.array().square().matrix().asDiagonal();
  kf_.update_nonlinear(y, C_ * kf_.x(), C_, R);
}

}  // namespace emadiag
