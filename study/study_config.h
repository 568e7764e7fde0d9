#pragma once
// What a comparative study runs: which data, which classifier settings, which splits and sweeps.
// The defaults are the papers' protocol (the EMA-diagnostics paper sections 3-5, the sensor-fault
// paper section VII); a TOML file
// (`emadiag study --config FILE`) overrides any of them:
//
//   seed = 1                      # study seed: data, sensor faults, networks
//   threads = 2
//   [data]
//   stand = "test_stand"          # or "foreign/VARIATION": the foreign stand (doc/study.md)
//   test_stands = []              # the stand split's test stands, named alike
//   effects = []                  # catalog effects every stand's truth has (doc/study.md)
//   conditions = ["sine-constant-low", ...]   # default: all 8
//   duration_s = 180.0            # each run; the fault starts at onset_s
//   onset_s = 90.0
//   [identification]
//   seconds = 10.0                # of each nominal training condition, for the hybrid's model
//   [hybrid]
//   models = ["identified"]       # the model-quality axis: each kind's model (kStudyModels)
//   [classifier]
//   networks = 30                 # per ensemble
//   epochs = 200
//   threshold = 0.5               # decision threshold on the outputs
//   validation_fraction = 0.0     # > 0: each network holds out this share and stops early
//   max_validation_failures = 6   #      after this many epochs without a better validation mse
//   nominal_reference = "recording"  # or "training": where TD's range and DI's thresholds
//                                    # come from
//   input_scaling = "standardize"    # or "mapminmax"
//   [splits]
//   names = ["load", "time_blocks"]   # and "stand" (with data.test_stands)
//   [sweeps]
//   networks = 30                 # per sweep point
//   tc_bias = [0.0, 0.2, ...]     # fraction of the pre-onset peak-to-peak (1.0 = 100 %)
//   tc_drift = [0.005, ...]       # degF/s
//   accel_z_scaling = [0.1, ...]  # factor
//
// Unknown keys, wrong types and impossible values are InputErrors naming the key.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "datasets/test_stand.h"

namespace emadiag {

/// A split of the windows into training and test sets.
///   load         train on the low-load conditions, test on the high-load ones (the papers')
///   time_blocks  every condition in both: train on windows inside [0, T/4) and [T/2, 3T/4),
///                test on [T/4, T/2) and [3T/4, T) (T the run length; windows never straddle)
///   stand        train on every window of the study's stand, test on every window of a test
///                stand (the same conditions and faults on another stand): one experiment per
///                test stand, "stand:<test stand>"
/// load and time_blocks use the study's stand only.
inline constexpr const char* kStudySplits[] = {"load", "time_blocks", "stand"};

/// The stand a study's runs come from: emadiag's own (datasets/test_stand.h, the base model's
/// structure with the catalog's effects), or the foreign stand's variation V as "foreign/V"
/// (datasets/foreign_stand_run.h: written apart from lib/model, unlike it where real rigs are).
inline constexpr const char* kTestStand = "test_stand";
/// The foreign stand's variation of a stand name, "" for the test stand.
std::string foreign_variation(const std::string& stand);

/// The kinds of model the hybrid can run on (study/study_data.h, study_model_of_kind): the
/// identified base model, the same with the stand's effects, the datasheet's unidentified, the
/// test stand's truth.
inline constexpr const char* kStudyModels[] = {"identified", "identified_with_effects", "datasheet",
                                               "true"};

/// The sweepable sensor faults and their unit in the config.
inline constexpr const char* kSweepFaults[] = {"tc_bias", "tc_drift", "accel_z_scaling"};

/// Limits on the config's sizes, so that a typo (1e30 s) is an error rather than a run that never
/// ends: an hour per run is 20 times the default study's 180 s.
inline constexpr double kMaxDurationS = 3600.0;
inline constexpr int kMaxThreads = 256;

struct StudyConfig {
  std::uint64_t seed = 1;
  int threads = 2;
  /// Where the runs come from (kTestStand or "foreign/V"): the hybrid's model is identified on
  /// this stand's nominal training runs, and every split but `stand` uses its runs only.
  std::string stand = kTestStand;
  /// The stands the `stand` split tests on (none by default).
  std::vector<std::string> test_stands;
  /// Catalog effects in every stand's truth (test stand: at the catalog's values; foreign stand:
  /// the family's hidden effect of that name). None by default.
  std::vector<std::string> effects;
  /// The hybrid's models (kStudyModels): the first is the study's (every split and sweep); each
  /// other reruns the splits with its own hybrid features, the model-quality axis.
  std::vector<std::string> models = {"identified"};
  std::vector<TestCondition> conditions;  ///< default: the 8 of the EMA-diagnostics paper
  double duration_s = 180.0, onset_s = 90.0;
  double identification_s = 10.0;
  int networks = 30, epochs = 200;
  double threshold = 0.5;
  /// Early stopping (EnsembleOptions): the share of training windows each network holds out,
  /// 0 (default, the papers' 200 epochs) or up to 0.5; and MATLAB's max_fail.
  double validation_fraction = 0.0;
  int max_validation_failures = 6;
  std::vector<std::string> splits = {"load", "time_blocks"};
  /// Where TD's nominal temperature range and DI's slope thresholds come from: "recording" (the
  /// windows of the run's own fault-free calibration segment, as the observer bank calibrates) or
  /// "training" (every nominal training window: one reference for all conditions).
  std::string nominal_reference = "recording";
  /// The networks' input scaling (classifier/ensemble.h): "standardize" (default) or
  /// "mapminmax" (MATLAB's default for the papers' networks).
  std::string input_scaling = "standardize";
  /// Paper features (kPaperFeatureNames) withheld from both pipelines: an ablation, to see what a
  /// result rests on. Default: none.
  std::vector<std::string> leave_out;
  int sweep_networks = 30;
  std::map<std::string, std::vector<double>> sweeps;  ///< fault -> levels (config units)

  /// The default study (the README's main job).
  static StudyConfig defaults();
  /// `--quick`: 4 conditions of 60 s, 5 networks of 100 epochs, two levels per sweep.
  static StudyConfig quick();
  /// `base` overridden by the keys of a TOML file. InputError naming the file and key.
  static StudyConfig from_toml(const std::string& path, StudyConfig base = defaults());
  /// Checks the whole configuration (impossible splits, empty sets); InputError naming the key.
  void validate() const;
  /// The study's stand, then its test stands.
  std::vector<std::string> stands() const;
  /// The fault-free start of every run that calibrates the observer bank and TD's range [s]:
  /// min(40 s, 0.8 onset).
  double calibration_s() const;
  /// A string that changes whenever a branch's simulated data would (for the cache; which branches
  /// a condition needs is checked by name).
  std::string data_key() const;
};

}  // namespace emadiag
