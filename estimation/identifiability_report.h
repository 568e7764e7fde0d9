#pragma once
// What an identification says about its estimates beyond their values: the flags on each (at a
// bound, poorly determined, correlated, resting on a few rows or on the input-noise model), the
// flattest direction in words, and the cautions on the fit (an estimated load, channels weighted
// by their motion). Internal to the estimation layer.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "estimation/ema_identification.h"
#include "estimation/ema_output_error.h"
#include "estimation/identification_series.h"
#include "estimation/kinematic_parity.h"
#include "estimation/least_squares.h"

namespace emadiag::detail {

/// The estimate of free parameter p (column f of the fit) with its flags in words.
ParameterEstimate estimate_of(const Parameter& p, Eigen::Index f, const std::vector<int>& free,
                              const ParameterSet& ps, const LeastSquaresSummary& s,
                              const IdentificationOptions& options);
/// A well-determined estimate that its 0.1 % most influential rows move beyond its error.
void flag_estimates_resting_on_few_rows(const EmaOutputError& problem, const std::vector<int>& free,
                                        const LeastSquaresSummary& s, double max_shift,
                                        std::vector<ParameterEstimate>& estimates);
/// An estimate whose information the input-noise compensation mostly cancels.
void flag_estimates_resting_on_the_noise_model(const std::vector<int>& free,
                                               const LeastSquaresSummary& s, double max_share,
                                               std::vector<ParameterEstimate>& estimates);
/// The play between nut and rod on the kinematic parity, when the model has one that is free.
void identify_kinematic_play(const std::vector<Recording>& recordings,
                             const IdentificationOptions& options, IdentificationResult& result);
/// The screw lead on the kinematic parity (estimation/kinematic_parity.h), before the fit, when it
/// is free in `free` and every recording has position and velocity, none derived from the rod:
/// `start` takes it and `free` loses it (the fit holds it); empty otherwise.
std::optional<KinematicLead> lead_from_the_kinematic_parity(
    const std::vector<Recording>& recordings, EmaModel& start, std::vector<int>& free);
/// The lead's estimate in `result` (value, standard error, free), after collect_estimates.
void report_kinematic_lead(const KinematicLead& lead, const IdentificationOptions& options,
                           IdentificationResult& result);
/// The flattest direction of the scaled J'J, in words (nothing when every one is determined).
void warn_flattest_direction(const LeastSquaresSummary& s, const std::vector<std::string>& names,
                             std::vector<std::string>& warnings);
/// Where the model estimates the load: what it took the load to be, in the effect's words.
void add_estimated_load_cautions(const std::vector<Recording>& recordings,
                                 const IdentificationResult& result,
                                 std::vector<std::string>& cautions);
/// Each channel weighted by its third differences' noise estimate (its motion dominates).
void add_motion_dominated_noise_cautions(const std::vector<Series>& data,
                                         std::vector<std::string>& cautions);

}  // namespace emadiag::detail
