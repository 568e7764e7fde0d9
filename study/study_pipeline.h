#pragma once
// One pipeline of one experiment of the comparative study (study/study.h): the training and test
// windows the experiment's split and sweep point select, the networks' inputs (the papers'
// features, and for the hybrid pipeline the residuals and identified parameters too), the RPROP
// ensemble trained on them, and its detection and classification figures per network, for the
// committee and per test condition; and the cache's JSON form of that result. Internal to the
// study layer.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "study/study.h"

namespace emadiag::detail {

/// Trains `networks` networks of the hybrid (or the data-driven) pipeline on the training
/// windows of `split` (and sweep point `sweep_fault` at `level`, when given) and tests them.
PipelineResult run_pipeline(const std::vector<ConditionData>& data, const StudyConfig& c,
                            const std::string& split, const std::string& sweep_fault, double level,
                            bool hybrid, int networks);

/// The result as the study's cache holds it, and back (a damaged file throws nlohmann::json's
/// exceptions: the study then computes the experiment again).
nlohmann::json pipeline_to_json(const PipelineResult& r);
PipelineResult pipeline_from_json(const nlohmann::json& j);

}  // namespace emadiag::detail
