#include "lib/numerics/chi_square.h"

#include <cmath>

#include "lib/error.h"

namespace emadiag {

double regularized_gamma_p(double a, double x) {
  EMADIAG_CHECK(a > 0.0 && x >= 0.0, "gamma P needs a > 0, x >= 0");
  if (x == 0.0) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < 1e-17 * std::abs(sum)) break;
    }
    return sum * std::exp(log_prefix);
  }
  // Q(a, x) by the continued fraction (modified Lentz), P = 1 - Q.
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

double chi_square_cdf(double x, double k) { return x <= 0.0 ? 0.0 : regularized_gamma_p(0.5 * k, 0.5 * x); }

double chi_square_quantile(double p, double k) {
  EMADIAG_CHECK(p > 0.0 && p < 1.0 && k > 0.0, "quantile needs 0 < p < 1, k > 0");
  double lo = 0.0, hi = k + 10.0 * std::sqrt(2.0 * k) + 50.0;
  while (chi_square_cdf(hi, k) < p) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, k) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace emadiag
