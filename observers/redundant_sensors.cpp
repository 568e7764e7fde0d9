#include "observers/redundant_sensors.h"

#include <algorithm>
#include <cmath>

#include "lib/error.h"

namespace emadiag {

double median(std::vector<double> v) {
  EMADIAG_CHECK(!v.empty(), "median of nothing");
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

std::vector<double> generalized_residuals(const std::vector<double>& y) {
  EMADIAG_CHECK(y.size() >= 3, "GOS needs three or more sensors");
  std::vector<double> r(y.size());
  for (std::size_t k = 0; k < y.size(); ++k) {
    std::vector<double> others;
    for (std::size_t j = 0; j < y.size(); ++j)
      if (j != k) others.push_back(y[j]);
    r[k] = y[k] - median(others);
  }
  return r;
}

std::vector<std::vector<double>> dedicated_residuals(const std::vector<double>& y) {
  std::vector<std::vector<double>> r(y.size(), std::vector<double>(y.size(), 0.0));
  for (std::size_t k = 0; k < y.size(); ++k)
    for (std::size_t j = 0; j < y.size(); ++j) r[k][j] = y[j] - y[k];
  return r;
}

int isolate_generalized(const std::vector<double>& r, double threshold) {
  int found = -1;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (std::abs(r[k]) <= threshold) continue;
    if (found >= 0) return -1;  // two sensors disagree with their peers: not a single fault
    found = static_cast<int>(k);
  }
  return found;
}

int isolate_dedicated(const std::vector<std::vector<double>>& r, double threshold) {
  for (std::size_t k = 0; k < r.size(); ++k) {
    bool all_large = true, others_only_k = true;
    for (std::size_t j = 0; j < r.size(); ++j)
      if (j != k && std::abs(r[k][j]) <= threshold) all_large = false;
    for (std::size_t i = 0; i < r.size() && all_large; ++i)
      for (std::size_t j = 0; j < r.size(); ++j)
        if (i != k && j != k && j != i && std::abs(r[i][j]) > threshold) others_only_k = false;
    if (all_large && others_only_k) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace emadiag
