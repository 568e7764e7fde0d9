#pragma once
// The chi-square distribution, for consistency bounds (NEES, NIS) and residual thresholds.
namespace emadiag {

/// Regularized lower incomplete gamma P(a, x) (series below a + 1, Lentz continued fraction above).
double regularized_gamma_p(double a, double x);
/// P(X <= x) for X ~ chi-square with k degrees of freedom.
double chi_square_cdf(double x, double k);
/// The p-quantile (0 < p < 1), by bisection to 1e-12 relative.
double chi_square_quantile(double p, double k);

}  // namespace emadiag
