#include "workbench/excitation.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>

#include "lib/numerics/noise_sigma.h"
#include "lib/numerics/upper_median.h"

namespace emadiag {
double median_slow_pass_samples(const std::vector<Recording>& recordings, double band) {
  std::vector<int> passes;
  for (const Recording& r : recordings) {
    if (!r.has("velocity")) continue;
    int in_band = 0;
    bool passing = false;
    for (double w : r.channel("velocity").samples) {
      if (std::abs(w) < band) ++in_band, passing = true;
      if (passing && std::abs(w) > 2 * band)
        passes.push_back(in_band), in_band = 0, passing = false;
    }
    if (passing) passes.push_back(in_band);
  }
  return passes.empty() ? 0.0 : upper_median(passes);
}

double median_load_reversal_samples(const std::vector<Recording>& recordings) {
  std::vector<std::size_t> reversals;
  bool loaded = false;
  for (const Recording& r : recordings) {
    if (!r.has("load")) continue;
    const std::vector<double>& F = r.channel("load").samples;
    if (F.size() < 3) continue;
    std::vector<double> magnitude(F.size());
    std::transform(F.begin(), F.end(), magnitude.begin(), [](double f) { return std::abs(f); });
    const double level = 0.9 * upper_median(magnitude);
    if (!(level > 10.0 * noise_sigma(F))) continue;
    loaded = true;
    std::optional<std::size_t> last;  // the last sample at the level
    for (std::size_t k = 0; k < F.size(); ++k) {
      if (magnitude[k] < level) continue;
      if (last && F[*last] * F[k] < 0) reversals.push_back(k - *last - 1);
      last = k;
    }
  }
  if (!loaded) return std::numeric_limits<double>::infinity();
  return reversals.empty() ? 0.0 : upper_median(reversals);
}

}  // namespace emadiag
