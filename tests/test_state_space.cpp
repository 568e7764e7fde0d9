#include <gtest/gtest.h>

#include "lib/model/ema_model.h"
#include "observers/ema_linearization.h"
#include "observers/state_space.h"

namespace emadiag {
namespace {

TEST(Discretize, DoubleIntegratorMatchesTheClosedForm) {
  ContinuousStateSpace<2, 1, 1> c;
  c.A << 0, 1, 0, 0;
  c.B << 0, 1;
  c.C << 1, 0;
  c.D << 0;
  const double q = 2.5, h = 0.01;
  const Eigen::Matrix2d Qc = Eigen::Vector2d(0.0, q).asDiagonal();
  const auto d = discretize(c, Qc, h);
  Eigen::Matrix2d phi, Qd;
  phi << 1, h, 0, 1;
  Qd << q * h * h * h / 3, q * h * h / 2, q * h * h / 2, q * h;
  EXPECT_LT((d.A - phi).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(d.B(0), h * h / 2, 1e-18);
  EXPECT_NEAR(d.B(1), h, 1e-16);
  EXPECT_LT((d.Q - Qd).cwiseAbs().maxCoeff(), 1e-15 * q);
  EXPECT_EQ(d.dt, h);
}

TEST(Discretize, FirstOrderLagMatchesTheClosedForm) {
  // x' = -a x + b u + w: Phi = e^{-ah}, Gamma = b (1 - e^{-ah}) / a, Qd = qc (1 - e^{-2ah}) / 2a.
  ContinuousStateSpace<1, 1, 1> c;
  const double a = 3.0, b = 2.0, qc = 0.7, h = 0.05;
  c.A << -a;
  c.B << b;
  c.C << 1;
  c.D << 0;
  const auto d = discretize(c, Eigen::Matrix<double, 1, 1>(qc), h);
  EXPECT_NEAR(d.A(0), std::exp(-a * h), 1e-15);
  EXPECT_NEAR(d.B(0), b * (1 - std::exp(-a * h)) / a, 1e-15);
  EXPECT_NEAR(d.Q(0), qc * (1 - std::exp(-2 * a * h)) / (2 * a), 1e-16);
}

// Central differences of f(x, u) against the automatic-differentiation Jacobians, at operating
// points covering both power-flow directions and an effect-rich model.
TEST(EmaLinearization, JacobiansMatchFiniteDifferences) {
  const EmaModel model({"coulomb_friction", "stribeck_friction", "cogging_torque",
                        "winding_resistance_temperature", "thermal_coupling", "spall"});
  struct Point {
    EmaState<double> x;
    EmaInputs<double> u;
  };
  const Point points[] = {{{1.3, 40.0, 320.0, 305.0}, {8.0, 5000.0}},     // driving
                          {{-0.7, 25.0, 310.0, 300.0}, {-3.0, -6000.0}},  // driving, other way
                          {{2.1, -30.0, 315.0, 302.0}, {-2.0, 4000.0}},   // back-driven
                          {{0.2, 3.0, 300.0, 299.0}, {0.5, 200.0}}};      // slow, light
  for (const Point& pt : points) {
    const EmaLinearModel lin = linearize(model, pt.x, pt.u);
    double xs[6] = {pt.x.theta,           pt.x.omega,   pt.x.winding_temperature,
                    pt.x.nut_temperature, pt.u.current, pt.u.load_force};
    for (int j = 0; j < 6; ++j) {
      const double step = 1e-6 * std::max(1.0, std::abs(xs[j]));
      auto f_at = [&](double delta) {
        double v[6];
        std::copy(xs, xs + 6, v);
        v[j] += delta;
        return ema_derivative(model, {v[0], v[1], v[2], v[3]}, {v[4], v[5]});
      };
      const Eigen::Vector4d fd = (f_at(step) - f_at(-step)) / (2 * step);
      const Eigen::Vector4d ad =
          j < 4 ? Eigen::Vector4d(lin.A.col(j)) : Eigen::Vector4d(lin.B.col(j - 4));
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(ad[i], fd[i], 1e-6 * std::max(1.0, std::abs(fd[i])))
            << "d f" << i << " / d v" << j << " at omega " << pt.x.omega;
    }
  }
}

TEST(EmaLinearization, OutputMapIsLeadOverTwoPi) {
  const EmaModel model;
  const EmaLinearModel lin = linearize(model, {0, 10, 300, 300}, {1, 100});
  EXPECT_DOUBLE_EQ(lin.C(0, 0), 0.00508 / (2 * M_PI));
  EXPECT_EQ(lin.C(1, 1), 1.0);
  EXPECT_EQ(lin.A(0, 1), 1.0);
  // The speed's own pole is -(b + d tau_screw / d omega) / J: negative (stable).
  EXPECT_LT(lin.A(1, 1), 0.0);
}

}  // namespace
}  // namespace emadiag
