#pragma once
// An ensemble of seeded networks trained on the same standardized data (the papers' 30 ANNs), and
// the decision rule that turns a network's outputs into a class or "non-identified".
//
// Input scaling, fitted on the training set: each input x_i -> (x_i - offset_i) / scale_i, with
//   standardize (default)  offset the mean, scale the standard deviation
//   mapminmax              offset the range's centre, scale its half-width: training inputs in
//                          [-1, 1] (MATLAB's default processing for the papers' networks)
// (scale floored at 1e-12: a constant input becomes 0). Network k is initialized from
// Rng::derive(seed, "network:k"), so an ensemble does not depend on the thread count.
//
// Decision (threshold theta, default 0.5): the class whose output alone exceeds theta; when no
// output or more than one does, the window is non-identified (kNonIdentified).
//
// Two ways to use the ensemble. Each network decides alone (`decide`): the papers' "30 ANNs were
// trained and tested ... and the results averaged", the spread over networks of a single
// network's figures. Or the ensemble decides as a committee (`decide_committee`; Hansen & Salamon
// 1990, Krogh & Vedelsby 1995): the decision rule on the mean of its members' outputs,
//   ybar = sum_k w_k y_k / sum_k w_k   (w_k = 1: the whole ensemble),
// what a deployed ensemble does. Weights w_k that count how often member k is drawn, with
// replacement, give committees resampled over members (`bootstrap_member_weights`): how the
// committee's figures would move with another draw of networks trained the same way.
#include <cstdint>
#include <vector>

#include "classifier/mlp.h"
#include "classifier/rprop.h"
#include "lib/random.h"

namespace emadiag {

inline constexpr int kNonIdentified = -1;

enum class InputScaling { kStandardize, kMapMinMax };

struct Standardizer {
  Eigen::VectorXd offset, scale;
  /// X: inputs x N, at least two samples.
  static Standardizer fit(const Eigen::MatrixXd& X,
                          InputScaling scaling = InputScaling::kStandardize);
  Eigen::MatrixXd apply(const Eigen::MatrixXd& X) const;
};

struct EnsembleOptions {
  int networks = 30;       ///< the papers'
  std::uint64_t seed = 1;  ///< network k draws from Rng::derive(seed, "network:k")
  MlpShape shape;          ///< inputs is set from the data
  RpropOptions rprop;
  int threads = 2;         ///< networks trained in parallel
  double threshold = 0.5;  ///< decision threshold on the outputs
  InputScaling scaling = InputScaling::kStandardize;
  /// > 0: network k holds out this share of the training samples (drawn from
  /// Rng::derive(seed, "validation:k")) as its validation set and stops early on it
  /// (ValidationSet, MATLAB train's default of 0.15 with max_fail 6); 0 (default): every
  /// sample trains, for rprop.epochs.
  double validation_fraction = 0.0;
  int max_validation_failures = 6;
};

struct Ensemble {
  Standardizer standardizer;
  std::vector<Mlp> networks;
  std::vector<RpropSummary> training;
  double threshold = 0.5;
  /// Per network, the decided class of each sample (columns of raw, unstandardized X).
  std::vector<std::vector<int>> decide(const Eigen::MatrixXd& X) const;
  /// Per network, its outputs (outputs x N) for raw inputs X.
  std::vector<Eigen::MatrixXd> member_outputs(const Eigen::MatrixXd& X) const;
};

/// Per member, the decision rule on its own outputs (from Ensemble::member_outputs).
std::vector<std::vector<int>> decide_each(const std::vector<Eigen::MatrixXd>& member_outputs,
                                          double threshold);
/// The decision rule on the weighted mean of member outputs (from Ensemble::member_outputs), one
/// class per sample. Preconditions: one non-negative weight per member, not all zero.
std::vector<int> decide_committee(const std::vector<Eigen::MatrixXd>& member_outputs,
                                  const Eigen::VectorXd& weights, double threshold);
/// The same for many committees at once, one per column of W (members x committees): per
/// committee, one class per sample. Samples are taken a block at a time through every committee,
/// so the member outputs are read once, not once per committee.
std::vector<std::vector<int>> decide_committees(const std::vector<Eigen::MatrixXd>& member_outputs,
                                                const Eigen::MatrixXd& W, double threshold);

/// How often each of `members` networks is drawn in `members` draws with replacement: the weights
/// of one bootstrap committee.
Eigen::VectorXd bootstrap_member_weights(int members, Rng& rng);

/// Trains the ensemble on raw inputs X (inputs x N) and class labels in [0, outputs).
Ensemble train_ensemble(const Eigen::MatrixXd& X, const std::vector<int>& labels,
                        const EnsembleOptions& options);

/// The decision rule above on one output vector.
int decide_class(const Eigen::Ref<const Eigen::VectorXd>& y, double threshold);

}  // namespace emadiag
