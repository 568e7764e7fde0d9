#pragma once
// Which parameters an identification fits, and where it starts: the fixed ones, those the
// recordings cannot inform (no temperatures, no position), shape parameters, and those the
// recordings cannot determine at the start (IdentificationOptions::hold_undetermined), each held
// with a warning that says why. Internal to the estimation layer.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimation/ema_identification.h"
#include "estimation/identification_series.h"
#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag::detail {

/// Indices into the model's parameter vector of those fitted: all but the fixed ones, those the
/// recordings cannot inform and shape parameters; a warning for each held automatically.
std::vector<int> free_parameters(const EmaModel& start, const std::vector<Series>& data,
                                 const IdentificationOptions& options,
                                 std::vector<std::string>& warnings);
/// The start vector and bounds: the free parameters, then each thermal recording's initial
/// temperatures (winding, nut) [K]; their names appended to `names`.
void start_and_bounds(const EmaModel& start, const std::vector<Series>& data,
                      const std::vector<int>& free, Eigen::VectorXd& q0, Eigen::VectorXd& lo,
                      Eigen::VectorXd& hi, std::vector<std::string>& names);
/// Of `free`, those the fit keeps after holding the ones the recordings cannot determine at the
/// start (options.hold_undetermined), each with a warning and in result.held_undetermined.
std::vector<int> hold_undetermined(const EmaModel& start, const std::vector<Series>& data,
                                   const std::vector<int>& free,
                                   const IdentificationOptions& options,
                                   IdentificationResult& result);
/// Without a measured load: the torque constant held (the recordings fix only ratios).
std::vector<int> hold_the_torque_scale(const EmaModel& start,
                                       const std::vector<Recording>& recordings,
                                       std::vector<int> free, IdentificationResult& result);
/// The power flow's switch effect held where the recordings cross the switch under load (the
/// load back-driving the screw, or a resolved speed reversal under load) at under 1 % of the
/// samples.
std::vector<int> hold_an_unexercised_switch(const EmaModel& start, const std::vector<Series>& data,
                                            std::vector<int> free, IdentificationResult& result);

/// Of `free`, all but the shapes of the effects that shape the base model (the power flow
/// switch's width), each added to result.held_undetermined: what a fit that could not settle them
/// holds at the start.
std::vector<int> hold_base_model_shapes(const EmaModel& start, std::vector<int> free,
                                        IdentificationResult& result);

}  // namespace emadiag::detail
