#pragma once
// The NLopt global start of solve_least_squares (LeastSquaresOptions::global_start): a
// controlled random search with local mutation (GN_CRS2_LM) over the bounds, in the solver's
// scaled variables, from which Ipopt starts when it found a lower cost. Internal to the
// estimation layer.
#include <Eigen/Core>

#include "estimation/least_squares.h"

namespace emadiag::detail {

/// The search's best point from x0 (the parameters in their own units; `scale` divides them),
/// with its cost and evaluations in s. InputError unless every bound is finite.
Eigen::VectorXd global_start(const LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                             const Eigen::VectorXd& scale, const LeastSquaresOptions& options,
                             LeastSquaresSummary& s);

}  // namespace emadiag::detail
