#pragma once
// Step 1 of explain: the score test of every catalog effect the model lacks, at the best point
// of its shape grid, against the model's own sensitivities (or, for play, the kinematic parity).
// Internal to explain.
#include <string>
#include <vector>

#include "estimation/model_fit.h"
#include "lib/model/ema_model.h"
#include "workbench/explain.h"
#include "workbench/explain_context.h"

namespace emadiag::explain_steps {

// The share of the speed rows at which the load back-drives the screw: power_flow below -5 (tau_s
// omega below -5 P_eps), where the power-flow blend gives the driving torque under 1 % of the
// weight for drive efficiencies of 0.5 to 0.95. Under a constant load that opposes the motion
// (F = F0 tanh(v / v_eps)) the power never flows back, and a back-drive efficiency acts only
// inside the blend at the reversals, where it looks like low-speed friction.
double back_driven_share(const EmaModel& m, const ModelFit& f);

// Every catalog effect the model lacks, best screen first.
std::vector<Screened> screen_candidates(const Context& x);

}  // namespace emadiag::explain_steps
