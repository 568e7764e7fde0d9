#pragma once
// An ensemble of seeded networks trained on the same standardized data (the papers' 30 ANNs), and
// the decision rule that turns a network's outputs into a class or "non-identified".
//
// Standardization: each input x_i -> (x_i - mean_i) / sd_i with the training set's mean and
// standard deviation (sd floored at 1e-12: a constant input becomes 0). Network k is initialized
// from Rng::derive(seed, "network:k"), so an ensemble does not depend on the thread count.
//
// Decision (threshold theta, default 0.5): the class whose output alone exceeds theta; when no
// output or more than one does, the window is non-identified (kNonIdentified).
#include <cstdint>
#include <vector>

#include "classifier/mlp.h"
#include "classifier/rprop.h"

namespace emadiag {

inline constexpr int kNonIdentified = -1;

struct Standardizer {
  Eigen::VectorXd mean, sd;
  static Standardizer fit(const Eigen::MatrixXd& X);  ///< X: inputs x N
  Eigen::MatrixXd apply(const Eigen::MatrixXd& X) const;
};

struct EnsembleOptions {
  int networks = 30;       ///< the papers'
  std::uint64_t seed = 1;  ///< network k draws from Rng::derive(seed, "network:k")
  MlpShape shape;          ///< inputs is set from the data
  RpropOptions rprop;
  int threads = 2;         ///< networks trained in parallel
  double threshold = 0.5;  ///< decision threshold on the outputs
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
};

/// Trains the ensemble on raw inputs X (inputs x N) and class labels in [0, outputs).
Ensemble train_ensemble(const Eigen::MatrixXd& X, const std::vector<int>& labels,
                        const EnsembleOptions& options);

/// The decision rule above on one output vector.
int decide_class(const Eigen::Ref<const Eigen::VectorXd>& y, double threshold);

}  // namespace emadiag
