#pragma once
// Whether a recording can show an effect at all: the channels it acts through, the excitation
// it needs (back-driven power, resolved angle periods, slow passes); and the cautions the data
// call for whatever the verdict. Internal to explain.
#include <string>
#include <vector>

#include "lib/model/ema_model.h"
#include "workbench/explain.h"
#include "workbench/explain_context.h"

namespace emadiag::explain_steps {

// Why this recording cannot show effect e: a channel it acts through is missing (then `needs`
// names the channel), or the excitation it needs is (empty when neither).
struct MissingExcitation {
  std::string reason, needs;
};

/// Whether the recording's samples resolve effect e's angle period at `shape` (a point of its
/// shape grid): at least min_resolved_angle_share of the moving samples hold
/// min_samples_per_angle_period samples a period. True for an effect without an angle period.
bool angle_period_resolved(const Context& x, const Effect& e, const std::vector<double>& shape);

/// Why this recording cannot show e (`share`: the back-driven share of its speed rows).
MissingExcitation missing_excitation(const Context& x, const Effect& e, double share);

// What this recording's data call for, whatever the verdict: inputs that jump within a sample, a
// slow rate, a speed derived from the rod, the effects it cannot show.
std::vector<std::string> data_cautions(const Context& x, const std::vector<std::string>& hidden);

}  // namespace emadiag::explain_steps
