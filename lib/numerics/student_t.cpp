#include "lib/numerics/student_t.h"

#include <cmath>

#include "lib/error.h"

namespace emadiag {
namespace {

// Continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  d = 1.0 / (std::abs(d) < tiny ? tiny : d);
  double f = d;
  for (int m = 1; m <= 1000; ++m) {
    const double m2 = 2.0 * m;
    for (const double num : {m * (b - m) * x / ((a + m2 - 1) * (a + m2)),
                             -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1))}) {
      d = 1.0 + num * d;
      d = 1.0 / (std::abs(d) < tiny ? tiny : d);
      c = 1.0 + num / c;
      if (std::abs(c) < tiny) c = tiny;
      f *= c * d;
      if (num < 0 && std::abs(c * d - 1.0) < 1e-15) return f;
    }
  }
  return f;
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  EMADIAG_CHECK(a > 0 && b > 0 && x >= 0 && x <= 1, "incomplete beta arguments");
  if (x == 0 || x == 1) return x;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double student_t_cdf(double t, double nu) {
  EMADIAG_CHECK(nu > 0, "degrees of freedom > 0");
  // tail = I_x(nu/2, 1/2) / 2 with x = nu / (nu + t^2); near t = 0 through 1 - x = t^2 / (nu + t^2)
  // directly, which 1 - x would lose to cancellation
  const double x = nu / (nu + t * t), y = t * t / (nu + t * t);
  const double tail = 0.5 * (x < 0.5 ? regularized_incomplete_beta(0.5 * nu, 0.5, x)
                                     : 1.0 - regularized_incomplete_beta(0.5, 0.5 * nu, y));
  return t >= 0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double nu) {
  EMADIAG_CHECK(p > 0 && p < 1, "quantile probability in (0, 1)");
  double lo = -1.0, hi = 1.0;
  while (student_t_cdf(lo, nu) > p) lo *= 2;
  while (student_t_cdf(hi, nu) < p) hi *= 2;
  while (hi - lo > 1e-12 * std::max(1.0, std::abs(hi))) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, nu) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace emadiag
