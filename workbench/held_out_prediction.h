#pragma once
// Does a refit predict better where it was not fitted? The cross-validation over time spans that
// explain applies before it names an effect (explain.h, step 3).
//
// Each recording is cut into `folds` contiguous spans of equal length. For fold k two models,
// one without and one with the candidate effect (each with its own identification options: what
// they free), are identified on every span but the k-th of every recording (each span a
// recording of its own, with its own initial state), and both predict the k-th spans:
//   - the speed over CompareOptions' prediction horizon h (the span cut into segments of h, each
//     started from its own fitted speed and angle and predicted from the measured current and
//     load alone: IdentificationOptions::segment_s), where a missing torque accumulates;
//   - the temperatures as the thermal blocks predict them (initial temperatures fitted).
// With E_c,k the sum of squared prediction errors on channel c over fold k's held-out spans
// [SI^2] (the rows within one horizon of a step whose current or load jumps within a sample left
// out, as explain leaves them out of its resolved dBIC: unresolved_input_times; within 1.5
// samples one step ahead), the fold's gain is
//   g_k = 1 - mean_c (E_c,k,with / E_c,k,without),
// positive when the effect predicts the span its refit did not see better, and the test's gain g
// is the median of the g_k. A misfit that the effect's parameters absorb only where they were
// fitted (the noise, or a structural misfit that shifts along the recording) gains nothing there:
// on the foreign stand's spring-load sine with dry friction on a band of the stroke (an effect
// the catalog lacks), efficiency asymmetry's refit gained dBIC +714 over the whole 20 s and
// g_k = -2 to -12 %; the hidden Coulomb friction's own refit g_k = +57 to +84 %. The median,
// not the pooled error, because one span may hold a regime the others lack: the start from rest
// in the first quarter of 10 s of our stand, where a hidden Stribeck friction's refit on the
// steady sine predicted 623 % worse and the three other spans 32-61 % better. The folds are
// contiguous so that a span's rows are not the neighbours of those fitted: the residuals are
// correlated over the horizon.
#include <string>
#include <vector>

#include "estimation/ema_identification.h"
#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag {

struct HeldOutOptions {
  /// Contiguous spans per recording (>= 2). With 2 a refit sees half the data, and on 10 s of our
  /// stand Stribeck friction's refit on the first half predicted the second 10 % worse (dBIC
  /// +549 over the whole); with 4 each refit sees three quarters.
  int folds = 4;
  /// Of the speed's and position's prediction [s]; 0: one step ahead from the measured speed and
  /// angle (explain's test for an effect periodic in the rotor angle, whose torque a predicted
  /// angle puts out of phase within 0.1 s).
  double horizon_s = 0.1;
  /// Spans shorter than this are not cross-validated (HeldOutPrediction::folds stays empty):
  /// a refit on less cannot determine the model's own parameters [s].
  double min_span_s = 2.0;
};

struct HeldOutFold {
  double from_s = 0, to_s = 0;  ///< the held-out span, from the first recording's start [s]
  /// Per channel (HeldOutPrediction::channels' order): the prediction's sum of squared errors
  /// over the held-out spans [SI^2].
  std::vector<double> error_without, error_with;
  double gain() const;  ///< 1 - mean over the channels of error_with / error_without
};

struct HeldOutPrediction {
  std::vector<std::string> channels;  ///< those predicted (of the ones asked for, present)
  std::vector<HeldOutFold> folds;     ///< empty: the recordings are too short to cut
  bool is_usable() const { return !folds.empty(); }
  /// The test's gain g above min_gain.
  bool improves(double min_gain = 0.0) const;
  double gain() const;  ///< g, the median of the folds' gains (NaN when not usable)
};

/// The test above for `channels` ("velocity", "position", "temp_nut", "temp_motor"; those the
/// recordings lack are left out). The models must share their data's channel needs.
/// `fit_without` null: `without` predicts as given (not refitted). The predictions use
/// `fit_with`'s formulation.
HeldOutPrediction held_out_prediction(const EmaModel& without,
                                      const IdentificationOptions* fit_without,
                                      const EmaModel& with, const IdentificationOptions& fit_with,
                                      const std::vector<Recording>& recordings,
                                      const std::vector<std::string>& channels,
                                      const HeldOutOptions& options = {});

}  // namespace emadiag
