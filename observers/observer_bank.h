#pragma once
// The observer bank: every residual generator of the EMA on one recording, streamed hop by hop,
// with residual evaluation and the isolation decision.
//
// Evaluation (per residual, per 1 s window every 0.5 s):
//   calibration  the windows in the second half of the first calibration_s seconds (assumed
//                fault-free) give the nominal mean mu_0 and standard deviation sigma_0 of the
//                window value (floored at the generator's resolution)
//   normalize    z = (value - mu_0) / sigma_0
//   chi-square   z^2 > chi2_1(1 - false_alarm_rate) in `consecutive` windows in a row
//   CUSUM        S+ = max(0, S+ + z - k), S- = max(0, S- - z - k); S > h
// The first window either test fires after the calibration is a residual's first alarm; the set of
// alarmed residuals is matched against the fault signature matrix (fault_signature.h).
//
// Against a healthy reference (options.reference: the baselines another recording's calibration
// gave, ObserverBankResult::baselines) the recording needs no fault-free segment of its own: mu_0,
// sigma_0 and the RMS come from the reference, and every window after settle_s is tested, so a
// recording of any length is checked. Generators that learn a baseline from the recording itself
// (the accelerometers) are disabled then, with a message, and so is a residual the reference
// lacks.
//
// The bank is a RecordingSink, so the simulator or a CSV reader streams into it: memory is one
// hop of every channel, whatever the recording's length. A generator whose channel is absent is
// disabled with a message naming the channel; the others run.
#include <string>
#include <vector>

#include "lib/io/recording_sink.h"
#include "lib/model/ema_model.h"
#include "observers/ema_residuals.h"
#include "observers/fault_signature.h"
#include "observers/residual_generator.h"

namespace emadiag {

/// A residual's nominal window statistics, from a calibration.
struct ResidualBaseline {
  std::string residual;
  double mu = 0, sigma = 1, rms0 = 1;
};

struct ObserverBankOptions {
  EmaResidualOptions residuals;       ///< includes calibration_s (default 30 s)
  double hop_s = 0.5;                 ///< windows are two hops: 1 s every 0.5 s (the papers')
  double false_alarm_rate = 1e-4;     ///< per window and residual, of the chi-square test
  int consecutive = 2;                ///< chi-square exceedances in a row that make an alarm
  double cusum_drift = 1.0;           ///< k [sigma_0]
  double cusum_threshold = 12.0;      ///< h [sigma_0]
  double isolation_horizon_s = 10.0;  ///< an alarm's points_to uses alarms up to this much later
  /// Baselines of a healthy reference (empty: calibrate on the recording's first calibration_s).
  std::vector<ResidualBaseline> reference;
  /// With a reference: windows ending before this are not tested (the observers settle) [s].
  double settle_s = 2.0;
};

/// Classifier inputs of one residual in one window (issue 3 item 5).
struct ResidualFeatures {
  double mean = 0;   ///< z: the normalized window statistic
  double rms = 0;    ///< the residual signal's RMS over the window / its calibration RMS
  double peak = 0;   ///< max |r| / RMS over the window (crest factor)
  double cusum = 0;  ///< max(S+, S-) after the window
};

struct ResidualAlarm {
  std::string residual;
  double first_alarm_s = 0;
  std::string points_to;
};

struct ObserverBankResult {
  std::vector<std::string> residuals;     ///< enabled residuals, in output order
  std::vector<std::string> disabled;      ///< one message per disabled generator
  std::vector<std::string> descriptions;  ///< per enabled residual
  std::vector<double> window_end_s;
  std::vector<std::vector<ResidualFeatures>> windows;  ///< [window][residual]
  std::vector<ResidualAlarm> alarms;                   ///< by first alarm time
  IsolationDecision decision;                          ///< from every alarm of the recording
  double calibration_end_s = 0;  ///< windows ending before this are not tested
  /// The baselines the windows were normalized with (this recording's calibration, or the
  /// reference's), per enabled residual.
  std::vector<ResidualBaseline> baselines;
};

class ObserverBank : public RecordingSink {
 public:
  explicit ObserverBank(const EmaModel& model, ObserverBankOptions options = {});
  ~ObserverBank() override;

  void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) override;
  void write(std::size_t g, const std::vector<std::span<const double>>& columns) override;
  void end() override;

  const ObserverBankResult& result() const { return result_; }

 private:
  struct Output;
  // Picks the slow group (position, current, ...) and the fast one (accelerometers, phase
  // currents), sizes their buffers and hops; InputError when there is no slow group or the fast
  // rate is not a whole multiple of the slow one.
  void assign_rate_groups(const std::vector<RateGroupLayout>& groups);
  // Builds the residual generators and enables those whose channels the recording has (the
  // others are listed in result_.disabled).
  void enable_generators(const std::vector<RateGroupLayout>& groups, const Metadata& metadata);
  void process_hop();
  void calibrate();
  void take_reference_baselines();
  void evaluate(std::size_t window);

  EmaModel model_;
  ObserverBankOptions options_;
  std::vector<std::unique_ptr<ResidualGenerator>> generators_;
  std::vector<Output> outputs_;            // one per enabled residual
  std::vector<double> resolution_;         // per output
  std::vector<std::size_t> first_output_;  // per enabled generator
  std::vector<ResidualGenerator*> enabled_;
  std::vector<RateGroupLayout> layouts_;
  int slow_ = -1, fast_ = -1;
  std::vector<std::vector<double>> buffer_[2];
  std::size_t hop_size_[2] = {0, 0};
  double hop_start_s_ = 0;
  bool calibrated_ = false;
  double alarms_from_s_ = 0;         // calibration_s, or settle_s against a reference
  double chi_square_threshold_ = 0;  // chi2_1(1 - false_alarm_rate), once per recording
  ObserverBankResult result_;
};

/// Streams the files of one recording (CSV, one per rate group, or MAT-files, lib/io/recording_mat.h)
/// into a sink, half a second of each group at a time. A CSV is read chunk by chunk; a MAT-file
/// is read whole first.
void stream_recording(const std::vector<std::string>& paths, RecordingSink& sink,
                          std::vector<std::string>* notices = nullptr);

}  // namespace emadiag
