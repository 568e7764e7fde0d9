#include "estimation/global_start.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lib/error.h"

namespace emadiag::detail {
namespace {

// NLopt's global search over the box (controlled random search with local mutation), in the
// scaled variables; returns the best point and its cost.
double global_search(const LeastSquaresProblem& problem, Eigen::VectorXd& p,
                     const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                     const Eigen::VectorXd& scale, const LeastSquaresOptions& o, int& evaluations) {
  const auto n = static_cast<unsigned>(p.size());
  nlopt::srand(o.global_seed);
  nlopt::opt opt(nlopt::GN_CRS2_LM, n);
  std::vector<double> lo(n), hi(n), z(n);
  for (unsigned j = 0; j < n; ++j) {
    lo[j] = lower[j] / scale[j];
    hi[j] = upper[j] / scale[j];
    z[j] = std::clamp(p[j] / scale[j], lo[j], hi[j]);
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_maxeval(o.global_evaluations);
  struct Data {
    const LeastSquaresProblem* problem;
    const Eigen::VectorXd* scale;
    int* evaluations;
  } data{&problem, &scale, &evaluations};
  opt.set_min_objective(
      [](unsigned m, const double* x, double*, void* d) -> double {
        auto* dd = static_cast<Data*>(d);
        Eigen::VectorXd q(m), r;
        for (unsigned j = 0; j < m; ++j) q[j] = x[j] * (*dd->scale)[j];
        ++*dd->evaluations;
        if (!dd->problem->residuals(q, r) || !r.allFinite()) return 1e300;
        const double f = 0.5 * r.squaredNorm() + dd->problem->cost_term(q, nullptr, nullptr);
        return std::isfinite(f) ? f : 1e300;
      },
      &data);
  double best = 0.0;
  try {
    opt.optimize(z, best);
  } catch (const std::exception&) {
    // A budget reached or a roundoff stop still leaves z at the best point found.
  }
  for (unsigned j = 0; j < n; ++j) p[j] = z[j] * scale[j];
  return best;
}

}  // namespace

Eigen::VectorXd global_start(const LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                             const Eigen::VectorXd& scale, const LeastSquaresOptions& options,
                             LeastSquaresSummary& s) {
  if (!(lower.array().abs() < kNoBound).all() || !(upper.array().abs() < kNoBound).all())
    throw InputError(
        "least squares: the NLopt global start needs finite bounds on every parameter");
  Eigen::VectorXd g = x0;
  s.global_cost = global_search(problem, g, lower, upper, scale, options, s.global_evaluations);
  return g;
}

}  // namespace emadiag::detail
