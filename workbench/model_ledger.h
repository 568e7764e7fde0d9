#pragma once
// The ledger of model versions kept beside a model file (MODEL.toml.ledger.json): each identify run
// appends the version it wrote — effects, parameters, fit per channel, whiteness, cost and BIC — to
// the history of the model it started from, so a user sees the error fall step by step.
#include <nlohmann/json.hpp>
#include <string>

#include "estimation/ema_identification.h"
#include "workbench/compare.h"

namespace emadiag {

/// Where a model's ledger lives.
std::string ledger_path(const std::string& model_path);

/// The history of `start_model` (empty for `base` or a model without a ledger) with the new version
/// appended; written to ledger_path(out_model) whole or not at all. Returns the new ledger.
nlohmann::json append_model_version(const std::string& start_model, const std::string& out_model,
                                    const IdentificationResult& result,
                                    const Comparison& comparison);

}  // namespace emadiag
