// The classifier layer: the MLP's gradient, RPROP against PyTorch, Nguyen-Widrow, the ensemble's
// determinism, the decision rule, the papers' metrics and Student's t.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "classifier/diagnosis_metrics.h"
#include "classifier/ensemble.h"
#include "classifier/mlp.h"
#include "classifier/rprop.h"
#include "lib/error.h"
#include "lib/numerics/student_t.h"

namespace emadiag {
namespace {

// The tiny problem of tests/data/rprop_torch_reference.py (same closed forms).
constexpr int kInputs = 4, kSamples = 12;
double theta0(int i) {
  return 0.5 * std::sin(1.0 + 0.7 * i);
}
Eigen::MatrixXd tiny_inputs() {
  Eigen::MatrixXd X(kInputs, kSamples);
  for (int j = 0; j < kSamples; ++j)
    for (int i = 0; i < kInputs; ++i) X(i, j) = std::cos(0.3 * (i + 1) * (j + 1)) + 0.1 * i;
  return X;
}
Eigen::MatrixXd tiny_targets() {
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(7, kSamples);
  for (int j = 0; j < kSamples; ++j) T(j % 7, j) = 1.0;
  return T;
}
Mlp tiny_network() {
  MlpShape shape;
  shape.inputs = kInputs;
  Mlp net(shape);
  for (Eigen::Index i = 0; i < net.theta().size(); ++i)
    net.theta()[i] = theta0(static_cast<int>(i));
  return net;
}

TEST(Mlp, GradientMatchesCentralDifferences) {
  Mlp net = tiny_network();
  const Eigen::MatrixXd X = tiny_inputs(), T = tiny_targets();
  Eigen::VectorXd g, unused;
  net.loss_and_gradient(X, T, g);
  double worst = 0;
  for (Eigen::Index i = 0; i < net.theta().size(); ++i) {
    const double h = 1e-6, keep = net.theta()[i];
    net.theta()[i] = keep + h;
    const double up = net.loss_and_gradient(X, T, unused);
    net.theta()[i] = keep - h;
    const double down = net.loss_and_gradient(X, T, unused);
    net.theta()[i] = keep;
    worst = std::max(worst, std::abs((up - down) / (2 * h) - g[i]));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Mlp, LossIsTheMeanSquaredErrorOfPredict) {
  const Mlp net = tiny_network();
  const Eigen::MatrixXd X = tiny_inputs(), T = tiny_targets();
  Eigen::VectorXd g;
  EXPECT_NEAR(net.loss_and_gradient(X, T, g), (net.predict(X) - T).squaredNorm() / 84.0, 1e-15);
  // tansig through exp equals std::tanh
  MlpShape one{1, {1}, {Activation::kTansig}};
  Mlp t(one);
  t.theta() << 1.0, 0.0;
  Eigen::MatrixXd z(1, 3);
  z << -3.0, 0.2, 5.0;
  const Eigen::MatrixXd y = t.predict(z);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(y(0, k), std::tanh(z(0, k)), 1e-15);
}

// PyTorch's torch.optim.Rprop, same initial weights, data and variant (iRprop-): every weight after
// each of 20 epochs. Reference: tests/data/rprop_torch_reference.py (python3-torch 1.13).
TEST(Rprop, MatchesTorchOptimRpropEveryEpoch) {
  std::ifstream in(std::string(EMADIAG_SOURCE_DIR) + "/tests/data/rprop_torch_reference.csv");
  ASSERT_TRUE(in) << "tests/data/rprop_torch_reference.csv";
  std::vector<std::vector<double>> reference;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    reference.push_back(row);
  }
  ASSERT_EQ(reference.size(), 20u);
  Mlp net = tiny_network();
  RpropOptions options;
  options.epochs = 20;
  double worst = 0, moved = 0;
  train_rprop(net, tiny_inputs(), tiny_targets(), options, [&](int e, const Mlp& n) {
    const auto& ref = reference[static_cast<std::size_t>(e - 1)];
    ASSERT_EQ(ref.size(), static_cast<std::size_t>(n.theta().size() + 1));
    EXPECT_EQ(ref[0], e);
    for (Eigen::Index i = 0; i < n.theta().size(); ++i) {
      worst = std::max(worst, std::abs(n.theta()[i] - ref[static_cast<std::size_t>(i + 1)]));
      moved = std::max(moved, std::abs(n.theta()[i] - theta0(static_cast<int>(i))));
    }
  });
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(moved, 0.5);  // the weights did travel: the comparison is not of the start
  std::printf("RPROP vs torch.optim.Rprop over 20 epochs: max |dw| = %.3g\n", worst);
}

TEST(Rprop, LearnsASeparableProblemAndRejectsBadOptions) {
  // two Gaussian blobs, 2 classes
  Rng rng(7);
  Eigen::MatrixXd X(2, 200);
  std::vector<int> labels;
  for (int j = 0; j < 200; ++j) {
    const int c = j % 2;
    X(0, j) = (c ? 2.0 : -2.0) + rng.normal();
    X(1, j) = rng.normal();
    labels.push_back(c);
  }
  EnsembleOptions o;
  o.networks = 3;
  o.shape = MlpShape{2, {4, 2}, {Activation::kTansig, Activation::kLogsig}};
  const Ensemble e = train_ensemble(X, labels, o);
  for (const auto& decided : e.decide(X)) {
    int right = 0;
    for (std::size_t j = 0; j < decided.size(); ++j) right += decided[j] == labels[j];
    EXPECT_GT(right, 190);  // the Bayes error of these blobs is 2.3 %
  }
  for (const auto& s : e.training) EXPECT_LT(s.final_loss, 0.25 * s.initial_loss);
  RpropOptions bad;
  bad.eta_minus = 1.5;
  Mlp net(o.shape);
  EXPECT_THROW(train_rprop(net, X, Eigen::MatrixXd::Zero(2, 200), bad), InputError);
  o.networks = 0;
  EXPECT_THROW(train_ensemble(X, labels, o), InputError);
}

// Validation targets opposite to the training ones: every step that fits the training set spoils
// the validation set, so the best epoch is the start, and training stops max_failures epochs
// later with the network back at its initial weights. With the same targets the validation mse
// falls with the training mse, and the 20 epochs run.
TEST(Rprop, AValidationStopReturnsTheBestEpochsWeights) {
  const Eigen::MatrixXd X = tiny_inputs(), T = tiny_targets();
  RpropOptions options;
  options.epochs = 20;
  ValidationSet opposite{X, Eigen::MatrixXd::Ones(T.rows(), T.cols()) - T, 4};
  Mlp net = tiny_network();
  const Eigen::VectorXd start = net.theta();
  RpropSummary s = train_rprop(net, X, T, options, {}, &opposite);
  EXPECT_EQ(s.best_epoch, 0);
  EXPECT_EQ(s.epochs, 4);
  ASSERT_EQ(s.validation_loss.size(), 5u);
  for (std::size_t e = 1; e < 5; ++e) EXPECT_GT(s.validation_loss[e], s.validation_loss[0]);
  EXPECT_EQ(net.theta(), start);

  ValidationSet same{X, T, 4};
  net = tiny_network();
  std::vector<Eigen::VectorXd> theta{net.theta()};
  s = train_rprop(
      net, X, T, options, [&](int, const Mlp& n) { theta.push_back(n.theta()); }, &same);
  ASSERT_EQ(s.validation_loss.size(), static_cast<std::size_t>(s.epochs + 1));
  const auto best = std::min_element(s.validation_loss.begin(), s.validation_loss.end());
  EXPECT_EQ(s.best_epoch, best - s.validation_loss.begin());
  EXPECT_GT(s.best_epoch, 10);
  EXPECT_EQ(net.theta(), theta[static_cast<std::size_t>(s.best_epoch)]);
  // same data: the best validation mse is the training mse of the weights returned
  EXPECT_NEAR(*best, (net.predict(X) - T).squaredNorm() / static_cast<double>(T.size()), 1e-15);
  ValidationSet none{X, T, 0};
  EXPECT_THROW(train_rprop(net, X, T, options, {}, &none), InputError);
}

// With early stopping too (validation_fraction > 0), where each network holds out its own share
// of the samples; a share of 0.5 or more is refused.
TEST(Ensemble, SameSeedSameNetworksWhateverTheThreads) {
  const Eigen::MatrixXd X = tiny_inputs();
  std::vector<int> labels;
  for (int j = 0; j < kSamples; ++j) labels.push_back(j % 7);
  for (const double fraction : {0.0, 0.25}) {
    SCOPED_TRACE(fraction);
    EnsembleOptions o;
    o.networks = 4;
    o.rprop.epochs = 10;
    o.validation_fraction = fraction;
    o.max_validation_failures = 3;
    o.threads = 1;
    const Ensemble a = train_ensemble(X, labels, o);
    o.threads = 3;
    const Ensemble b = train_ensemble(X, labels, o);
    o.seed = 2;
    const Ensemble c = train_ensemble(X, labels, o);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(a.networks[k].theta(), b.networks[k].theta());
      EXPECT_NE(a.networks[k].theta(), c.networks[k].theta());
      EXPECT_EQ(a.training[k].validation_loss.size(),
                fraction > 0 ? static_cast<std::size_t>(a.training[k].epochs + 1) : 0u);
    }
    EXPECT_NE(a.networks[0].theta(), a.networks[1].theta());
  }
  EnsembleOptions o;
  o.validation_fraction = 0.5;
  EXPECT_THROW(train_ensemble(X, labels, o), InputError);
  o.validation_fraction = 0.01;  // of 12 samples: none held out, nothing to stop on
  EXPECT_THROW(train_ensemble(X, labels, o), InputError);
  // Bad options found inside the worker threads reach the caller as the error they are.
  o.validation_fraction = 0.25;
  o.max_validation_failures = 0;
  o.threads = 3;
  EXPECT_THROW(train_ensemble(X, labels, o), InputError);
  o.max_validation_failures = 6;
  o.rprop.eta_minus = 1.5;
  EXPECT_THROW(train_ensemble(X, labels, o), InputError);
}

TEST(NguyenWidrow, RowsHaveLengthBetaInTheStandardizedRange) {
  MlpShape shape;
  shape.inputs = 9;
  Mlp net(shape);
  Rng rng(3);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(9, -1.0), hi = Eigen::VectorXd::Ones(9);
  net.initialize(lo, hi, rng);
  const double beta = 0.7 * std::pow(9.0, 1.0 / 9.0);
  for (int j = 0; j < 9; ++j) EXPECT_NEAR(net.W(0).row(j).norm(), beta, 1e-12);
  EXPECT_LE(net.b(0).cwiseAbs().maxCoeff(), beta);
  // a range [0, 4] doubles nothing but halves the weights and moves the biases to the centre
  Mlp wide(shape);
  Rng rng2(3);
  wide.initialize(Eigen::VectorXd::Zero(9), Eigen::VectorXd::Constant(9, 4.0), rng2);
  EXPECT_NEAR((wide.W(0) - 0.5 * net.W(0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((wide.b(0) - (net.b(0) - wide.W(0) * Eigen::VectorXd::Constant(9, 2.0))).norm(), 0,
              1e-12);
}

// Both scalings on a hand-made training set: the standardized inputs have mean 0 and sd 1;
// mapminmax puts each input's training extremes at -1 and +1 (MATLAB's default) and a constant
// input at 0.
TEST(InputScaling, StandardizeAndMapMinMaxOnTheirTrainingSet) {
  Eigen::MatrixXd X(3, 4);
  X << 1, 2, 3, 10,    //
      -5, -5, -5, -5,  //
      0.5, 0.25, 0.75, 0.5;
  const Eigen::MatrixXd Z = Standardizer::fit(X).apply(X);
  EXPECT_NEAR(Z.row(0).mean(), 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt((Z.row(0).array().square().sum()) / 3.0), 1.0, 1e-12);
  const Eigen::MatrixXd M = Standardizer::fit(X, InputScaling::kMapMinMax).apply(X);
  EXPECT_DOUBLE_EQ(M(0, 0), -1.0);
  EXPECT_DOUBLE_EQ(M(0, 3), 1.0);
  EXPECT_DOUBLE_EQ(M(0, 1), -1.0 + 2.0 / 9.0);
  EXPECT_EQ(M.row(1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(M(2, 1), -1.0);
  EXPECT_DOUBLE_EQ(M(2, 2), 1.0);
  // a test input twice the training maximum lands at 3 whatever the scaling's offset
  Eigen::MatrixXd far(3, 1);
  far << 19, -5, 0.5;
  EXPECT_DOUBLE_EQ(Standardizer::fit(X, InputScaling::kMapMinMax).apply(far)(0, 0), 3.0);
}

TEST(Decision, OneClassOverTheThresholdOrNonIdentified) {
  Eigen::VectorXd y(7);
  y << 0.1, 0.9, 0.2, 0, 0, 0, 0;
  EXPECT_EQ(decide_class(y, 0.5), 1);
  y[4] = 0.6;
  EXPECT_EQ(decide_class(y, 0.5), kNonIdentified);
  y.setConstant(0.3);
  EXPECT_EQ(decide_class(y, 0.5), kNonIdentified);
}

// The committee decides on the weighted mean of its members' outputs: two members who each name a
// different class alone, or agree on nothing, against hand-computed means.
TEST(Committee, DecidesOnTheWeightedMeanOfItsMembersOutputs) {
  Eigen::MatrixXd a(2, 3), b(2, 3);
  a << 0.9, 0.6, 0.9,  //
      0.1, 0.0, 0.8;
  b << 0.2, 0.6, 0.1,  //
      0.7, 0.3, 0.0;
  // equal weights: (0.55, 0.4) -> 0; (0.6, 0.15) -> 0; (0.5, 0.4): 0.5 is not over 0.5 -> NI
  EXPECT_EQ(decide_committee({a, b}, Eigen::Vector2d(1, 1), 0.5),
            (std::vector<int>{0, 0, kNonIdentified}));
  // b drawn three times: (0.375, 0.55) -> 1; (0.6, 0.225) -> 0; (0.3, 0.2) -> NI
  EXPECT_EQ(decide_committee({a, b}, Eigen::Vector2d(1, 3), 0.5),
            (std::vector<int>{1, 0, kNonIdentified}));
  // a member drawn no times does not count
  EXPECT_EQ(decide_committee({a, b}, Eigen::Vector2d(0, 2), 0.5),
            (std::vector<int>{1, 0, kNonIdentified}));
}

// On a trained ensemble, the whole committee is the decision rule on the mean of the networks'
// predictions; bootstrap weights are counts of `members` draws, the same for the same generator.
TEST(Committee, OfATrainedEnsembleAndItsBootstrapWeights) {
  const Eigen::MatrixXd X = tiny_inputs();
  std::vector<int> labels;
  for (int j = 0; j < kSamples; ++j) labels.push_back(j % 7);
  EnsembleOptions o;
  o.networks = 5;
  o.rprop.epochs = 30;
  const Ensemble e = train_ensemble(X, labels, o);
  const std::vector<Eigen::MatrixXd> Y = e.member_outputs(X);
  ASSERT_EQ(Y.size(), 5u);
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(7, X.cols());
  for (const Mlp& net : e.networks) mean += net.predict(e.standardizer.apply(X)) / 5.0;
  const std::vector<int> committee = decide_committee(Y, Eigen::VectorXd::Ones(5), e.threshold);
  for (Eigen::Index j = 0; j < X.cols(); ++j)
    EXPECT_EQ(committee[static_cast<std::size_t>(j)], decide_class(mean.col(j), e.threshold));
  const auto decided = e.decide(X);
  for (std::size_t k = 0; k < 5; ++k) {
    Eigen::VectorXd only = Eigen::VectorXd::Zero(5);
    only[static_cast<Eigen::Index>(k)] = 1;
    EXPECT_EQ(decide_committee(Y, only, e.threshold), decided[k]);  // a committee of one
  }
  Rng r1(7), r2(7);
  for (int b = 0; b < 20; ++b) {
    const Eigen::VectorXd w = bootstrap_member_weights(5, r1);
    EXPECT_EQ(w.sum(), 5.0);
    EXPECT_GE(w.minCoeff(), 0.0);
    EXPECT_EQ(w, bootstrap_member_weights(5, r2));
  }
}

// Many committees at once, through blocks of samples (600: two whole blocks of 256 and a part),
// decide as each would alone on its weighted mean.
TEST(Committee, ManyAtOnceDecideAsEachAlone) {
  Rng rng(11);
  std::vector<Eigen::MatrixXd> Y(4, Eigen::MatrixXd(7, 600));
  for (auto& y : Y)
    for (Eigen::Index k = 0; k < y.size(); ++k) y.data()[k] = rng.uniform();
  Eigen::MatrixXd W(4, 3);
  W << 1, 0, 2,  //
      1, 3, 0,   //
      1, 1, 1,   //
      1, 0, 1;
  const auto all = decide_committees(Y, W, 0.5);
  ASSERT_EQ(all.size(), 3u);
  int named = 0;
  for (Eigen::Index c = 0; c < 3; ++c) {
    Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(7, 600);
    for (std::size_t k = 0; k < 4; ++k) mean += W(static_cast<Eigen::Index>(k), c) * Y[k];
    mean /= W.col(c).sum();
    for (Eigen::Index j = 0; j < 600; ++j) {
      const int expected = decide_class(mean.col(j), 0.5);
      EXPECT_EQ(all[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)], expected)
          << "committee " << c << " sample " << j;
      named += expected != kNonIdentified;
    }
    EXPECT_EQ(all[static_cast<std::size_t>(c)], decide_committee(Y, W.col(c), 0.5));
  }
  EXPECT_GT(named, 50);  // the case is not all non-identified (90 of 1800 named)
}

// The committee's interval: the 2.5 and 97.5 percentiles by the nearest rank.
TEST(BootstrapFigure, NearestRankPercentiles) {
  std::vector<double> v;
  for (int k = 200; k >= 1; --k) v.push_back(k / 1000.0);  // 0.001 ... 0.200, unsorted
  const BootstrapFigure f = bootstrap_figure(0.1, v);
  EXPECT_EQ(f.value, 0.1);
  EXPECT_DOUBLE_EQ(f.lo, 0.005);  // rank ceil(0.025 * 200) = 5
  EXPECT_DOUBLE_EQ(f.hi, 0.195);  // rank ceil(0.975 * 200) = 195
  const BootstrapFigure none = bootstrap_figure(0.3, {});
  EXPECT_EQ(none.lo, 0.3);
  EXPECT_EQ(none.hi, 0.3);
  const BootstrapFigure one = bootstrap_figure(0.3, {0.2});
  EXPECT_EQ(one.lo, 0.2);
  EXPECT_EQ(one.hi, 0.2);
}

TEST(DiagnosisMetrics, PapersDefinitionsOnAHandCountedMatrix) {
  ConfusionMatrix c;
  c.add(0, 0, 90), c.add(0, 3, 6), c.add(0, kNonIdentified, 4);     // 100 NF: 6 FP, 4 NI
  c.add(1, 1, 45), c.add(1, 2, 3), c.add(1, 4, 2);                  // jam: 3 iso, 2 MC
  c.add(3, 3, 40), c.add(3, 0, 8), c.add(3, 1, 1), c.add(3, 4, 1);  // drift: 8 FN, 1 MC, 1 iso
  const DiagnosisMetrics m = diagnosis_metrics(c);
  EXPECT_DOUBLE_EQ(m.fp, 6.0 / 100);
  EXPECT_DOUBLE_EQ(m.fn, 8.0 / 100);
  EXPECT_DOUBLE_EQ(m.mc, 3.0 / 100);
  EXPECT_DOUBLE_EQ(m.ni, 4.0 / 200);
  EXPECT_DOUBLE_EQ(m.isolation_component, 3.0 / 50);
  EXPECT_DOUBLE_EQ(m.isolation_sensor, 1.0 / 50);
  EXPECT_DOUBLE_EQ(m.accuracy, 175.0 / 200);
  EXPECT_EQ(diagnosis_class_index("nominal"), 0);
  EXPECT_EQ(diagnosis_class_index("accel_x_dead"), 6);
  EXPECT_EQ(diagnosis_class_index("backlash"), -1);
}

TEST(StudentT, QuantilesAgainstTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706204736, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228138852, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 29), 2.045229642, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.5, 7), 0.0, 1e-12);
  EXPECT_NEAR(student_t_cdf(-2.045229642, 29), 0.025, 1e-9);
  const Spread s = spread({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_NEAR(s.ci_hi - s.mean, 4.302652730 / std::sqrt(3.0), 1e-8);
}

}  // namespace
}  // namespace emadiag
