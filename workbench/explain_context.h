#pragma once
// What every step of explain reads (Context), what it keeps of each candidate (Screened), and
// the helpers the steps share: the refit groups and options, the candidate's model with its
// shape, the dBIC of a cost drop, per-channel excess. Internal to explain (workbench/explain.h).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "estimation/ema_identification.h"
#include "estimation/model_fit.h"
#include "estimation/prepared_recordings.h"
#include "lib/model/ema_model.h"
#include "lib/recording.h"
#include "workbench/explain.h"

namespace emadiag::explain_steps {

// A candidate whose refit's gain clears the information criterion and is large enough to matter.
bool confirmed_by_refit(const CandidateEffect& c, const ExplainOptions& o);

// Confirmed, and not only at the steps where an input jumps within a sample: there the one-step
// prediction misses on nominal data too (unresolved_input_times), so a gain there shows nothing.
bool confirmed_on_resolved_rows(const CandidateEffect& c, const ExplainOptions& o);

// The cost drop from fit a to fit b on the given rows: sum of 1/2 (r_a^2 - r_b^2).
double cost_drop_on(const std::vector<Eigen::Index>& rows, const ModelFit& a, const ModelFit& b);

// The largest canonical correlation between the spans of two orthonormal bases.
double canonical_correlation(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// The model's own fitted columns: every parameter but the shapes the fit holds, the lead without
/// position, and those the user holds (explain --fix: the datasheet's values, which no refit moves
/// either).
std::vector<std::string> base_columns(const EmaModel& m, const ModelFit& f,
                                      const std::vector<std::string>& held);

/// Each of e's shape parameters with its value in `shape` (a point of shape_grid: the shapes'
/// values in the order of e's parameters); as many as `shape` holds.
std::vector<std::pair<const ParameterSpec*, double>> shape_values(const Effect& e,
                                                                  const std::vector<double>& shape);

/// Model with `e` added at its defaults and its shape parameters at `shape`, in order.
EmaModel with_shape(const EmaModel& m, const Effect& e, const std::vector<double>& shape);

/// Model with `e` added at its absent values and the shape parameters at `shape` values.
EmaModel with_absent(const EmaModel& m, const Effect& e, const std::vector<double>& shape);

/// The model's effect that estimates the load (EffectTraits::models_the_load); nullptr if none.
const Effect* load_effect_of(const EmaModel& m);

/// The shape values tried in the screen: every combination of the shapes' refit grids (a shape
/// without one at its default), in the order of the effect's parameters.
std::vector<std::vector<double>> shape_grid(const Effect& e);

/// The effect's own parameters the screen tests: all but its shapes (at the effect's absent
/// values the residual does not depend on them).
std::vector<std::string> free_of(const Effect& e);
/// The effect's own parameters a refit frees: free_of's and the shapes the fit estimates (a
/// Stribeck speed, a cogging phase), each started at its grid point.
std::vector<std::string> refitted_of(const Effect& e);

/// The parameters a refit frees with a candidate of domain d: the base parameters it trades off
/// with (parameters_refitted_with), so that with and without the effect are fitted alike.
const std::vector<std::string>& refit_group(ParameterDomain d);

/// The domain of the catalog effect named `effect` (mechanical or thermal).
ParameterDomain domain_of(const std::string& effect);
/// The refit group of the catalog effect named `effect`.
const std::vector<std::string>& refit_group(const std::string& effect);

/// The two refit groups; compared by address (`&group == &kThermalGroup`).
extern const std::vector<std::string>& kMechanicalGroup;
extern const std::vector<std::string>& kThermalGroup;

/// Identification options freeing only `group` and `own`, with every row: dBIC compares two
/// fits' objectives over the same rows, which leaving out outlying rows (each fit its own, and
/// the misfit a missing effect causes among them) would break. The input-noise term stays unless
/// ExplainOptions::compensated_refits is off (doc/decisions.md §54).
IdentificationOptions refit_options(const ExplainOptions& x, const EmaModel& m,
                                    const std::vector<std::string>& group,
                                    const std::vector<std::string>& own);

/// The lag-1 autocorrelation of the speed rows' residuals (0 with fewer than 3 rows).
double lag1(const ModelFit& f);

/// Per channel: the cost above white noise, and the share of it in 1 s window means.
struct ChannelExcess {
  std::string channel;
  double excess = 0, trend_share = 0;
};

/// Each channel's excess on fit f.
std::vector<ChannelExcess> channel_excess(const ModelFit& f);

// The RMSE of a channel in the comparison [SI] (0 when it has none).
double rmse_of(const Comparison& c, const std::string& channel);

// One sample's white noise on a channel (noise_sigma), the largest over the recordings [SI].
double sample_noise(const std::vector<Recording>& recordings, const std::string& channel);

// The lowest sample rate of the speed channel over the recordings [Hz].
double slowest_speed_rate(const std::vector<Recording>& recordings);

// What every stage reads: the inputs, the model's fit as given, and its effective sample size.
struct Context {
  const EmaModel& model;
  const std::vector<Recording>& recordings;
  const PreparedRecordings& prepared;  // the recordings as every evaluation and refit reads them
  const ExplainOptions& o;
  const ModelFit& f0;
  double f;  // effective sample fraction (1 - rho) / (1 + rho)
  double n;  // rows of f0
};

// A catalog effect the model lacks, with what the screen and the refit found of it.
struct Screened {
  CandidateEffect c;
  Eigen::MatrixXd basis;      // its sensitivities with S_b projected out, orthonormal
  std::vector<double> shape;  // the shape values of its best screen
  // the shape values of its refit: the grid's where the fit holds them, the estimates where it
  // fits them (a Stribeck speed); empty until refitted
  std::vector<double> refitted_shape;
  std::vector<std::pair<std::vector<double>, double>> shape_screens;  // each grid point's p-value
  double surviving = 1;     // |S_e perp| / |S_e|: what S_b leaves of its signature
  bool blind = false;       // S_e = 0: the residuals do not depend on it at all
  bool kinematic = false;   // screened and confirmed on the kinematic parity
  std::string cannot_show;  // why this recording cannot show it (then not refitted, not named)
  std::string needs;        // what it needs, when that is not its excitation (a channel)
  std::vector<ChannelExcess> excess_with;  // of its refit
  // dBIC of its refit on the rows away from the power flow's switch (off_switch_rows)
  double delta_bic_off_switch = 0;
  // dBIC of its refit on the speed and position rows outside the slowest quarter (at_speed_rows)
  double delta_bic_at_speed = 0;
  double slow_speed_rad_s = 0;  // the top of the slowest quarter's |omega|
  // its refit's cost drop on the speed and position rows below and above their median rod
  // position (stroke_halves); unset without a position channel
  std::optional<std::pair<double, double>> stroke_half_drops;
  double cost_with = 0;  // its refit's final cost (refitted only)
  int refit_dof = 0;     // the parameters its refit adds (refitted_of; refitted only)
};

// The BIC's gain of a refit whose cost fell by `drop` with `dof` more free parameters: 2 f drop
// - dof ln(f n), f the effective sample fraction.
double delta_bic_of(const Context& x, double drop, int dof);

// A candidate refused before it is named: the evidence appended to its own (from "; ..."), and
// the verdict that says why when nothing is named.
struct Refusal {
  std::string effect, evidence, verdict;
};

}  // namespace emadiag::explain_steps
