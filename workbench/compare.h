#pragma once
// compare: the model against a recording (doc/workbench.md, steps 1-2).
//
// Per channel: fit % as MATLAB's compare defines it, 100 (1 - |y - yhat| / |y - mean(y)|), and
// the RMSE [SI], of the identification's predictions (one-step speed and position from the
// measured state, thermal blocks from the fitted initial temperatures; estimation/model_fit.h).
// Whiteness and independence as MATLAB's resid: the normalized residual's autocorrelation at lags
// 1..max_lag and its cross-correlation with the inputs (current, load) at lags -max_lag..max_lag,
// against the 99 % band +-2.576 / sqrt(N); a channel is white when at most 5 % of its lags leave
// it. Where it fails: the speed residual's mean and RMS binned by operating regime (speed sign,
// near a reversal, acceleration, load sign and magnitude, nut temperature, position along the
// stroke) and per window over time; the worst windows with what the actuator was doing then.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "estimation/model_fit.h"

namespace emadiag {

struct CompareOptions {
  int max_lag = 25;       ///< residual correlation lags [rows]
  double window_s = 1.0;  ///< the over-time and worst-window statistics
  int worst_windows = 5;
  /// The prediction horizon of the speed's and position's second fit figure [s]; 0: not
  /// computed. The recording is cut into segments this long, each started from its own speed and
  /// angle (fitted, as MATLAB's compare estimates initial conditions) and predicted from the
  /// measured current and load alone (IdentificationOptions::segment_s). A one-step fit is
  /// dominated by the noise of the measured speed each step starts from (99.9 % for any model
  /// near right, and a bias-compensated model's one-step residual is larger than the
  /// least-squares one's); over 0.1 s a missing torque accumulates (J/b is about 0.2 s): on
  /// 240 s with Coulomb friction hidden, adding it moved the one-step fit 99.886 -> 99.883 %
  /// and the 0.1 s fit 97.93 -> 99.49 % (doc/workbench.md).
  double horizon_s = 0.1;
  IdentificationOptions identification;  ///< the residuals' formulation (as identify uses)
};

struct ChannelComparison {
  std::string channel, unit;
  /// NRMSE fit; NaN when the measurement does not vary (a stuck or dead sensor): undefined.
  double fit_percent = 0;
  double rmse = 0;
  /// Fit and RMSE of the prediction over CompareOptions::horizon_s (speed and position; NaN for
  /// other channels, when not computed, or when the recording is shorter than one horizon).
  double horizon_fit_percent = NAN, horizon_rmse = NAN;
  std::vector<double> autocorrelation;                           ///< lags 0..max_lag
  std::map<std::string, std::vector<double>> cross_correlation;  ///< input -> lags -M..M
  double band = 0;                                               ///< 99 % band of both
  double outside_fraction = 0;  ///< of the autocorrelation lags 1..M outside the band
  bool white = false;
};

struct RegimeBin {
  std::string regime, bin;
  std::size_t rows = 0;
  double mean = 0, rms = 0;  ///< of the normalized speed residual
};

struct ResidualWindow {
  std::size_t recording = 0;
  double start_s = 0, end_s = 0, rms = 0;
  std::string doing;  ///< what the actuator was doing, in words
};

struct Comparison {
  std::vector<ChannelComparison> channels;
  /// The rod's LVDT against the screw's travel integrated from the speed, through the model's
  /// backlash (estimation/kinematic_parity.h; channel "kinematic_parity", residual normalized by
  /// the LVDT's noise): the only view a play between nut and rod shows in. Empty without position
  /// and velocity. Not part of overall_fit_percent.
  std::optional<ChannelComparison> kinematic;
  /// Its measured rod position and one-step prediction, recordings one after the other [m].
  std::pair<std::vector<double>, std::vector<double>> kinematic_position;
  double overall_fit_percent = 0;  ///< mean over the channels whose fit is defined
  double horizon_s = 0;            ///< of the channels' horizon fits (0: none)
  std::vector<RegimeBin> regimes;
  std::vector<ResidualWindow> over_time;  ///< every window, in time order
  std::vector<ResidualWindow> worst;      ///< largest RMS first
  ModelFit fit;
};

Comparison compare_model(const EmaModel& model, const std::vector<Recording>& recordings,
                         const CompareOptions& options = {});
/// The same on recordings prepared once (estimation/prepared_recordings.h).
Comparison compare_model(const EmaModel& model, const PreparedRecordings& prepared,
                         const CompareOptions& options = {});

/// Autocorrelation of x at lags 0..max_lag (x's mean removed), normalized by lag 0.
std::vector<double> autocorrelation(const std::vector<double>& x, int max_lag);

}  // namespace emadiag
