#pragma once
// A channel's white-noise sigma from robust second differences: d2 = y[k+1] - 2 y[k] + y[k-1] is
// the signal's curvature (tiny at the sample rate) plus noise of variance 6 sigma^2, so
// sigma = 1.4826 median|d2| / sqrt(6) (the MAD's normal consistency factor).
//
// A quantized channel (a slow thermometer logged at 0.1 degF, most samples equal to the last) has
// median|d2| = 0 although it is not exact: its reading is uncertain by at least the quantization
// noise, q / sqrt(12) for a step q, the smallest change between consecutive samples. sigma is never
// below that, so such a channel does not get the weight of an exact one. The floor needs the
// reading to change at one sample in a thousand or more, as a noisy signal near a quantization
// level flickers (a warm thermocouple logged in whole degF: 2.4 % of 36000 samples); a signal that
// jumps rarely between exact levels (a noise-free load reversing with the speed: 0.03 %) keeps its
// robust estimate. A channel that never changes gets the floor 1e-12.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "lib/numerics/upper_median.h"

namespace emadiag {

inline double noise_sigma(const std::vector<double>& y) {
  if (y.size() < 5) return 1.0;
  std::vector<double> d;
  d.reserve(y.size());
  double step = std::numeric_limits<double>::infinity();  // the smallest nonzero change
  std::size_t changes = 0;
  for (std::size_t k = 1; k + 1 < y.size(); ++k) {
    d.push_back(std::abs(y[k + 1] - 2.0 * y[k] + y[k - 1]));
    if (const double c = std::abs(y[k] - y[k - 1]); c > 0.0) step = std::min(step, c), ++changes;
  }
  const double quantization =
      1000 * changes >= y.size() && std::isfinite(step) ? step / std::sqrt(12.0) : 0.0;
  return std::max({1.4826 * upper_median(std::move(d)) / std::sqrt(6.0), quantization, 1e-12});
}

}  // namespace emadiag
