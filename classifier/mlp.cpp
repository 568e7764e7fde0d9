#include "classifier/mlp.h"

#include <fmt/format.h>

#include "lib/error.h"

namespace emadiag {
namespace {

/// Applies f in place; tanh through the exponential, which Eigen vectorizes (std::tanh it does
/// not).
void activate(Activation f, Eigen::MatrixXd& Z) {
  auto a = Z.array();
  if (f == Activation::kTansig)
    a = 2.0 / (1.0 + (-2.0 * a).exp()) - 1.0;
  else
    a = 1.0 / (1.0 + (-a).exp());
}

}  // namespace

Mlp::Mlp(MlpShape shape) : shape_(std::move(shape)) {
  if (shape_.inputs < 1 || shape_.layers.empty() ||
      shape_.layers.size() != shape_.activations.size())
    throw InputError(
        fmt::format("network shape: {} inputs, {} layers, {} transfer functions "
                    "(need at least one input and one function per layer)",
                    shape_.inputs, shape_.layers.size(), shape_.activations.size()));
  Eigen::Index n = 0;
  for (std::size_t l = 0; l < shape_.layers.size(); ++l) {
    if (shape_.layers[l] < 1)
      throw InputError(
          fmt::format("network shape: layer {} has {} neurons", l + 1, shape_.layers[l]));
    offsets_.push_back(n);
    n += static_cast<Eigen::Index>(shape_.layers[l]) * (layer_inputs(l) + 1);
  }
  theta_ = Eigen::VectorXd::Zero(n);
}

int Mlp::layer_inputs(std::size_t l) const {
  return l == 0 ? shape_.inputs : shape_.layers[l - 1];
}
Eigen::Index Mlp::offset_b(std::size_t l) const {
  return offsets_[l] + static_cast<Eigen::Index>(shape_.layers[l]) * layer_inputs(l);
}

Eigen::Map<const Eigen::MatrixXd> Mlp::W(std::size_t l) const {
  return {theta_.data() + offset_W(l), shape_.layers[l], layer_inputs(l)};
}
Eigen::Map<const Eigen::VectorXd> Mlp::b(std::size_t l) const {
  return {theta_.data() + offset_b(l), shape_.layers[l]};
}

void Mlp::initialize(const Eigen::VectorXd& input_lo, const Eigen::VectorXd& input_hi, Rng& rng) {
  EMADIAG_CHECK(input_lo.size() == shape_.inputs && input_hi.size() == shape_.inputs,
                "one range per input");
  for (std::size_t l = 0; l < shape_.layers.size(); ++l) {
    const int H = shape_.layers[l], n = layer_inputs(l);
    Eigen::VectorXd lo, hi;
    if (l == 0) {
      lo = input_lo, hi = input_hi;
    } else {
      const bool logsig = shape_.activations[l - 1] == Activation::kLogsig;
      lo = Eigen::VectorXd::Constant(n, logsig ? 0.0 : -1.0);
      hi = Eigen::VectorXd::Ones(n);
    }
    const double beta = 0.7 * std::pow(static_cast<double>(H), 1.0 / static_cast<double>(n));
    Eigen::Map<Eigen::MatrixXd> w(theta_.data() + offset_W(l), H, n);
    Eigen::Map<Eigen::VectorXd> bias(theta_.data() + offset_b(l), H);
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < n; ++i) w(j, i) = rng.uniform(-1.0, 1.0);
      w.row(j) *= beta / std::max(w.row(j).norm(), 1e-12);
      bias(j) = rng.uniform(-beta, beta);
    }
    const Eigen::ArrayXd span = (hi - lo).array().max(1e-12);
    const Eigen::ArrayXd centre = 0.5 * (hi + lo).array();
    w.array().rowwise() *= (2.0 / span).transpose();
    bias -= w * centre.matrix();
  }
}

Eigen::MatrixXd Mlp::predict(const Eigen::MatrixXd& X) const {
  EMADIAG_CHECK(X.rows() == shape_.inputs, "input width");
  Eigen::MatrixXd A = X;
  for (std::size_t l = 0; l < shape_.layers.size(); ++l) {
    Eigen::MatrixXd Z = W(l) * A;
    Z.colwise() += b(l);
    activate(shape_.activations[l], Z);
    A = std::move(Z);
  }
  return A;
}

Mlp::SampleRows Mlp::SampleRows::from_columns(const Eigen::MatrixXd& X, const Eigen::MatrixXd& T) {
  EMADIAG_CHECK(X.cols() == T.cols(), "one target per sample");
  return {X.transpose(), T.transpose()};
}

double Mlp::loss_and_gradient(const Eigen::MatrixXd& X, const Eigen::MatrixXd& T,
                              Eigen::VectorXd& gradient) const {
  Workspace w;
  return loss_and_gradient(SampleRows::from_columns(X, T), gradient, w);
}

double Mlp::loss_and_gradient(const SampleRows& data, Eigen::VectorXd& gradient,
                              Workspace& ws) const {
  const Eigen::MatrixXd &X = data.X, &T = data.T;
  EMADIAG_CHECK(X.cols() == shape_.inputs && T.cols() == outputs() && T.rows() == X.rows(),
                "inputs and targets");
  // Blocks of samples small enough for the first-level cache; per block the forward pass, the
  // backward pass and the gradient's share. Products are coefficient-based (lazyProduct): with 5-9
  // neurons a blocked GEMM would spend more time packing than multiplying.
  constexpr Eigen::Index kBlock = 256;
  const std::size_t L = shape_.layers.size();
  const Eigen::Index N = X.rows();
  const double scale = 1.0 / static_cast<double>(T.size());
  ws.A.resize(L + 1);
  gradient.setZero(theta_.size());
  double loss = 0;
  for (Eigen::Index first = 0; first < N; first += kBlock) {
    const Eigen::Index B = std::min(kBlock, N - first);
    const auto input = [&](std::size_t l) -> Eigen::Ref<const Eigen::MatrixXd> {
      if (l == 0) return X.middleRows(first, B);
      return ws.A[l];
    };
    for (std::size_t l = 0; l < L; ++l) {
      Eigen::MatrixXd& Z = ws.A[l + 1];
      Z.resize(B, shape_.layers[l]);
      Z.noalias() = input(l).lazyProduct(W(l).transpose());
      Z.rowwise() += b(l).transpose();
      activate(shape_.activations[l], Z);
    }
    ws.delta.resize(B, outputs());
    ws.delta.noalias() = ws.A[L] - T.middleRows(first, B);
    loss += ws.delta.squaredNorm();
    ws.delta *= 2.0 * scale;
    for (std::size_t l = L; l-- > 0;) {
      const Eigen::MatrixXd& a = ws.A[l + 1];
      if (shape_.activations[l] == Activation::kTansig)
        ws.delta.array() *= 1.0 - a.array().square();
      else
        ws.delta.array() *= a.array() * (1.0 - a.array());
      Eigen::Map<Eigen::MatrixXd>(gradient.data() + offset_W(l), shape_.layers[l], layer_inputs(l))
          .noalias() += ws.delta.transpose().lazyProduct(input(l));
      Eigen::Map<Eigen::VectorXd>(gradient.data() + offset_b(l), shape_.layers[l]) +=
          ws.delta.colwise().sum().transpose();
      if (l > 0) {
        ws.next.resize(B, layer_inputs(l));
        ws.next.noalias() = ws.delta.lazyProduct(W(l));
        ws.delta.swap(ws.next);
      }
    }
  }
  return scale * loss;
}

}  // namespace emadiag
