#include "classifier/rprop.h"

#include <fmt/format.h>

#include "lib/error.h"

namespace emadiag {

namespace {

// The validation stop's state: the best validation mse so far, its epoch and weights.
class ValidationStop {
 public:
  ValidationStop(const ValidationSet* v, const Mlp& net, RpropSummary& summary)
      : v_(v), summary_(summary) {
    if (!v_) return;
    if (v_->max_failures < 1)
      throw InputError(
          fmt::format("validation stop: max_failures = {}, need at least 1", v_->max_failures));
    record(0, net);
  }
  /// After epoch e's update; true when training should stop.
  bool stop_after(int e, const Mlp& net) {
    if (!v_) return false;
    record(e, net);
    return e - summary_.best_epoch >= v_->max_failures;
  }
  /// Back to the best epoch's weights.
  void restore(Mlp& net) const {
    if (v_) net.theta() = best_theta_;
  }

 private:
  void record(int e, const Mlp& net) {
    const double loss =
        (net.predict(v_->X) - v_->T).squaredNorm() / static_cast<double>(v_->T.size());
    summary_.validation_loss.push_back(loss);
    if (summary_.best_epoch < 0 || loss < best_)
      best_ = loss, summary_.best_epoch = e, best_theta_ = net.theta();
  }
  const ValidationSet* v_;
  RpropSummary& summary_;
  double best_ = 0;
  Eigen::VectorXd best_theta_;
};

}  // namespace

RpropSummary train_rprop(Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T,
                         const RpropOptions& o, const std::function<void(int, const Mlp&)>& after,
                         const ValidationSet* validation) {
  if (o.epochs < 0 || !(o.eta_plus > 1) || !(o.eta_minus > 0 && o.eta_minus < 1) ||
      !(o.min_step > 0 && o.min_step <= o.initial_step && o.initial_step <= o.max_step))
    throw InputError(
        fmt::format("RPROP options: need epochs >= 0, eta_plus > 1, 0 < eta_minus < 1 and "
                    "0 < min_step <= initial_step <= max_step (got {}, {}, {}, {}, {}, {})",
                    o.epochs, o.eta_plus, o.eta_minus, o.min_step, o.initial_step, o.max_step));
  const Eigen::Index n = net.theta().size();
  Eigen::ArrayXd step = Eigen::ArrayXd::Constant(n, o.initial_step);
  Eigen::ArrayXd g_prev = Eigen::ArrayXd::Zero(n);
  Eigen::VectorXd g;
  Mlp::Workspace workspace;
  const Mlp::SampleRows data = Mlp::SampleRows::from_columns(X, T);
  RpropSummary summary;
  ValidationStop stop(validation, net, summary);
  summary.epochs = o.epochs;
  for (int e = 1; e <= o.epochs; ++e) {
    const double loss = net.loss_and_gradient(data, g, workspace);
    summary.loss.push_back(loss);
    Eigen::ArrayXd ga = g.array();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double s = ga[i] * g_prev[i];
      if (s > 0)
        step[i] = std::min(step[i] * o.eta_plus, o.max_step);
      else if (s < 0)
        step[i] = std::max(step[i] * o.eta_minus, o.min_step), ga[i] = 0;
      else
        step[i] = std::clamp(step[i], o.min_step, o.max_step);
    }
    net.theta().array() -= ga.sign() * step;
    g_prev = ga;
    if (after) after(e, net);
    if (stop.stop_after(e, net)) {
      summary.epochs = e;
      break;
    }
  }
  stop.restore(net);
  summary.initial_loss = summary.loss.empty() ? 0 : summary.loss.front();
  summary.final_loss = (net.predict(X) - T).squaredNorm() / static_cast<double>(T.size());
  return summary;
}

}  // namespace emadiag
