#pragma once
// The comparative study: the same windows, splits and network seeds through two pipelines,
//   data_driven  the papers' nine features (classifier/paper_features.h)
//   hybrid       those plus, per window, the observer bank's residual features (z and RMS ratio of
//                every residual) and the efficiency and friction re-identified in the window
//                against the model identified with Ipopt on nominal training data
// each an ensemble of seeded networks (classifier/ensemble.h), scored with the papers' metrics in
// two ways: per network (each network deciding alone; means, spreads and intervals over the
// networks, the papers' "results averaged") and for the ensemble's committee (the mean of the
// networks' outputs deciding; an interval from committees resampled over the networks).
//
// Labels: a window [end - 1 s, end) is NF when it ends by the onset, the run's fault class when it
// starts at or after it; the one window straddling the onset is left out (neither label is true).
// Experiments: every split of the configuration on the default dataset, then the sensitivity
// sweeps on the papers' split (load, or the first split when load is not configured): for each
// level of a swept sensor fault, its branches are replaced by that level's and both pipelines are
// trained and tested again, as the sensor-fault paper varied one fault parameter at a time.
//
// Resume: each condition's windows (DIR/cache/*.windows.csv) and each experiment's per-network
// confusion matrices (DIR/cache/results/*.json) are written as they finish; a rerun with the same
// configuration reads them instead of recomputing.
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "classifier/diagnosis_metrics.h"
#include "study/study_config.h"
#include "study/study_data.h"

namespace emadiag {

/// One test condition's part of a pipeline's result, and how far its inputs lie from what the
/// networks were trained on: a network extrapolates where a test input leaves the training set's
/// [min, max] of that input (tansig units saturate there; what they then output was never fitted).
struct ConditionBreakdown {
  std::string condition;
  std::vector<ConfusionMatrix> per_network;  ///< this condition's test windows only
  ConfusionMatrix committee;                 ///< the ensemble's committee, these windows
  std::size_t windows = 0;
  /// Fraction of its test windows with at least one input outside the training range.
  double outside_training_range = 0;
  /// Per input that leaves the range in any window: the fraction of windows where it does.
  std::map<std::string, double> inputs_outside;
  ConfusionMatrix total() const;  ///< summed over networks
};

/// Spread over networks of fp, fn, mc, ni, isolation_component, isolation_sensor, accuracy (and,
/// for a swept fault, fp_i, fn_i, mc_i, ni_i).
std::map<std::string, Spread> network_spreads(const std::vector<ConfusionMatrix>& per_network,
                                              const std::string& swept_fault = "");

/// The ensemble deciding as one committee (classifier/ensemble.h, decide_committee): its confusion
/// matrix and detection figures, and `resampled`: committees of networks drawn with replacement
/// from the ensemble (kCommitteeResamples of them, the same draws for both pipelines), the
/// bootstrap that gives its figures an interval.
struct CommitteeResult {
  ConfusionMatrix confusion;
  double delay_s = NAN;   ///< mean detection delay over the test faults (NaN: none named)
  double undetected = 0;  ///< fraction of test fault runs never named
  std::vector<ConfusionMatrix> resampled;
};
inline constexpr int kCommitteeResamples = 200;

struct PipelineResult {
  std::string pipeline;               ///< "data_driven" or "hybrid"
  std::vector<std::string> features;  ///< input names
  std::vector<ConfusionMatrix> per_network;
  std::vector<double> delay_s;     ///< per network: mean detection delay over the test faults
  std::vector<double> undetected;  ///< per network: fraction of test fault runs never named
  CommitteeResult committee;
  std::size_t train_windows = 0, test_windows = 0;
  double train_seconds = 0;
  /// Test conditions, in configuration order (a split's; empty for a sweep point).
  std::vector<ConditionBreakdown> per_condition;
  ConfusionMatrix total() const;  ///< summed over networks
  /// network_spreads of per_network, with delay_s and undetected.
  std::map<std::string, Spread> metrics(const std::string& swept_fault = "") const;
  /// The committee's fp, fn, mc, ni, isolation_component, isolation_sensor, accuracy (fp_i ... for
  /// a swept fault), each with the central 95 % of the resampled committees' values; delay_s and
  /// undetected with no interval.
  std::map<std::string, BootstrapFigure> committee_metrics(
      const std::string& swept_fault = "") const;
};

struct ExperimentResult {
  std::string split;  ///< a StudyConfig::splits name, "stand:<test stand>" for the stand split
  std::string sweep_fault;  ///< "" for the default dataset
  double level = 0;
  PipelineResult data_driven, hybrid;
  std::string id() const;
  /// The stand its test windows come from: the split's test stand, else the study's.
  std::string test_stand(const StudyConfig& config) const;
};

/// One point of the model-quality axis: the hybrid on a model of one kind (StudyConfig::models).
struct ModelQuality {
  std::string model;           ///< its kind (kStudyModels)
  std::string identification;  ///< what made it, in words
  /// How well it predicts each stand of the study (study_model_fit_percent) [%].
  std::map<std::string, double> fit_percent;
  /// Every split; their data-driven pipeline is the study's, which does not use the model.
  std::vector<ExperimentResult> splits;
};

struct StudyResult {
  StudyConfig config;
  std::string identification;                    ///< what the identification did, in words
  std::vector<ExperimentResult> splits, sweeps;  ///< on the study's model (the first of models)
  std::vector<ModelQuality> models;              ///< one per StudyConfig::models, in order
  std::map<std::string, double> seconds;         ///< data, identification, training, report, total
  double peak_memory_mb = 0;
  int conditions_cached = 0, experiments_cached = 0;
};

using StudyProgress = std::function<void(const std::string&)>;

/// Runs the study, caching in DIR/cache. Progress lines go to `progress`.
StudyResult run_study(const StudyConfig& config, const std::string& out_dir,
                      const StudyProgress& progress = {});

}  // namespace emadiag
