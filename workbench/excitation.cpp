#include "workbench/excitation.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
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

std::optional<double> constant_load_N(const Recording& recording) {
  if (!recording.has("load")) return std::nullopt;
  const std::vector<double>& f = recording.channel("load").samples;
  if (f.empty() || std::any_of(f.begin(), f.end(), [&](double v) { return v != f.front(); }))
    return std::nullopt;
  return f.front();
}

AnglePeriodResolution resolved_angle_period_share(const std::vector<Recording>& recordings,
                                                  double periods_per_rev,
                                                  double samples_per_period) {
  constexpr double kMovingSpeed = 1.0;  // rad/s
  AnglePeriodResolution out;
  std::size_t moving = 0, resolved = 0;
  for (const Recording& r : recordings) {
    if (!r.has("velocity")) continue;
    const Channel& w = r.channel("velocity");
    out.sample_rate_hz = w.sample_rate_hz;
    const double fastest_resolved = w.sample_rate_hz / samples_per_period;  // Hz
    for (double v : w.samples) {
      if (std::abs(v) <= kMovingSpeed) continue;
      const double f = periods_per_rev * std::abs(v) / (2.0 * std::numbers::pi);
      out.fastest_hz = std::max(out.fastest_hz, f);
      ++moving;
      resolved += f <= fastest_resolved;
    }
  }
  if (moving > 0) out.share = static_cast<double>(resolved) / static_cast<double>(moving);
  return out;
}

}  // namespace emadiag
