#pragma once
// The median of a sample, the upper of the two middle values for an even count (what
// std::nth_element at size / 2 gives): robust levels and counts (noise sigmas, excitation
// counts). Shared so that every robust statistic picks the same middle.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace emadiag {

/// Precondition: v not empty.
template <class T>
double upper_median(std::vector<T> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return static_cast<double>(*mid);
}

}  // namespace emadiag
