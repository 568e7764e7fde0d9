#pragma once
// Student's t distribution, for confidence intervals of means over a few samples (networks, seeds).
namespace emadiag {

/// Regularized incomplete beta I_x(a, b) (Lentz's continued fraction, the symmetry relation below
/// the mean), to about 1e-14.
double regularized_incomplete_beta(double a, double b, double x);
/// P(T <= t) for T ~ Student t with nu degrees of freedom.
double student_t_cdf(double t, double nu);
/// The p-quantile (0 < p < 1), by bisection to 1e-12 relative.
double student_t_quantile(double p, double nu);

}  // namespace emadiag
