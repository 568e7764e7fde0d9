#include "classifier/ensemble.h"

#include <fmt/format.h>

#include <atomic>
#include <thread>

#include "lib/error.h"

namespace emadiag {

Standardizer Standardizer::fit(const Eigen::MatrixXd& X) {
  EMADIAG_CHECK(X.cols() >= 2, "standardizing needs two samples");
  Standardizer s;
  s.mean = X.rowwise().mean();
  s.sd =
      ((X.colwise() - s.mean).array().square().rowwise().sum() / static_cast<double>(X.cols() - 1))
          .sqrt()
          .max(1e-12);
  return s;
}

Eigen::MatrixXd Standardizer::apply(const Eigen::MatrixXd& X) const {
  return ((X.colwise() - mean).array().colwise() / sd.array()).matrix();
}

int decide_class(const Eigen::Ref<const Eigen::VectorXd>& y, double threshold) {
  int found = kNonIdentified, above = 0;
  for (Eigen::Index k = 0; k < y.size(); ++k)
    if (y[k] > threshold) found = static_cast<int>(k), ++above;
  return above == 1 ? found : kNonIdentified;
}

std::vector<std::vector<int>> Ensemble::decide(const Eigen::MatrixXd& X) const {
  const Eigen::MatrixXd Z = standardizer.apply(X);
  std::vector<std::vector<int>> out;
  for (const Mlp& net : networks) {
    const Eigen::MatrixXd Y = net.predict(Z);
    std::vector<int> d(static_cast<std::size_t>(Y.cols()));
    for (Eigen::Index j = 0; j < Y.cols(); ++j)
      d[static_cast<std::size_t>(j)] = decide_class(Y.col(j), threshold);
    out.push_back(std::move(d));
  }
  return out;
}

Ensemble train_ensemble(const Eigen::MatrixXd& X, const std::vector<int>& labels,
                        const EnsembleOptions& options) {
  if (options.networks < 1)
    throw InputError(
        fmt::format("networks = {}: an ensemble needs at least one network", options.networks));
  EMADIAG_CHECK(static_cast<std::size_t>(X.cols()) == labels.size(), "one label per sample");
  MlpShape shape = options.shape;
  shape.inputs = static_cast<int>(X.rows());
  const int classes = shape.layers.back();
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(classes, X.cols());
  for (std::size_t j = 0; j < labels.size(); ++j) {
    EMADIAG_CHECK(labels[j] >= 0 && labels[j] < classes, "label in range");
    T(labels[j], static_cast<Eigen::Index>(j)) = 1.0;
  }
  Ensemble e;
  e.threshold = options.threshold;
  e.standardizer = Standardizer::fit(X);
  const Eigen::MatrixXd Z = e.standardizer.apply(X);
  const Eigen::VectorXd lo = Z.rowwise().minCoeff(), hi = Z.rowwise().maxCoeff();
  const auto n = static_cast<std::size_t>(options.networks);
  e.networks.assign(n, Mlp(shape));
  e.training.resize(n);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k; (k = next++) < n;) {
      Rng rng = Rng::derive(options.seed, fmt::format("network:{}", k));
      e.networks[k].initialize(lo, hi, rng);
      e.training[k] = train_rprop(e.networks[k], Z, T, options.rprop);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, options.threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return e;
}

}  // namespace emadiag
