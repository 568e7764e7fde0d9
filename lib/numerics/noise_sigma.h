#pragma once
// A channel's white-noise sigma from robust second differences: d2 = y[k+1] - 2 y[k] + y[k-1] is
// the signal's curvature (tiny at the sample rate) plus noise of variance 6 sigma^2, so
// sigma = 1.4826 median|d2| / sqrt(6) (the MAD's normal consistency factor).
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "lib/numerics/upper_median.h"

namespace emadiag {

inline double noise_sigma(const std::vector<double>& y) {
  if (y.size() < 5) return 1.0;
  std::vector<double> d;
  d.reserve(y.size());
  for (std::size_t k = 1; k + 1 < y.size(); ++k)
    d.push_back(std::abs(y[k + 1] - 2.0 * y[k] + y[k - 1]));
  return std::max(1.4826 * upper_median(std::move(d)) / std::sqrt(6.0), 1e-12);
}

}  // namespace emadiag
