#pragma once
// Resilient back-propagation, full batch: each weight moves by its own step size, by the sign of
// its gradient only (Riedmiller & Braun 1993).
//
// Variant: iRprop- (Igel & Huesken 2000), which is what PyTorch's torch.optim.Rprop implements and
// what MATLAB's trainrp does without weight backtracking. Per weight i, with g the gradient at the
// current weights and g_prev the previous step's (0 at the start):
//   g g_prev > 0:  Delta = min(Delta eta_plus, Delta_max)
//   g g_prev < 0:  Delta = max(Delta eta_minus, Delta_min),  g = 0   (no move, no sign memory)
//   otherwise:     Delta unchanged (clamped to [Delta_min, Delta_max])
//   theta -= sign(g) Delta,   g_prev = g
// Constants: eta_plus 1.2, eta_minus 0.5 (the paper's), initial step 0.07, Delta_max 50 (MATLAB
// trainrp's delta0 and deltamax), Delta_min 1e-6 (PyTorch's).
#include <functional>
#include <vector>

#include "classifier/mlp.h"

namespace emadiag {

struct RpropOptions {
  int epochs = 200;            ///< the papers'
  double eta_plus = 1.2;       ///< step growth when the gradient keeps its sign
  double eta_minus = 0.5;      ///< step shrink when it flips
  double initial_step = 0.07;  ///< Delta_0
  double min_step = 1e-6;      ///< Delta_min
  double max_step = 50.0;      ///< Delta_max
};

struct RpropSummary {
  int epochs = 0;                           ///< epochs run (fewer than asked after a stop)
  double initial_loss = 0, final_loss = 0;  ///< mse before the first and after the last step
  std::vector<double> loss;                 ///< mse at the start of each epoch
  /// With a validation set: its mse before training and after each epoch, and the epoch whose
  /// weights the network was returned to (0: the initial ones).
  std::vector<double> validation_loss;
  int best_epoch = -1;
};

/// Early stopping on held-out samples, as MATLAB's train does by default (max_fail 6): after
/// each epoch the validation mse; when it has not fallen below its best for `max_failures`
/// epochs in a row, training stops, and the network returns to the best epoch's weights.
struct ValidationSet {
  Eigen::MatrixXd X, T;  ///< inputs x M, outputs x M
  int max_failures = 6;
};

/// Trains `net` on inputs X (inputs x N) and targets T (outputs x N), for options.epochs or
/// until `validation` stops it. `after_epoch(e, net)` is called after each epoch's update (e =
/// 1..epochs) when given.
RpropSummary train_rprop(Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T,
                         const RpropOptions& options = {},
                         const std::function<void(int, const Mlp&)>& after_epoch = {},
                         const ValidationSet* validation = nullptr);

}  // namespace emadiag
