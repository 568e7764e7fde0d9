// The Kalman step allocates nothing: this file (its own executable) is compiled with Eigen's
// runtime malloc guard switched on and with eigen_assert throwing even in a Release build, so an
// allocation inside a guarded region fails the test instead of passing silently.
#include <stdexcept>
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  if (!(x)) throw std::runtime_error("Eigen assertion failed: " #x)

#include <gtest/gtest.h>

#include "observers/kalman_filter.h"

namespace emadiag {
namespace {

template <int N, int P>
void guarded_steps() {
  using KF = KalmanFilter<N, P>;
  typename KF::Matrix F = KF::Matrix::Identity(), Q = 1e-3 * KF::Matrix::Identity();
  F.diagonal(1).setConstant(0.01);
  typename KF::MeasurementMatrix H = KF::MeasurementMatrix::Zero();
  for (int i = 0; i < P; ++i) H(i, i) = 1.0;
  const typename KF::MeasurementCovariance R = 0.1 * KF::MeasurementCovariance::Identity();
  KF kf(KF::Vector::Zero(), KF::Matrix::Identity());
  const typename KF::Measurement y = KF::Measurement::Constant(0.5);
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 100; ++k) {
    kf.predict(F, Q);
    kf.update(y, H, R);
  }
  const double nis = kf.nis();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(nis, 0.0);
}

TEST(KalmanNoMalloc, PredictUpdateAllocateNothing) {
  EXPECT_NO_THROW((guarded_steps<2, 1>()));
  EXPECT_NO_THROW((guarded_steps<4, 2>()));
  EXPECT_NO_THROW((guarded_steps<6, 3>()));
}

TEST(KalmanNoMalloc, TheGuardCatchesAnAllocation) {
  Eigen::internal::set_is_malloc_allowed(false);
  bool caught = false;
  try {
    Eigen::MatrixXd m(10, 10);
    m.setZero();
  } catch (const std::runtime_error&) {
    caught = true;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(caught);
}

}  // namespace
}  // namespace emadiag
