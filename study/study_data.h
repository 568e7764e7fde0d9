#pragma once
// The study's data: for every condition, the simulated runs reduced to per-window tables (the
// papers' window statistics and the hybrid's residual and parameter features), cached on disk.
//
// Per condition three runs are simulated: nominal, ball_jam and spall (scenario_config, so each is
// the scenario of the catalog). The sensor-fault cases are injected into the nominal run's stream
// (SensorFaultSink), as the papers injected theirs into baseline data: one nominal simulation
// feeds nominal, tc_drift, tc_bias, accel_z_scaling, accel_x_dead and every sweep point. Each
// branch streams into a PaperFeatureExtractor, an ObserverBank and a WindowedParameterEstimator
// built on the identified model, so nothing of the 24 kHz signals is ever held whole.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "classifier/paper_features.h"
#include "lib/model/ema_model.h"
#include "study/study_config.h"

namespace emadiag {

/// One branch of a condition: a scenario (or a sweep point of one) as windows.
struct BranchWindows {
  std::string name;         ///< scenario name; sweep points add "@fault=level"
  std::string fault;        ///< class of the fault part ("nominal" for none)
  std::string sweep_fault;  ///< "" for the default dataset, else the swept fault
  double sweep_level = 0;   ///< its level (config units)
  std::vector<PaperWindowStatistics> paper;
  std::vector<std::vector<double>> hybrid;  ///< per window, ConditionData::hybrid_names order
};

struct ConditionData {
  std::string stand = kTestStand;  ///< StudyConfig::stand or one of its test_stands
  TestCondition condition;
  std::vector<std::string> hybrid_names;
  std::vector<BranchWindows> branches;
  double seconds = 0;  ///< wall time to generate
  /// The condition's name, after "STAND:" on any stand but the test stand.
  std::string name() const;
};

/// The names of the hybrid's extra features for a bank with these residuals.
std::vector<std::string> hybrid_feature_names(const std::vector<std::string>& residuals);

/// Simulates and reduces one condition on one stand (single thread).
ConditionData generate_condition(const StudyConfig& config, const std::string& stand,
                                 const TestCondition& condition, const EmaModel& identified);

/// The model the hybrid's observers use: the base model's mechanics (torque constant, inertia,
/// efficiency, viscous friction) identified with Ipopt on the first identification_s of every
/// low-load nominal run of the study's stand (all nominal runs when there are none); thermal and
/// geometric parameters from the datasheet (the test stand's: the catalog's values; the foreign
/// stand's: foreign_stand_datasheet). `summary` gets a line of what happened.
EmaModel identify_study_model(const StudyConfig& config, std::string* summary);

/// The hybrid's model of each kind of StudyConfig::models (kStudyModels):
///   identified               identify_study_model
///   identified_with_effects  the same with the stand's effects (StudyConfig::effects) added and
///                            their own parameters identified too
///   datasheet                the identification's start: the datasheet's values, unidentified
///   true                     the test stand's truth: the base model with the effects, at the
///                            catalog's values (the test stand only: the foreign stand has none)
/// `summary` gets a line of what made it.
EmaModel study_model_of_kind(const StudyConfig& config, const std::string& kind,
                             std::string* summary);

/// How well a model predicts a stand of the study, held out from its identification: compare's
/// fit of the speed predicted over kModelFitHorizonS (workbench/compare.h) on the
/// kModelFitSeconds after the identification's seconds of each nominal low-load run [%].
inline constexpr double kModelFitSeconds = 20.0, kModelFitHorizonS = 0.1;
double study_model_fit_percent(const StudyConfig& config, const EmaModel& model,
                               const std::string& stand);

/// The branch names a condition has under `config`, in generation order.
std::vector<std::string> condition_branch_names(const StudyConfig& config,
                                                const TestCondition& condition);

/// The cache file of a condition's windows in DIR: <condition>.windows.csv on the test stand,
/// foreign_<variation>-<condition>.windows.csv on the foreign stand.
std::string condition_cache_path(const std::string& dir, const std::string& stand,
                                 const TestCondition& condition);

/// Cache: DIR/<condition>.windows.csv, valid while its key matches. Written atomically. Reading
/// keeps the branches of `wanted` (in that order) and returns nothing when one is missing.
void write_condition_cache(const std::string& path, const std::string& key,
                           const ConditionData& data);
std::optional<ConditionData> read_condition_cache(const std::string& path, const std::string& key,
                                                  const std::vector<std::string>& wanted);

}  // namespace emadiag
