#include <gtest/gtest.h>

#include "lib/random.h"
#include "observers/parity_space.h"

namespace emadiag {
namespace {

struct System {
  Eigen::MatrixXd A{3, 3}, B{3, 2}, C{2, 3}, D{2, 2};
  System() {
    A << 0.9, 0.1, 0.0, -0.05, 0.95, 0.02, 0.0, 0.01, 0.8;
    B << 0.1, 0.0, 0.0, 0.05, 0.02, 0.1;
    C << 1.0, 0.0, 0.5, 0.0, 1.0, 0.0;
    D << 0.0, 0.01, 0.0, 0.0;
  }
};

TEST(ParitySpace, LeftNullSpaceAnnihilatesObservability) {
  const System sys;
  const ParitySpaceResidual ps(sys.A, sys.B, sys.C, sys.D, 3);
  EXPECT_EQ(ps.W().rows(), 2 * 4 - 3);  // p (s + 1) - n for an observable system
  EXPECT_LT((ps.W() * ps.observability()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((ps.W() * ps.W().transpose() - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff(),
            1e-13);
}

TEST(ParitySpace, ZeroOnNoiseFreeFaultFreeDataAndAlongTheFaultDirection) {
  const System sys;
  ParitySpaceResidual ps(sys.A, sys.B, sys.C, sys.D, 3);
  Rng rng(11);
  Eigen::VectorXd x(3);
  x << 1.0, -2.0, 0.5;
  const double bias = 0.3;
  const int onset = 500;
  double worst_clean = 0.0, worst_direction = 0.0;
  const Eigen::VectorXd d = ps.sensor_fault_direction(1);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::VectorXd u = Eigen::Vector2d(std::sin(0.01 * k) + rng.normal(), rng.normal());
    Eigen::VectorXd y = sys.C * x + sys.D * u;
    if (k >= onset) y(1) += bias;  // an additive bias on sensor 1
    x = sys.A * x + sys.B * u;
    if (!ps.push(y, u)) continue;
    if (k < onset) worst_clean = std::max(worst_clean, ps.residual().cwiseAbs().maxCoeff());
    if (k >= onset + 3)  // the whole window is faulty
      worst_direction = std::max(worst_direction, (ps.residual() - bias * d).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_clean, 1e-9);
  EXPECT_GT(d.norm(), 0.05);  // the bias is detectable from this order
  EXPECT_LT(worst_direction, 1e-9);
}

}  // namespace
}  // namespace emadiag
