#pragma once
// The share of a residual's samples that count as independent when its lag-1 autocorrelation is
// rho: (1 - rho) / (1 + rho), the AR(1) variance-inflation correction that scales information
// criteria and test statistics computed as if every sample were white.
#include <algorithm>
#include <cmath>

namespace emadiag {

/// rho clamped to [0, 0.99] (a negative one is taken as white, so the fraction is at most 1); a
/// NaN rho, from a residual of zeros or an overflow, counts as white too.
inline double effective_sample_fraction(double lag1) {
  const double rho = std::isfinite(lag1) ? std::clamp(lag1, 0.0, 0.99) : 0.0;
  return (1.0 - rho) / (1.0 + rho);
}

}  // namespace emadiag
