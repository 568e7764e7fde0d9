#pragma once
// Identification of the EMA model's parameters from recordings (output error, weighted least
// squares; doc/identification.md).
//
// The recording's measured current i and load F drive the model (a model with unmeasured_load
// estimates the load, and may then be fitted to recordings without a load channel). The cost is
//   f(p) = 1/2 sum (y_model - y_measured)^2 / sigma^2
// over the mechanical outputs (shaft speed, rod position) and the thermal outputs (winding and nut
// temperature), sigma each channel's noise estimated from the data (robust second differences).
//
// Integrating states. Driven by the measured current, the shaft speed is an open-loop integrator of
// the torque balance: any torque error accumulates without bound, so a plain output-error fit over
// a whole recording drifts. By default (segment_s = 0) emadiag predicts speed and position one
// step ahead from each measured state (doc/decisions.md §19: the measured state re-anchors every
// step, and the row's variance carries the start's noise). With segment_s > 0 it uses multiple
// shooting with re-anchoring and variable projection instead: the record is cut into segments of
// segment_s; each starts at the measured speed and position, and its two initial-state
// corrections (speed, angle) are eliminated per segment by projecting the residual and the
// Jacobian onto the orthogonal complement of their sensitivities (Golub-Pereyra, with Kaufman's
// Jacobian). Either way the parameters see the dynamics, never an accumulated drift. The thermal
// states are stable, so they are simulated over the whole recording (at thermal_step_s, driven by
// block means of the losses at the measured load and speed) from initial temperatures estimated per
// recording.
//
// Exact derivatives: forward-mode automatic differentiation (Dual numbers; four segments at once
// in LaneDual for the base model) through the same RK4 and the same model code as the simulator.
// Solver: solve_least_squares (Ipopt; NLopt global start). Parameters that the data cannot tell
// apart are flagged with the reason in words.
#include <map>
#include <string>
#include <vector>

#include "estimation/least_squares.h"
#include "estimation/prepared_recordings.h"
#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag {

struct IdentificationOptions {
  IdentificationOptions() {
    solver.acceptable_cost_change = 1e-10;
    solver.standard_error_tolerance = 1e-3;
    solver.tolerance = 1e-8;
  }
  LeastSquaresOptions solver;  ///< Ipopt / NLopt settings (here: tolerance 1e-8, cost change 1e-10)
  /// Mechanical shooting segment [s]; 0 (default): one-step-ahead prediction from each measured
  /// state (see above); longer segments use variable projection of their initial state.
  double segment_s = 0.0;
  double thermal_step_s = 0.1;  ///< step (and averaging block) of the thermal model
  /// Parameters held at their values (`--fix NAME=VALUE` sets the value first).
  std::vector<std::string> fixed;
  /// Before the fit, hold at its start value each free parameter the recordings cannot
  /// determine: one whose standard error at the start, with unit residual variance (the rows are
  /// weighted by their noise: what a fit of the right model would reach), exceeds
  /// max_prior_relative_stderr times its scale, the largest of |start|, its catalog default's
  /// magnitude (Parameter::typical) and 1e-3 (max - min). Worst first, the rest judged again
  /// after each: holding one side of a trade-off determines the other. A warning names each,
  /// with the error it would have had and its partner in the trade-off.
  /// On a warm stand the thermal block is such (the winding's heat capacity, standard error
  /// 1e149 J/K on 12 s); fitted anyway, Ipopt wanders along the flat directions to its
  /// iteration limit and the mechanics come out 4 % off.
  bool hold_undetermined = true;
  double max_prior_relative_stderr = 1.0;
  /// Flags: relative standard error above this, |correlation| above max_correlation, or within
  /// bound_tolerance (relative to the range) of a bound.
  double max_relative_stderr = 0.2;
  double max_correlation = 0.99;
  double bound_tolerance = 1e-4;
  /// Flag: leaving out the 0.1 % most influential rows (1 to 50) of a parameter moves it by more
  /// than 3 standard errors and more than this fraction of its value (estimation/row_influence.h).
  double max_few_rows_shift = 0.02;
  /// Bias-compensate the one-step speed rows for the noise of the measured current and load
  /// (errors in variables; the cost term of EmaOutputError, doc/identification.md). On by
  /// default: plain least squares shrinks the input gains (K_t / J) by the inputs' noise, J +4 to
  /// +6 % at 2-10 kHz. Use it with outlier_sigma: alone it unmasks the bias of the steps below.
  bool compensate_input_noise = true;
  /// Flag (with compensate_input_noise): the compensation cancels more than this share of a
  /// parameter's curvature, i.e. its standard error (the sandwich, LeastSquaresSummary) exceeds
  /// 1 / (1 - share) times plain least squares' one. Its value then rests on the noise model.
  /// Over 8 seeds of sine-spring and sine-constant at 1-6 kHz, estimates within 2 % had a share
  /// of at most 12 %, the inertia's estimates 4-64 % off had 29-89 %.
  double max_noise_share = 0.2;
  /// > 0 (default 4): one-step rows (speed, position) beyond this many robust sigmas of their
  /// channel at the solution are left out and the fit repeated, until the set stays (at most
  /// max_outlier_rounds refits); 0: every row stays. These are the steps whose inputs move
  /// within a sample (the start from rest, the power-flow switches): the mid-step inputs are
  /// wrong there, and at 1 kHz they biased the inertia by -31 %. At most max_outlier_fraction of
  /// a channel's rows are left out (the largest); more beyond the level means the model misses
  /// broadly, and a warning says so. An estimate that moves by more than 3 standard errors when
  /// the rows beyond 3/4 of this level are left out instead is flagged.
  double outlier_sigma = 4.0;
  int max_outlier_rounds = 3;
  double max_outlier_fraction = 0.01;
};

struct ParameterEstimate {
  std::string name, unit;
  double value = 0, standard_error = 0, start = 0;
  bool fixed = false;
  std::vector<std::string> flags;  ///< why the data cannot tell this parameter, in words
};

struct IdentificationResult {
  LeastSquaresSummary summary;
  EmaModel model;                             ///< the start model with the identified values
  std::vector<ParameterEstimate> parameters;  ///< every model parameter (fixed ones too)
  std::vector<std::string> free_names;        ///< the order of summary.parameters' first entries
  std::map<std::string, double> fit_percent;  ///< per channel, NRMSE fit of the identified model
  std::map<std::string, double> noise_sigma;  ///< the weights' sigmas, per channel
  std::vector<std::string> warnings;          ///< identifiability in words
  /// Held before the fit as undetermined by the recordings (hold_undetermined), in that order.
  std::vector<std::string> held_undetermined;
  /// Rows left out of the fit as outlying (outlier_sigma), of the rows in total.
  int left_out_rows = 0, rows = 0;
  /// 1/2 |r|^2 over every row at the estimate, the left-out ones too, without the cost term: the
  /// cost compare and explain see (summary.final_cost is the objective the solver minimized).
  double cost_every_row = 0;
  /// cost_every_row plus the input-noise term over every row (compensate_input_noise; else
  /// equal): the objective over the same rows for any model, which a compensated fit lowers
  /// when an effect is added where cost_every_row need not fall (the model ledger's BIC).
  double objective_every_row = 0;
  /// Whether the fit can be used, and the sentences why not or what to know anyway
  /// (estimation/fit_usability.h).
  bool usable = false;
  std::vector<std::string> undetermined, cautions;
  bool converged() const { return summary.converged(); }
};

/// Whether a recording has, in its speed's rate group (as identification reads them), the rod
/// position (each step's rotor angle; the kinematic parity) and the winding and nut temperatures
/// (the thermal rows).
bool has_rod_position(const Recording& recording);
bool has_temperatures(const Recording& recording);

/// InputError when `model` has an effect that depends on the rotor angle (cogging, spall) and a
/// recording has no rod position: the one-step prediction takes each step's angle from it, and
/// without it would evaluate the effect at angle 0 at every step (a constant torque).
void require_rotor_angle(const EmaModel& model, const std::vector<Recording>& recordings);

/// MATLAB compare's NRMSE fit: 100 (1 - |y - yhat| / |y - mean(y)|) [%]; NaN for a constant y.
double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat);
/// A fit for print: "97.657" (`decimals`), or "n/a" when undefined (the measurement does not vary).
std::string fit_text(double fit_percent, int decimals = 3);

/// The derivative check: the exact (automatic-differentiation) Jacobian of the identification's
/// weighted residuals against central finite differences, at the start model's free parameters.
struct DerivativeCheck {
  double max_abs_difference = 0, max_abs_entry = 0;
  int rows = 0, columns = 0;
  /// The Gauss-Newton matrix J'J as the problem forms it (skipping known zero blocks) against the
  /// dense product: max |difference| and max |entry|.
  double max_normal_matrix_difference = 0, max_normal_matrix_entry = 0;
  /// With compensate_input_noise: the cost term's exact gradient against central differences of
  /// its value, max |difference| and max |entry|.
  double max_term_gradient_difference = 0, max_term_gradient_entry = 0;
};
DerivativeCheck check_identification_derivatives(const EmaModel& start,
                                                 const std::vector<Recording>& recordings,
                                                 const IdentificationOptions& options = {});

/// What the recordings' inputs do not let a one-step prediction resolve, in words (one warning per
/// recording whose current or load jumps within a sample at more than a few steps). identify
/// reports these among its warnings; explain adds them to a verdict that names an effect.
std::vector<std::string> input_resolution_warnings(const std::vector<Recording>& recordings);
/// Per recording, the times [s] of the samples after which the current or the load jumps within
/// one sample (the steps input_resolution_warnings counts).
std::vector<std::vector<double>> unresolved_input_times(const std::vector<Recording>& recordings);

/// Identifies the free parameters of `start` from one or more recordings (shared parameters,
/// per-recording initial temperatures). InputError naming the channel a recording lacks.
IdentificationResult identify_parameters(const EmaModel& start,
                                         const std::vector<Recording>& recordings,
                                         const IdentificationOptions& options = {});
/// The same on recordings prepared once (estimation/prepared_recordings.h), for many fits on one
/// set of recordings.
IdentificationResult identify_parameters(const EmaModel& start, const PreparedRecordings& prepared,
                                         const IdentificationOptions& options = {});

}  // namespace emadiag
