#include "classifier/rprop.h"

#include <fmt/format.h>

#include "lib/error.h"

namespace emadiag {

RpropSummary train_rprop(Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T,
                         const RpropOptions& o, const std::function<void(int, const Mlp&)>& after) {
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
  }
  summary.epochs = o.epochs;
  summary.initial_loss = summary.loss.empty() ? 0 : summary.loss.front();
  summary.final_loss = (net.predict(X) - T).squaredNorm() / static_cast<double>(T.size());
  return summary;
}

}  // namespace emadiag
