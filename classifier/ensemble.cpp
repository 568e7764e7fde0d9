#include "classifier/ensemble.h"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <numeric>
#include <thread>

#include "lib/error.h"

namespace emadiag {

Standardizer Standardizer::fit(const Eigen::MatrixXd& X, InputScaling scaling) {
  EMADIAG_CHECK(X.cols() >= 2, "standardizing needs two samples");
  Standardizer s;
  if (scaling == InputScaling::kMapMinMax) {
    const Eigen::VectorXd lo = X.rowwise().minCoeff(), hi = X.rowwise().maxCoeff();
    s.offset = 0.5 * (hi + lo);
    s.scale = (0.5 * (hi - lo)).array().max(1e-12);
    return s;
  }
  s.offset = X.rowwise().mean();
  s.scale = ((X.colwise() - s.offset).array().square().rowwise().sum() /
             static_cast<double>(X.cols() - 1))
                .sqrt()
                .max(1e-12);
  return s;
}

Eigen::MatrixXd Standardizer::apply(const Eigen::MatrixXd& X) const {
  return ((X.colwise() - offset).array().colwise() / scale.array()).matrix();
}

int decide_class(const Eigen::Ref<const Eigen::VectorXd>& y, double threshold) {
  int found = kNonIdentified, above = 0;
  for (Eigen::Index k = 0; k < y.size(); ++k)
    if (y[k] > threshold) found = static_cast<int>(k), ++above;
  return above == 1 ? found : kNonIdentified;
}

namespace {
std::vector<int> decide_columns(const Eigen::MatrixXd& Y, double threshold) {
  std::vector<int> d(static_cast<std::size_t>(Y.cols()));
  for (Eigen::Index j = 0; j < Y.cols(); ++j)
    d[static_cast<std::size_t>(j)] = decide_class(Y.col(j), threshold);
  return d;
}
}  // namespace

std::vector<Eigen::MatrixXd> Ensemble::member_outputs(const Eigen::MatrixXd& X) const {
  const Eigen::MatrixXd Z = standardizer.apply(X);
  std::vector<Eigen::MatrixXd> Y;
  for (const Mlp& net : networks) Y.push_back(net.predict(Z));
  return Y;
}

std::vector<std::vector<int>> decide_each(const std::vector<Eigen::MatrixXd>& member_outputs,
                                          double threshold) {
  std::vector<std::vector<int>> out;
  for (const Eigen::MatrixXd& Y : member_outputs) out.push_back(decide_columns(Y, threshold));
  return out;
}

std::vector<std::vector<int>> Ensemble::decide(const Eigen::MatrixXd& X) const {
  return decide_each(member_outputs(X), threshold);
}

std::vector<int> decide_committee(const std::vector<Eigen::MatrixXd>& member_outputs,
                                  const Eigen::VectorXd& weights, double threshold) {
  return decide_committees(member_outputs, weights, threshold)[0];
}

std::vector<std::vector<int>> decide_committees(const std::vector<Eigen::MatrixXd>& member_outputs,
                                                const Eigen::MatrixXd& W, double threshold) {
  const auto members = static_cast<Eigen::Index>(member_outputs.size());
  EMADIAG_CHECK(members > 0 && W.rows() == members, "one weight per member");
  EMADIAG_CHECK(W.size() == 0 || W.minCoeff() >= 0, "non-negative member weights");
  EMADIAG_CHECK((W.colwise().sum().array() > 0).all(), "not all weights of a committee zero");
  const Eigen::Index classes = member_outputs[0].rows(), N = member_outputs[0].cols();
  for (const Eigen::MatrixXd& Y : member_outputs)
    EMADIAG_CHECK(Y.rows() == classes && Y.cols() == N, "members' outputs of one shape");
  const Eigen::MatrixXd W_mean = W * W.colwise().sum().cwiseInverse().asDiagonal();
  std::vector<std::vector<int>> out(static_cast<std::size_t>(W.cols()),
                                    std::vector<int>(static_cast<std::size_t>(N)));
  constexpr Eigen::Index kBlock = 256;  // samples: a block's outputs of every member stay in cache
  Eigen::MatrixXd S(classes * kBlock, members), mean;
  for (Eigen::Index j0 = 0; j0 < N; j0 += kBlock) {
    const Eigen::Index n = std::min(kBlock, N - j0);
    for (Eigen::Index k = 0; k < members; ++k)  // column k: member k's block, sample by sample
      S.col(k).head(classes * n) =
          member_outputs[static_cast<std::size_t>(k)].middleCols(j0, n).reshaped();
    mean.noalias() = S.topRows(classes * n) * W_mean;
    for (Eigen::Index c = 0; c < W.cols(); ++c)
      for (Eigen::Index j = 0; j < n; ++j)
        out[static_cast<std::size_t>(c)][static_cast<std::size_t>(j0 + j)] =
            decide_class(mean.col(c).segment(j * classes, classes), threshold);
  }
  return out;
}

Eigen::VectorXd bootstrap_member_weights(int members, Rng& rng) {
  EMADIAG_CHECK(members >= 1, "at least one member");
  Eigen::VectorXd w = Eigen::VectorXd::Zero(members);
  for (int draw = 0; draw < members; ++draw) w[rng.uniform_int(0, members - 1)] += 1.0;
  return w;
}

namespace {

// How many of N training samples a validation share holds out.
std::size_t validation_count(double fraction, Eigen::Index N) {
  return static_cast<std::size_t>(std::lround(fraction * static_cast<double>(N)));
}

// Network k's training and validation samples: a random validation_fraction of the columns of
// (Z, T) held out, the rest in their order.
struct HeldOut {
  Eigen::MatrixXd X, T;
  ValidationSet validation;
};
HeldOut hold_out(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& T, const EnsembleOptions& o,
                 std::size_t k) {
  const auto N = static_cast<std::size_t>(Z.cols());
  std::vector<std::size_t> order(N);
  std::iota(order.begin(), order.end(), 0);
  Rng rng = Rng::derive(o.seed, fmt::format("validation:{}", k));
  for (std::size_t i = N; i > 1; --i)  // Fisher-Yates with our own generator: the same everywhere
    std::swap(order[i - 1],
              order[static_cast<std::size_t>(rng.uniform_int(0, static_cast<long>(i) - 1))]);
  const std::size_t m = validation_count(o.validation_fraction, Z.cols());
  std::vector<bool> held(N, false);
  for (std::size_t i = 0; i < m; ++i) held[order[i]] = true;
  std::vector<Eigen::Index> train, valid;
  for (std::size_t j = 0; j < N; ++j)
    (held[j] ? valid : train).push_back(static_cast<Eigen::Index>(j));
  HeldOut h;
  h.X = Z(Eigen::all, train);
  h.T = T(Eigen::all, train);
  h.validation.X = Z(Eigen::all, valid);
  h.validation.T = T(Eigen::all, valid);
  h.validation.max_failures = o.max_validation_failures;
  return h;
}

}  // namespace

Ensemble train_ensemble(const Eigen::MatrixXd& X, const std::vector<int>& labels,
                        const EnsembleOptions& options) {
  if (!(options.validation_fraction >= 0.0 && options.validation_fraction < 0.5))
    throw InputError(fmt::format("validation_fraction = {}: expected 0 (none) to below 0.5",
                                 options.validation_fraction));
  if (options.validation_fraction > 0 &&
      validation_count(options.validation_fraction, X.cols()) < 1)
    // here, not in the worker threads, where an exception would end the process
    throw InputError(fmt::format("validation_fraction = {} of {} training samples holds out none",
                                 options.validation_fraction, X.cols()));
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
  e.standardizer = Standardizer::fit(X, options.scaling);
  const Eigen::MatrixXd Z = e.standardizer.apply(X);
  const Eigen::VectorXd lo = Z.rowwise().minCoeff(), hi = Z.rowwise().maxCoeff();
  const auto n = static_cast<std::size_t>(options.networks);
  e.networks.assign(n, Mlp(shape));
  e.training.resize(n);
  std::atomic<std::size_t> next{0};
  // An exception in a worker thread would end the process: the first is kept, the other
  // workers stop taking networks, and it is thrown here once they are joined.
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    try {
      for (std::size_t k; (k = next++) < n;) {
        Rng rng = Rng::derive(options.seed, fmt::format("network:{}", k));
        e.networks[k].initialize(lo, hi, rng);
        if (options.validation_fraction > 0) {
          const HeldOut h = hold_out(Z, T, options, k);
          e.training[k] = train_rprop(e.networks[k], h.X, h.T, options.rprop, {}, &h.validation);
        } else {
          e.training[k] = train_rprop(e.networks[k], Z, T, options.rprop);
        }
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, options.threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return e;
}

}  // namespace emadiag
