// The papers' features against closed forms on synthetic signals, streamed in uneven chunks.
#include <gtest/gtest.h>

#include <cmath>

#include "classifier/paper_features.h"
#include "lib/error.h"

namespace emadiag {
namespace {

struct Signals {
  double (*temp_nut)(double), (*temp_motor)(double), (*position)(double), (*load)(double);
  double accel_amplitude = 2.0;
};

/// Streams `seconds` of 3 kHz / 24 kHz channels in chunks of 0.37 s (not a hop multiple).
std::vector<PaperWindowStatistics> extract(const Signals& s, double seconds) {
  PaperFeatureExtractor fx;
  std::vector<RateGroupLayout> groups = {
      {"3k", 3000.0, {"position", "load", "temp_motor", "temp_nut"}, {"m", "N", "K", "K"}},
      {"24k", 24000.0, {"accel_x", "accel_y", "accel_z"}, {"m/s^2", "m/s^2", "m/s^2"}}};
  fx.begin(Metadata(), groups);
  const double rates[2] = {3000.0, 24000.0};
  for (int g = 0; g < 2; ++g) {
    const auto total = static_cast<std::size_t>(seconds * rates[g]);
    const auto chunk = static_cast<std::size_t>(0.37 * rates[g]);
    for (std::size_t first = 0; first < total; first += chunk) {
      const std::size_t n = std::min(chunk, total - first);
      std::vector<std::vector<double>> cols(g == 0 ? 4 : 3, std::vector<double>(n));
      for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(first + i) / rates[g];
        if (g == 0) {
          cols[0][i] = s.position(t), cols[1][i] = s.load(t);
          cols[2][i] = s.temp_motor(t), cols[3][i] = s.temp_nut(t);
        } else {
          const double a = s.accel_amplitude * std::sin(2 * M_PI * 100.0 * t);
          cols[0][i] = a, cols[1][i] = 2 * a, cols[2][i] = 3 * a;
        }
      }
      std::vector<std::span<const double>> spans(cols.begin(), cols.end());
      fx.write(static_cast<std::size_t>(g), spans);
    }
  }
  fx.end();
  return fx.windows();
}

constexpr double kA = 0.025, kW = 2 * M_PI * 0.5;  // +-25 mm at 0.5 Hz
double sine_position(double t) {
  return kA * std::sin(kW * t);
}
double triangle_position(double t) {  // same amplitude and period
  const double p = std::fmod(t * 0.5 + 0.25, 1.0);
  return kA * (p < 0.5 ? 4 * p - 1 : 3 - 4 * p);
}
double constant_load(double) {
  return -4000.0;
}
double spring_load(double t) {
  return 1.6e5 * sine_position(t);
}
double warming(double t) {
  return 300.0 + 0.01 * t;
}
double steady(double) {
  return 320.0;
}

TEST(PaperFeatures, ClosedFormsOfEveryStatistic) {
  const auto w = extract({warming, steady, sine_position, constant_load}, 10.0);
  ASSERT_EQ(w.size(), 19u);  // 1 s windows every 0.5 s over 10 s
  for (std::size_t k = 0; k < w.size(); ++k) {
    const double end = 1.0 + 0.5 * static_cast<double>(k);
    EXPECT_DOUBLE_EQ(w[k].end_s, end);
    // mean of 300 + 0.01 t over the samples [end - 1, end)
    EXPECT_NEAR(w[k].temp_nut_mean, 300.0 + 0.01 * (end - 0.5 - 0.5 / 3000.0), 1e-9);
    EXPECT_NEAR(w[k].temp_nut_slope, 0.01, 1e-9);
    EXPECT_NEAR(w[k].temp_motor_slope, 0.0, 1e-9);
    // SD of A sin over 100 whole periods: A / sqrt(2) (sample sd, N = 24000)
    EXPECT_NEAR(w[k].sd_x, 2.0 / std::sqrt(2.0), 1e-4);
    EXPECT_NEAR(w[k].sd_z, 3 * 2.0 / std::sqrt(2.0), 3e-4);
    EXPECT_NEAR(w[k].fi, 4000.0, 1e-9);  // constant load: the peak
  }
  // LPI of a sine over whole half-periods: var|v| = (A w)^2 (1/2 - 4/pi^2)
  const double lpi = kA * kA * kW * kW * (0.5 - 4 / (M_PI * M_PI));
  EXPECT_NEAR(w[2].lpi / lpi, 1.0, 2e-3);
  const auto tri = extract({warming, steady, triangle_position, spring_load}, 4.0);
  // triangle: |v| constant except the sub-segments across a reversal
  EXPECT_LT(tri[2].lpi, 0.02 * lpi);
  // spring: FI = k mean|x| with k = F_pk / x_pk; the triangle's mean |x| over a half period is A/2
  EXPECT_NEAR(tri[2].fi / (1.6e5 * kA / 2), 1.0, 2e-3);
}

TEST(PaperFeatures, ReferenceGivesTdAndDiAsDefined) {
  const auto w = extract({warming, steady, sine_position, constant_load}, 6.0);
  std::vector<PaperWindowStatistics> nominal(w.begin(), w.begin() + 4);  // windows ending 1-2.5 s
  const PaperFeatureReference ref = PaperFeatureReference::fit(nominal, 1.0);
  EXPECT_NEAR(ref.nut_hi - ref.nut_lo, 0.01 * 1.5, 1e-9);
  EXPECT_NEAR(ref.nut_slope, 0.01, 1e-9);
  const auto f = paper_features(w.back(), ref);  // window ending at 6 s: 3.5 s of warming past hi
  EXPECT_NEAR(f[0], 0.035, 1e-9);                // TD_nut
  EXPECT_DOUBLE_EQ(f[1], 0.0);                   // TD_motor: steady
  EXPECT_DOUBLE_EQ(f[6], 0.0);                   // DI_nut: the slope equals the threshold
  PaperWindowStatistics drifting = w.back();
  drifting.temp_nut_slope = 0.03;
  drifting.temp_motor_mean = ref.motor_lo - 2.0;
  const auto g = paper_features(drifting, ref);
  EXPECT_DOUBLE_EQ(g[6], 1.0);
  EXPECT_DOUBLE_EQ(g[1], 2.0);
  EXPECT_THROW(PaperFeatureReference::fit({}), InputError);
}

TEST(PaperFeatures, MissingChannelIsNamed) {
  PaperFeatureExtractor fx;
  try {
    fx.begin(Metadata(), {{"3k", 3000.0, {"position", "load", "temp_nut"}, {"m", "N", "K"}}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'temp_motor'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace emadiag
