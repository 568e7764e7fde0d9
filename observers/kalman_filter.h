#pragma once
// Kalman filters with fixed-size Eigen types (no heap allocation in a step).
//
// KalmanFilter<N, P>: the linear (time-varying) filter. Each step is
//   predict:  x = F x + u,   P = F P F' + Q                       (u: the input's effect, B u)
//   update:   e = y - H x,   S = H P H' + R,   K = P H' S^-1
//             x = x + K e,   P = (I - K H) P (I - K H)' + K R K'  (Joseph form: stays symmetric
//                                                                 positive definite in rounding)
// F, H, Q, R may change every step (linear time-varying). After each update the innovation e, its
// covariance S, the normalized innovation squared NIS = e' S^-1 e (chi-square with P degrees of
// freedom when the filter is consistent) and the Gaussian log-likelihood are exposed.
//
// SteadyStateKalmanFilter<N, P>: constant F, H, Q, R; the gain from the discrete algebraic Riccati
// equation (solve_filter_dare), so a step is two small matrix-vector products.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <numbers>

namespace emadiag {

template <int N, int P>
class KalmanFilter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  using Measurement = Eigen::Matrix<double, P, 1>;
  using MeasurementMatrix = Eigen::Matrix<double, P, N>;
  using MeasurementCovariance = Eigen::Matrix<double, P, P>;

  KalmanFilter(const Vector& x0, const Matrix& P0) : x_(x0), P_(P0) {}

  void predict(const Matrix& F, const Matrix& Q) {
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + Q;
  }
  /// With an input: x = F x + u (u = B u_k, or any known forcing).
  void predict(const Matrix& F, const Vector& u, const Matrix& Q) {
    x_ = F * x_ + u;
    P_ = F * P_ * F.transpose() + Q;
  }

  /// Extended-filter prediction: the mean propagated by the nonlinear model (x_pred), the
  /// covariance by its Jacobian F.
  void predict_nonlinear(const Vector& x_pred, const Matrix& F, const Matrix& Q) {
    x_ = x_pred;
    P_ = F * P_ * F.transpose() + Q;
  }

  void update(const Measurement& y, const MeasurementMatrix& H, const MeasurementCovariance& R) {
    update_nonlinear(y, H * x_, H, R);
  }

  /// Extended-filter update: y_pred = h(x), H its Jacobian.
  void update_nonlinear(const Measurement& y, const Measurement& y_pred, const MeasurementMatrix& H,
                        const MeasurementCovariance& R) {
    e_ = y - y_pred;
    S_ = H * P_ * H.transpose() + R;
    const Eigen::LLT<MeasurementCovariance> llt(S_);
    // K = P H' S^-1, computed as (S^-1 H P)' since S and P are symmetric.
    const Eigen::Matrix<double, N, P> K = llt.solve(H * P_).transpose();
    x_ += K * e_;
    const Matrix IKH = Matrix::Identity() - K * H;
    P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
    nis_ = e_.dot(llt.solve(e_));
    const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    log_likelihood_ += -0.5 * (nis_ + log_det + P * std::log(2.0 * std::numbers::pi));
  }

  const Vector& x() const { return x_; }
  const Matrix& covariance() const { return P_; }
  const Measurement& innovation() const { return e_; }
  const MeasurementCovariance& innovation_covariance() const { return S_; }
  double nis() const { return nis_; }
  /// Sum over updates of log N(e; 0, S).
  double log_likelihood() const { return log_likelihood_; }
  /// NEES of an error x_true - x: (x_true - x)' P^-1 (x_true - x).
  double nees(const Vector& x_true) const {
    const Vector d = x_true - x_;
    return d.dot(P_.llt().solve(d));
  }

 private:
  Vector x_;
  Matrix P_;
  Measurement e_ = Measurement::Zero();
  MeasurementCovariance S_ = MeasurementCovariance::Identity();
  double nis_ = 0.0, log_likelihood_ = 0.0;
};

/// Result of the filter DARE  P = F P F' - F P H' (H P H' + R)^-1 H P F' + Q  (P: the prior).
template <int N, int M>
struct DareSolution {
  Eigen::Matrix<double, N, N> P;  ///< steady prior covariance
  Eigen::Matrix<double, N, M> K;  ///< steady gain P H' (H P H' + R)^-1
  int iterations = 0;             ///< doubling steps
  double residual = 0.0;          ///< max |DARE(P) - P|, relative to max |P|
  bool converged = false;
};

/// Structured doubling algorithm (Chu, Fan, Lin 2005): quadratic convergence; requires (F, H)
/// detectable and (F, Q^1/2) stabilizable. Not converged within max_iterations: converged = false.
template <int N, int P>
DareSolution<N, P> solve_filter_dare(const Eigen::Matrix<double, N, N>& F,
                                     const Eigen::Matrix<double, P, N>& H,
                                     const Eigen::Matrix<double, N, N>& Q,
                                     const Eigen::Matrix<double, P, P>& R, int max_iterations = 60,
                                     double tolerance = 1e-14) {
  using Mat = Eigen::Matrix<double, N, N>;
  Mat A = F.transpose();
  Mat G = H.transpose() * R.llt().solve(H);
  Mat X = Q;
  DareSolution<N, P> s;
  for (s.iterations = 1; s.iterations <= max_iterations; ++s.iterations) {
    const Eigen::PartialPivLU<Mat> W(Mat::Identity() + G * X);
    const Mat WA = W.solve(A), WG = W.solve(G);
    const Mat X1 = X + A.transpose() * X * WA;
    G = G + A * WG * A.transpose();
    A = A * WA;
    const double change = (X1 - X).cwiseAbs().maxCoeff();
    X = 0.5 * (X1 + X1.transpose());
    if (change <= tolerance * X.cwiseAbs().maxCoeff()) {
      s.converged = true;
      break;
    }
  }
  s.P = X;
  const Eigen::Matrix<double, P, P> S = H * X * H.transpose() + R;
  s.K = S.llt().solve(H * X).transpose();
  const Mat riccati =
      F * X * F.transpose() - F * X * H.transpose() * S.llt().solve(H * X * F.transpose()) + Q;
  s.residual = (riccati - X).cwiseAbs().maxCoeff() / X.cwiseAbs().maxCoeff();
  return s;
}

template <int N, int P>
class SteadyStateKalmanFilter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  SteadyStateKalmanFilter(const Eigen::Matrix<double, N, N>& F,
                          const Eigen::Matrix<double, P, N>& H,
                          const Eigen::Matrix<double, N, P>& K, const Vector& x0)
      : F_(F), H_(H), K_(K), x_(x0) {}
  /// Predict with a known forcing u, then update with y; returns the innovation.
  const Eigen::Matrix<double, P, 1>& step(const Vector& u, const Eigen::Matrix<double, P, 1>& y) {
    x_ = F_ * x_ + u;
    e_ = y - H_ * x_;
    x_ += K_ * e_;
    return e_;
  }
  const Vector& x() const { return x_; }
  const Eigen::Matrix<double, P, 1>& innovation() const { return e_; }

 private:
  Eigen::Matrix<double, N, N> F_;
  Eigen::Matrix<double, P, N> H_;
  Eigen::Matrix<double, N, P> K_;
  Vector x_;
  Eigen::Matrix<double, P, 1> e_ = Eigen::Matrix<double, P, 1>::Zero();
};

}  // namespace emadiag
