#include "estimation/outlier_refits.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace emadiag::detail {

// A refit starts at an optimum, where the gradient is small and Ipopt's gradient-based rule
// leaves the cost unscaled: its tolerances then ask a cost of 10^4 for a gradient the round-off
// cannot give, and it backtracked to its iteration limit. A refit's cost is scaled per row
// instead (chi^2 / rows ~ 1), and it stops on the cost change at a KKT error below 1e-4.
LeastSquaresOptions refit_options(const EmaOutputError& problem,
                                  const IdentificationOptions& options) {
  LeastSquaresOptions refit = options.solver;
  refit.objective_scale = 1.0 / static_cast<double>(problem.active_residual_count());
  refit.acceptable_tolerance = std::max(refit.acceptable_tolerance, 1e-4);
  return refit;
}

namespace {

// Refits without the outlying one-step rows beyond `sigma` until the set of them stays; s adds up
// the solves' iterations, evaluations and time. True when a channel had more rows beyond than
// options.max_outlier_fraction allows (only the largest were left out).
bool refit_without_outlying_rows(EmaOutputError& problem, const Eigen::VectorXd& lo,
                                 const Eigen::VectorXd& hi, const IdentificationOptions& options,
                                 double sigma, LeastSquaresSummary& s) {
  bool capped = false;
  for (int round = 0; round < options.max_outlier_rounds; ++round) {
    Eigen::VectorXd r;
    if (!s.converged() || !problem.residuals_of_every_row(s.parameters, r)) break;
    std::vector<int> rows = problem.outlying_rows(r, sigma, options.max_outlier_fraction, capped);
    if (rows == problem.left_out_rows()) break;
    problem.leave_out_rows(std::move(rows));
    LeastSquaresSummary next =
        solve_least_squares(problem, s.parameters, lo, hi, refit_options(problem, options));
    next.iterations += s.iterations;
    next.cost_evaluations += s.cost_evaluations;
    next.jacobian_evaluations += s.jacobian_evaluations;
    next.global_evaluations += s.global_evaluations;
    next.global_cost = s.global_cost;
    next.initial_cost = s.initial_cost;
    next.seconds += s.seconds;
    next.residual_seconds += s.residual_seconds;
    next.jacobian_seconds += s.jacobian_seconds;
    s = std::move(next);
  }
  return capped;
}

}  // namespace

// The refits above at options.outlier_sigma, and a warning that says how many rows are out.
void leave_out_outlying_rows(EmaOutputError& problem, const Eigen::VectorXd& lo,
                             const Eigen::VectorXd& hi, const IdentificationOptions& options,
                             IdentificationResult& result) {
  if (!(options.outlier_sigma > 0.0)) return;
  const bool capped =
      refit_without_outlying_rows(problem, lo, hi, options, options.outlier_sigma, result.summary);
  const std::vector<int>& left = problem.left_out_rows();
  result.left_out_rows = static_cast<int>(left.size());
  if (left.empty()) return;
  const std::vector<ResidualRow> rows = problem.row_info();
  const ResidualRow& first = rows[static_cast<std::size_t>(left.front())];
  result.warnings.push_back(fmt::format(
      "left out {} of {} rows, one-step rows beyond {:g} robust sigmas (the first at {:.3f} s, "
      "{}): "
      "steps whose inputs move within a sample, e.g. the start from rest{}",
      left.size(), problem.residual_count(), options.outlier_sigma, first.time_s, first.channel,
      capped ? fmt::format("; more rows than {:g} % of a channel lie beyond, so only the largest "
                           "are left out: the model misses broadly (a missing effect? see "
                           "emadiag explain)",
                           100.0 * options.max_outlier_fraction)
             : std::string()));
}

// An estimate that the choice of left-out rows decides: refitted from the solution with the rows
// beyond 3/4 of outlier_sigma left out instead (the same rounds until the set stays), it moves by
// more than 3 standard errors and more than max_few_rows_shift of its value. Its information then
// sits in the few steps that are left out or kept (on sine-spring at 1 kHz the inertia moves by
// -3.4 %, 3 standard errors; from 2 to 10 kHz, and on sine-constant at every rate, it stays
// under the bar), so its standard error overstates how well the recording pins it down. The check
// costs one more refit, only when the tighter level leaves out other rows.
void flag_estimates_moving_with_the_left_out_rows(EmaOutputError& problem,
                                                  const Eigen::VectorXd& lo,
                                                  const Eigen::VectorXd& hi,
                                                  const IdentificationOptions& options,
                                                  const std::vector<int>& free,
                                                  IdentificationResult& result) {
  const LeastSquaresSummary& s = result.summary;
  if (!(options.outlier_sigma > 0.0) || !s.converged() || s.standard_errors.size() == 0) return;
  const double tighter = 0.75 * options.outlier_sigma;
  LeastSquaresSummary probe = s;
  const std::vector<int> kept = problem.left_out_rows();
  refit_without_outlying_rows(problem, lo, hi, options, tighter, probe);
  const bool moved = problem.left_out_rows() != kept;
  problem.leave_out_rows(kept);
  if (!moved || !probe.converged() || probe.standard_errors.size() == 0) return;
  for (std::size_t f = 0; f < free.size(); ++f) {
    ParameterEstimate& e = result.parameters[static_cast<std::size_t>(free[f])];
    const auto i = static_cast<Eigen::Index>(f);
    const double shift = probe.parameters[i] - s.parameters[i];
    const double se = std::max(s.standard_errors[i], probe.standard_errors[i]);
    if (!e.flags.empty() || !(se > 0.0) ||
        std::abs(shift) <= std::max(3.0 * se, options.max_few_rows_shift * std::abs(e.value)))
      continue;
    e.flags.push_back(fmt::format(
        "depends on which outlying rows are left out: with those beyond {:g} instead of {:g} "
        "robust sigmas out it moves by {:+.1f} % ({:.0f} standard errors), which its standard "
        "error does not show (its information sits in the few steps left out, e.g. the start "
        "from rest or the power-flow switches, which the samples do not resolve): record faster "
        "or more excitation, or fix it from the datasheet",
        tighter, options.outlier_sigma, 100.0 * shift / std::abs(e.value), std::abs(shift) / se));
  }
}

}  // namespace emadiag::detail
