// Kalman filters against published references, the DARE against scipy, and consistency (NEES,
// NIS) over seeded Monte Carlo runs.
#include <gtest/gtest.h>

#include "lib/numerics/chi_square.h"
#include "lib/random.h"
#include "observers/kalman_filter.h"
#include "reference_data.h"

namespace emadiag {
namespace {

using testing::read_matrix_csv;
using testing::reference_path;

// A matrix of the kalman_robot reference.
Eigen::MatrixXd M(const char* file) {
  return read_matrix_csv(reference_path(std::string("kalman_robot/") + file));
}

// pykalman's robot data (reference/kalman_robot): 5 states, 2 outputs, 500 steps, MATLAB's
// filtered means. Row t + 1 of xfilt is the mean after predicting with b[t] and updating with y[t].
TEST(KalmanFilter, ReproducesTheKalmanRobotReferenceTo1e12) {
  const Eigen::Matrix<double, 5, 5> A = M("A.csv"), Q = M("Q.csv"), P0 = M("P0.csv");
  const Eigen::Matrix<double, 2, 5> C = M("C.csv");
  const Eigen::Matrix2d R = M("R.csv");
  const Eigen::Vector2d d = M("d.csv").reshaped();
  const Eigen::Matrix<double, 5, 1> x0 = M("x0.csv").reshaped();
  const Eigen::MatrixXd b = M("b.csv"), y = M("y.csv"), xfilt = M("xfilt.csv");
  ASSERT_EQ(xfilt.rows(), 501);
  KalmanFilter<5, 2> kf(x0, P0);
  double worst = 0.0;
  for (int t = 0; t < 500; ++t) {
    kf.predict(A, b.row(t).transpose(), Q);
    kf.update(y.row(t).transpose() - d, C, R);
    worst = std::max(worst, (kf.x() - xfilt.row(t + 1).transpose()).cwiseAbs().maxCoeff());
  }
  std::printf("kalman_robot: max |x - xfilt| = %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(KalmanFilter, InnovationLogLikelihoodMatchesTheReferenceEmStart) {
  const Eigen::Matrix<double, 5, 5> A = M("A.csv"), P0 = M("P0.csv");
  const Eigen::Matrix<double, 2, 5> C = M("C.csv");
  const Eigen::Vector2d d = M("d.csv").reshaped();
  const Eigen::MatrixXd b = M("b.csv"), y = M("y.csv");
  const double reference = M("ll.csv")(0, 0);
  KalmanFilter<5, 2> kf(Eigen::Matrix<double, 5, 1>::Zero(), P0);
  for (int t = 0; t < 500; ++t) {
    kf.predict(A, b.row(t).transpose(), 10.0 * Eigen::Matrix<double, 5, 5>::Identity());
    kf.update(y.row(t).transpose() - d, C, 10.0 * Eigen::Matrix2d::Identity());
  }
  EXPECT_NEAR(kf.log_likelihood(), -3373.013527495388, 1e-9 * 3373.0);
  EXPECT_NEAR(kf.log_likelihood(), reference, 1e-9 * 3373.0);
}

// A reference DARE solution, from scipy 1.10 (Debian 12 python3-scipy) under /usr/bin/python3:
//   import numpy as np; from scipy.linalg import solve_discrete_are
//   F=np.array([[1,0.1,0.005],[0,1,0.1],[0,0,0.95]]); H=np.array([[1.,0,0],[0,0,1.]])
//   Q=np.array([[1e-4,2e-5,0],[2e-5,1e-3,1e-4],[0,1e-4,1e-2]]);
//   R=np.array([[0.01,0.002],[0.002,0.04]]) P=solve_discrete_are(F.T,H.T,Q,R);
//   K=P@H.T@np.linalg.inv(H@P@H.T+R); print(repr(P), repr(K))
struct DareProblem {
  Eigen::Matrix3d F, Q;
  Eigen::Matrix<double, 2, 3> H;
  Eigen::Matrix2d R;
  DareProblem() {
    F << 1, 0.1, 0.005, 0, 1, 0.1, 0, 0, 0.95;
    H << 1, 0, 0, 0, 0, 1;
    Q << 1e-4, 2e-5, 0, 2e-5, 1e-3, 1e-4, 0, 1e-4, 1e-2;
    R << 0.01, 0.002, 0.002, 0.04;
  }
};

TEST(SteadyStateKalman, DareSolutionEqualsScipy) {
  const DareProblem d;
  Eigen::Matrix3d P_ref;
  P_ref << 0.0034437299830473163, 0.004511674475914221, 0.0008816169495869807,  //
      0.004511674475914221, 0.01202032332000879, 0.0038872711672997646,         //
      0.0008816169495869807, 0.0038872711672997646, 0.023277849990411402;
  Eigen::Matrix<double, 3, 2> K_ref;
  K_ref << 0.2556680550507131, 0.0022895776121796517, 0.32560754171243317, 0.04660390573691637,
      -0.01340361043726443, 0.3684776594806282;
  const auto s = solve_filter_dare<3, 2>(d.F, d.H, d.Q, d.R);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.iterations, 15);  // doubling converges quadratically
  EXPECT_LT(s.residual, 1e-13);
  EXPECT_LT((s.P - P_ref).cwiseAbs().maxCoeff(), 1e-12 * P_ref.cwiseAbs().maxCoeff());
  EXPECT_LT((s.K - K_ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SteadyStateKalman, TimeVaryingFilterConvergesToTheDareGain) {
  const DareProblem d;
  const auto s = solve_filter_dare<3, 2>(d.F, d.H, d.Q, d.R);
  KalmanFilter<3, 2> kf(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (int k = 0; k < 2000; ++k) {
    kf.predict(d.F, d.Q);
    kf.update(Eigen::Vector2d::Zero(), d.H, d.R);
  }
  kf.predict(d.F, d.Q);  // the prior, which is what the DARE gives
  EXPECT_LT((kf.covariance() - s.P).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(SteadyStateKalman, FixedGainFilterTracksLikeTheConvergedFilter) {
  const DareProblem d;
  const auto s = solve_filter_dare<3, 2>(d.F, d.H, d.Q, d.R);
  // Started from the steady posterior (I - K H) P, the time-varying filter's prior after each
  // predict is the DARE's P and its gain the steady one at every step.
  const Eigen::Matrix3d posterior = (Eigen::Matrix3d::Identity() - s.K * d.H) * s.P;
  KalmanFilter<3, 2> kf(Eigen::Vector3d::Zero(), posterior);
  SteadyStateKalmanFilter<3, 2> ss(d.F, d.H, s.K, Eigen::Vector3d::Zero());
  Rng rng(5);
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d y(rng.normal(), rng.normal());
    kf.predict(d.F, d.Q);
    kf.update(y, d.H, d.R);
    const Eigen::Vector2d e = ss.step(Eigen::Vector3d::Zero(), y);
    worst = std::max(worst, (kf.x() - ss.x()).cwiseAbs().maxCoeff());
    EXPECT_LT((e - kf.innovation()).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_LT(worst, 1e-9);
}

// Consistency (Bar-Shalom): a constant-velocity target with white acceleration, position measured.
TEST(KalmanFilter, NeesAndNisInsideTheir95PercentBoundsOver1000Runs) {
  const double h = 0.1, q = 0.5, r = 0.2;
  Eigen::Matrix2d F, Q;
  F << 1, h, 0, 1;
  Q << q * h * h * h / 3, q * h * h / 2, q * h * h / 2, q * h;
  const Eigen::Matrix<double, 1, 2> H(1.0, 0.0);
  const Eigen::Matrix<double, 1, 1> R(r);
  const Eigen::LLT<Eigen::Matrix2d> Lq(Q);
  const int runs = 1000, steps = 100;
  std::vector<double> nees(steps, 0.0), nis(steps, 0.0);
  for (int run = 0; run < runs; ++run) {
    Rng rng = Rng::derive(42, "mc-run-" + std::to_string(run));
    const Eigen::Matrix2d P0 = Eigen::Vector2d(1.0, 0.25).asDiagonal();
    Eigen::Vector2d x(rng.normal() * 1.0, rng.normal() * 0.5);  // x ~ N(0, P0)
    KalmanFilter<2, 1> kf(Eigen::Vector2d::Zero(), P0);
    for (int k = 0; k < steps; ++k) {
      x = F * x + Lq.matrixL() * Eigen::Vector2d(rng.normal(), rng.normal());
      const Eigen::Matrix<double, 1, 1> y(x[0] + std::sqrt(r) * rng.normal());
      kf.predict(F, Q);
      kf.update(y, H, R);
      nees[k] += kf.nees(x);
      nis[k] += kf.nis();
    }
  }
  // Per step, runs * mean ~ chi-square(runs * dim): the two-sided 95 % band.
  const double nees_lo = chi_square_quantile(0.025, 2.0 * runs) / runs,
               nees_hi = chi_square_quantile(0.975, 2.0 * runs) / runs;
  const double nis_lo = chi_square_quantile(0.025, runs) / runs,
               nis_hi = chi_square_quantile(0.975, runs) / runs;
  int nees_in = 0, nis_in = 0;
  double nees_all = 0, nis_all = 0;
  for (int k = 0; k < steps; ++k) {
    nees_in += nees[k] / runs >= nees_lo && nees[k] / runs <= nees_hi;
    nis_in += nis[k] / runs >= nis_lo && nis[k] / runs <= nis_hi;
    nees_all += nees[k];
    nis_all += nis[k];
  }
  std::printf(
      "NEES inside its 95%% band at %d/%d steps, NIS at %d/%d; mean NEES %.4f (2), NIS %.4f (1)\n",
      nees_in, steps, nis_in, steps, nees_all / (runs * steps), nis_all / (runs * steps));
  // 95 % bands: expect about 95 of 100 steps inside; fewer than 88 would be a 3-sigma event.
  EXPECT_GE(nees_in, 88);
  EXPECT_GE(nis_in, 88);
  // Grand means: the steps of one run are correlated, so they are not chi-square with
  // runs * steps dof; a per-step mean has sd sqrt(2 dim / runs) (0.063 for NEES), and the grand
  // mean no more, so +-0.1 is a loose but failing bound for a biased or overconfident filter.
  EXPECT_NEAR(nees_all / (runs * steps), 2.0, 0.1);
  EXPECT_NEAR(nis_all / (runs * steps), 1.0, 0.1);
}

TEST(ChiSquare, QuantilesMatchScipy) {
  // scipy.stats.chi2.ppf / cdf (same scipy as above).
  EXPECT_NEAR(chi_square_quantile(0.975, 1), 5.023886187314888, 1e-10);
  EXPECT_NEAR(chi_square_quantile(0.025, 2000), 1877.9460368153905, 1e-8);
  EXPECT_NEAR(chi_square_quantile(0.975, 5000), 5197.883771923797, 1e-8);
  EXPECT_NEAR(chi_square_quantile(0.999, 1), 10.827566170662733, 1e-9);
  EXPECT_NEAR(chi_square_cdf(3.0, 4), 0.4421745996289252, 1e-14);
}

}  // namespace
}  // namespace emadiag
