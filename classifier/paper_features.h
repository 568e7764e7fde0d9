#pragma once
// The papers' nine classifier features (the EMA-diagnostics paper, Tables 7-8), streamed from a
// recording: per 1 s window every 0.5 s (windows end at 1.0, 1.5, ... s, the observer bank's grid),
// in two stages.
//
// Stage 1, per recording (PaperFeatureExtractor, a RecordingSink; memory: one hop of sums):
//   temperature   window mean Tbar and least-squares slope dT/dt of temp_nut and temp_motor [K,
//   K/s] SD            standard deviation of accel_x, accel_y, accel_z over the window [m/s^2] LPI
//   the window cut into sub-segments of lpi_segment_s (0.002 s); per sub-segment the
//                 least-squares slope s_j of the rod position; LPI = variance of |s_j| [(m/s)^2]
//                 (triangle profile: |s_j| constant, LPI ~ 0; sine: |s_j| spread, LPI large)
//   FI            the window's peak load F_pk = max |F| and the displacement d_pk = |x - x_0| at
//                 that sample (x_0 = 0, the spring's neutral point, the stroke centre); the load is
//                 a spring if |F| and |x - x_0| correlate (Pearson > spring_correlation, 0.9):
//                   constant (opposing) load  FI = F_pk
//                   spring load               FI = k mean|x - x_0|,  k = F_pk / d_pk
//                 [N]
// Stage 2, with a reference fitted on nominal windows (PaperFeatureReference): the study fits it
// per recording on its fault-free calibration windows (first 40 s, slope quantile 1: the largest
// |slope|) by default, or on every nominal training window (nominal_reference = "training",
// slope quantile 0.99); doc/study.md says why:
//   TD            absolute deviation of Tbar from the nominal range [lo, hi] (the range of Tbar
//                 over the reference's windows): max(0, Tbar - hi, lo - Tbar) [K]
//   DI            1 if |dT/dt| exceeds the nominal slope threshold (the slope_quantile quantile
//                 of |dT/dt| over the reference's windows), else 0
// either way the data-driven classifier knows "nominal" only from fault-free data.
#include <array>
#include <string>
#include <vector>

#include "lib/io/recording_sink.h"

namespace emadiag {

inline constexpr std::size_t kPaperFeatureCount = 9;
/// In the order of the EMA-diagnostics paper's Table 7 plus the two condition features.
inline constexpr std::array<const char*, kPaperFeatureCount> kPaperFeatureNames = {
    "TD_nut", "TD_motor", "SD_x", "SD_y", "SD_z", "DI_motor", "DI_nut", "LPI", "FI"};

/// Stage-1 statistics of one window.
struct PaperWindowStatistics {
  double end_s = 0;
  double temp_nut_mean = 0, temp_motor_mean = 0;    ///< [K]
  double temp_nut_slope = 0, temp_motor_slope = 0;  ///< [K/s]
  double sd_x = 0, sd_y = 0, sd_z = 0;              ///< [m/s^2]
  double lpi = 0;                                   ///< [(m/s)^2]
  double fi = 0;                                    ///< [N]
};

struct PaperFeatureOptions {
  double hop_s = 0.5;               ///< windows are two hops (the papers' 1 s every 0.5 s)
  double lpi_segment_s = 0.002;     ///< LPI sub-segment (Balaban et al., EMA diagnostics)
  double spring_correlation = 0.9;  ///< Pearson(|F|, |x - x_0|) above which the load is a spring
  double neutral_position_m = 0.0;  ///< x_0
};

class PaperFeatureExtractor : public RecordingSink {
 public:
  explicit PaperFeatureExtractor(PaperFeatureOptions options = {});
  ~PaperFeatureExtractor() override;
  void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) override;
  void write(std::size_t g, const std::vector<std::span<const double>>& columns) override;
  void end() override {}
  const std::vector<PaperWindowStatistics>& windows() const { return windows_; }

 private:
  struct Hop;
  struct Group;
  void add_samples(Group& g, const std::vector<std::span<const double>>& columns, std::size_t first,
                   std::size_t n, double h);
  void add_motion(Group& g, const double* position, const double* load, std::size_t n);
  void finish_hop(Group& g, double h);
  void close_hops();
  PaperFeatureOptions options_;
  std::vector<Group> groups_;
  std::vector<Hop> hops_;  // completed hops not yet paired
  std::vector<PaperWindowStatistics> windows_;
};

/// What "nominal" means to TD and DI, from the training set's nominal windows.
struct PaperFeatureReference {
  double nut_lo = 0, nut_hi = 0, motor_lo = 0, motor_hi = 0;  ///< [K]
  double nut_slope = 0, motor_slope = 0;                      ///< DI thresholds [K/s]
  /// InputError when `nominal` is empty.
  static PaperFeatureReference fit(const std::vector<PaperWindowStatistics>& nominal,
                                   double slope_quantile = 0.99);
};

/// The nine features of one window, in kPaperFeatureNames order.
std::array<double, kPaperFeatureCount> paper_features(const PaperWindowStatistics& w,
                                                      const PaperFeatureReference& reference);

}  // namespace emadiag
