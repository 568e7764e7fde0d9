#pragma once
// explain: which physical effect the model is missing (doc/workbench.md, step 3).
//
// 1. Screen (no refit). With the model's weighted residual r, the sensitivities S_b to the
//    model's own parameters (and the nuisance initial temperatures) and S_e to a candidate's
//    parameters at their absent values, adding e lowers the cost, to first order, by
//      d_e = 1/2 (|P[S_b S_e] r|^2 - |P[S_b] r|^2)
//    (a score test). With rho the lag-1 autocorrelation of the speed residual, the effective
//    sample fraction is f = (1 - rho) / (1 + rho), and T_e = 2 f d_e is chi-square with dim(e)
//    degrees of freedom when e is absent. Shape parameters (a Stribeck speed) are held at a small
//    grid of values and the best taken; a back-drive efficiency starts equal to the drive one.
// 2. Confirm the leaders (significant at p_screen, at most `refits` of them) by identifying the
//    model with and without the effect (Ipopt, identify's settings with every row kept), and score
//    the change by BIC on the effective sample size: dBIC = 2 f (cost_without - cost_with) -
//    k ln(f n), the costs the refits' objective: 1/2 |r|^2 plus identify's input-noise term,
//    whose expectation is the noise-free misfit (doc/decisions.md §54).
//    explained_fraction = (cost_without - cost_with) / cost_without. A candidate with a shape
//    parameter is refitted at its screen's best grid point and, if that refit confirms it, at
//    every other grid point whose screen is significant, the best counting.
//    The split of the drop between rows (below) compares the two fits row by row, both weighted
//    from the start model's K_t and J, as identification weights the refits.
// 3. Verdict: the refitted leader with dBIC > min_delta_bic (and explaining at least
//    min_explained_fraction) names the missing effect, provided
//    its cost drop on the rows away from steps whose inputs jump within a sample
//    (unresolved_input_times, the start from rest among them) clears min_delta_bic too (else the
//    verdict says where the gain is); of several such, the one with the largest dBIC on those
//    rows (candidates are listed in that order), and whose gain holds on data its refit did not
//    see: refitted with and without it on all but one of held_out.folds contiguous time spans of
//    each recording, it predicts the span held out better, in the median over the spans
//    (held_out_prediction.h: the speed over 0.1 s, or the temperatures for a thermal effect;
//    the first held_out_tests candidates are tested, a refused one's verdict says that the base
//    model misfits and no catalog effect explains it); when two
//    leaders' projected sensitivities are nearly parallel (largest canonical correlation above
//    0.98) it says the recording cannot tell them apart and what excitation would. When no effect
//    qualifies and one channel carries most of the excess residual as a step or ramp that the
//    others do not show, it says that looks like a sensor fault on that channel, not physics.
//    Efficiency asymmetry is not refitted, and never named, on a recording whose load back-drives
//    the screw at fewer than min_back_driven_share of its speed samples (a constant load opposing
//    the motion), nor Stribeck friction on one whose speed crosses the Stribeck band within a
//    few samples at every pass (a triangle profile's reversals), nor Coulomb friction on one
//    whose load always opposes the motion and reverses within a few samples; a named effect
//    whose signature resembles such a candidate says so. A named effect mostly absorbed by the
//    model's own parameters says which other significant candidate it was told from on the few
//    rows where the two differ.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "workbench/compare.h"
#include "workbench/held_out_prediction.h"
#include "workbench/misfit_shapes.h"

namespace emadiag {

struct ExplainOptions {
  /// The catalog effects screened (each must be in the catalog, and neither in the model nor an
  /// effect explain never names); empty, the default: every effect the model lacks. To ask
  /// whether one of a few effects is missing, e.g. a look-alike of the one named
  /// (`explain --candidate`).
  std::vector<std::string> candidates;
  double p_screen = 1e-3;  ///< screen significance for a refit
  int refits = 4;          ///< leaders confirmed by refitting
  /// A leader is not refitted when its screen statistic is below this fraction of the best dBIC
  /// confirmed so far: the screen is the refit's first-order gain, so it cannot overtake.
  double outscored = 0.25;
  /// A candidate whose signature keeps less than this fraction of its norm once the model's own
  /// sensitivities are projected out cannot be shown by the recording (said, not named) unless
  /// its refit clears min_delta_bic: the refit compares with those parameters refitted too.
  double absorbed = 0.05;
  double min_delta_bic = 10.0;  ///< "strong" evidence (Kass & Raftery)
  /// The least share of the weighted residual variance a named effect must remove. On 60 s
  /// (180 000 rows) ΔBIC > 10 is reached by misfits of up to 0.019 % that the one-step
  /// formulation leaves on nominal recordings; the smallest hidden effect named in
  /// doc/workbench.md's tables removed 0.04 % (Stribeck friction, triangle-constant-high, 60 s).
  double min_explained_fraction = 3e-4;
  double parallel = 0.98;  ///< canonical correlation above which two effects look alike
  /// efficiency_asymmetry cannot be shown (said, not refitted, never named) when the load
  /// back-drives the screw at fewer than this share of the speed samples: under a constant load
  /// opposing the motion the back-drive efficiency acts only inside the power flow's switch at
  /// the reversals (on 120 s warm-ups it was named Stribeck friction 3 times of 4).
  double min_back_driven_share = 0.01;
  /// stribeck_friction cannot be shown (said, not refitted, never named) when the speed crosses
  /// the widest Stribeck band tried (|omega| < 20 rad/s) in a median of fewer than this many
  /// samples per pass: two parameters of a curve (tau_s, omega_s) need several samples inside it.
  /// A triangle profile's reversals at 3 kHz take 2; a 0.5 Hz sine's about 400.
  double min_slow_pass_samples = 4;
  /// coulomb_friction cannot be shown (said, not refitted, never named) when the load never
  /// back-drives the screw (min_back_driven_share) and reverses in a median of fewer than this
  /// many samples: a constant opposing load makes dry friction a change of the efficiency except
  /// while it reverses. As for the Stribeck band: a shape needs a few samples to be resolved.
  /// A triangle's reversals at 3 kHz take 0 (900 lbf) and 8 (1800 lbf); a 0.5 Hz sine's 97
  /// (3 kHz) and 32 (1 kHz).
  double min_load_reversal_samples = 4;
  /// An effect periodic in the rotor angle (cogging, spall: EffectTraits::
  /// periods_per_rev_parameter) cannot be shown (said, not refitted, never named) when fewer than
  /// min_resolved_angle_share of the moving speed samples (|omega| > 1 rad/s) have at least
  /// min_samples_per_angle_period samples in one of its periods at its default periods per
  /// revolution: above that frequency its torque is aliased. At 3 kHz a 0.5 Hz sine of 97 rad/s
  /// peak resolves cogging's 36 periods per revolution at 100 % of the moving samples, at 1 kHz at
  /// 30 %.
  double min_samples_per_angle_period = 4;
  double min_resolved_angle_share = 0.1;
  /// A named effect carries a caution when the signature of a candidate this recording cannot
  /// show correlates with its own above this (canonical correlation of the screened
  /// signatures): under a constant load, efficiency asymmetry against Coulomb friction 0.47-0.53
  /// on 10 s.
  double resembles = 0.3;
  /// Below this speed sample rate a named effect (other than backlash, which the kinematic
  /// parity tests) carries a caution: at 1 kHz one of eight nominal spring-load recordings had
  /// efficiency asymmetry named (doc/workbench.md, other sample rates); at 2 kHz and above none.
  double reliable_rate_hz = 2000.0;
  /// The cross-validation over time spans (held_out_prediction.h) a named effect must pass: its
  /// refit on every span but one predicts that span better, in the median over the spans (gain
  /// above min_held_out_gain): the speed over held_out.horizon_s for a mechanical effect (one
  /// step ahead, gain above min_one_step_held_out_gain, for one periodic in the rotor angle,
  /// EffectTraits::depends_on_rotor_angle), the temperatures for a thermal one. At most
  /// held_out_tests candidates are tested (each test is 2 x held_out.folds refits); 0 turns the
  /// test off.
  HeldOutOptions held_out;
  double min_held_out_gain = 0.0;
  /// The same for an effect predicted one step ahead (periodic in the rotor angle). There the
  /// squared error is mostly the sensors' noise, and a refit that takes up a small structural
  /// misfit gains a little on most spans: a cogging torque that was not in the foreign stand's
  /// truth (30 % off our parameters, constant load) +0.1 % in the median; a true one on our
  /// stand 5.5-10 % on the spans without the start from rest, a spall 34-90 %. That is at
  /// one_step_gain_rate_hz; faster, the threshold falls as (one_step_gain_rate_hz / rate)^2, the
  /// speed rate's: a torque's share of the one-step error goes as h^2 (its speed change h tau / J
  /// against the same speed noise per sample), so the same torque passes at any rate (a true
  /// cogging torque at 10 kHz gained 0.9 % in the median). Slower, it stays.
  double min_one_step_held_out_gain = 0.01;
  /// A mechanical effect of the actuator acts alike wherever the rod is: its refit's cost drop on
  /// the speed and position rows of the half of the stroke where it gains least must be at least
  /// this share of its drop on both halves (split at the rows' median rod position), or it is not
  /// named. Dry friction on one band of the foreign stand's stroke (outside the catalog) was
  /// named churning drag on constant loads; a hidden effect of the catalog splits about evenly.
  double min_stroke_half_share = 0.15;
  double one_step_gain_rate_hz = 3000.0;
  int held_out_tests = 2;
  /// The residuals' formulation and the solver. The refits keep every row and identification's
  /// input-noise term (unless !compensated_refits); outliers are not left out, so the fits with
  /// and without a candidate are over the same rows.
  IdentificationOptions identification;
  /// The refits keep identification's input-noise term (bias-compensated least squares), and
  /// dBIC compares their objectives (default true; `explain --plain-refits` turns it off).
  /// Plain least-squares refits are biased by the inputs' noise by an amount that depends on
  /// the signal levels, so over a recording holding two load levels no single (K_t, J, eta, b)
  /// fits both, and a candidate's extra parameters take up the difference: on 240 s spring-load
  /// warm-ups plain refits named efficiency asymmetry on nominal data (dBIC +533 to +570),
  /// compensated ones nothing (doc/decisions.md §54, doc/workbench.md).
  bool compensated_refits = true;
};

struct CandidateEffect {
  std::string effect;
  double score = 0;    ///< T_e of the screen
  double p_value = 1;  ///< of the screen
  int dof = 0;
  bool refitted = false;
  double explained_fraction = 0;  ///< from the refit (0 when not refitted)
  double delta_bic = 0;           ///< from the refit
  /// Of the refit's cost drop, the share at the rows around steps whose inputs jump within a
  /// sample (unresolved_input_times), and dBIC on the other rows.
  double unresolved_share = 0, delta_bic_resolved = 0;
  /// The held-out prediction's gain per fold (ExplainOptions::held_out; empty when not tested).
  std::vector<double> held_out_gains;
  /// The shape parameters explain chose from a grid of several and the fit holds (the cogging's
  /// period count), by name: what `identify --add` needs fixed to fit the effect named.
  std::map<std::string, double> chosen_shape;
  std::string evidence;
};

/// What explain concluded, before the words.
enum class VerdictKind {
  effect_missing,      ///< a catalog effect is named (Explanation::missing_effect)
  sensor_fault,        ///< one sensor carries the residual alone (sensor_fault_channel)
  model_off,           ///< the model's own parameters do not fit: identify it on the data first
  misfit_unexplained,  ///< the base model misfits and each candidate that absorbs it was refused
  nothing_missing,     ///< no candidate explains a significant part of the residual
};
/// "effect_missing", "sensor_fault", ... (the JSON's `kind`).
std::string_view to_string(VerdictKind kind);

/// A candidate whose refit gained but that was not named, and why (its signature where it acts,
/// or its gain on held-out spans).
struct RefusedCandidate {
  std::string effect;
  std::string reason;
};

struct Explanation {
  std::vector<CandidateEffect> candidates;  ///< best first (refitted by dBIC, then by score)
  VerdictKind kind = VerdictKind::nothing_missing;
  std::optional<std::string> missing_effect;
  std::optional<std::string> sensor_fault_channel;
  std::vector<RefusedCandidate> refused;  ///< in naming order
  /// Confirmed candidates this recording cannot tell from the named effect: refitted together
  /// with it, neither gains dBIC above min_delta_bic over the other alone.
  std::vector<std::string> look_alikes;
  std::string verdict;  ///< kind, effect and reasons in words
  /// What the recording's data call for, whatever the verdict ("none" included): a slow rate,
  /// inputs that jump within a sample, a speed derived from the rod, the effects it cannot show.
  std::vector<std::string> cautions;
  double effective_fraction = 1;  ///< f
  /// Where the model misfits, as torque shapes of the operating point (misfit_shapes.h), best
  /// first: what to add when no catalog effect explains the residual.
  std::vector<MisfitShape> misfit_shapes;
  Comparison comparison;  ///< of the model as given
};

/// Whether explain may name e as missing from m: m lacks it, and it is a physical effect of the
/// actuator (not the load's model, not a structural choice of the base model).
bool may_name_as_missing(const EmaModel& m, const Effect& e);
/// InputError naming `name` when it is not in the catalog or may_name_as_missing refuses it (an
/// entry of ExplainOptions::candidates).
void check_candidate(const EmaModel& m, const std::string& name);

/// InputError when options.candidates holds an effect that is not in the catalog or that
/// may_name_as_missing refuses.
Explanation explain_residual(const EmaModel& model, const std::vector<Recording>& recordings,
                             const ExplainOptions& options = {});

}  // namespace emadiag
