#pragma once
// The refits without the outlying one-step rows (IdentificationOptions::outlier_sigma): steps
// whose inputs move within a sample, which the one-step prediction cannot follow, left out until
// the set of them stays; and the check that an estimate does not depend on which are left out.
// Internal to the estimation layer.
#include <Eigen/Core>
#include <vector>

#include "estimation/ema_identification.h"
#include "estimation/ema_output_error.h"
#include "estimation/least_squares.h"

namespace emadiag::detail {

/// The solver's options for a refit from an optimum (its cost scaled per row).
LeastSquaresOptions refit_options(const EmaOutputError& problem,
                                  const IdentificationOptions& options);
/// Refits at options.outlier_sigma, and a warning that says how many rows are out.
void leave_out_outlying_rows(EmaOutputError& problem, const Eigen::VectorXd& lo,
                             const Eigen::VectorXd& hi, const IdentificationOptions& options,
                             IdentificationResult& result);
/// Flags the estimates a tighter choice of left-out rows moves beyond their errors.
void flag_estimates_moving_with_the_left_out_rows(EmaOutputError& problem,
                                                  const Eigen::VectorXd& lo,
                                                  const Eigen::VectorXd& hi,
                                                  const IdentificationOptions& options,
                                                  const std::vector<int>& free,
                                                  IdentificationResult& result);

}  // namespace emadiag::detail
