#pragma once
// Kinematic parity of the rod: the LVDT position against the screw's travel integrated from the
// resolver speed, through an axial play (backlash) of total gap b between nut and rod
// (doc/residuals.md: kinematic parity -> backlash):
//
//   x_k = (1 + gamma) n_k + tau (l / 2 pi) omega_k + w_k - o_k(b) + e_k
//   n_k = (l / 2 pi) theta_k,  theta_k the trapezoidal integral of the measured omega,
//   o_k = clamp(o_{k-1} + n_k - n_{k-1}, -b / 2, b / 2),  o_0 = 0   (the play operator)
//
// when nothing but the nut moves the rod (PlayFlank::motion: it crosses the gap where the motion
// reverses), or, where the load's force holds the rod against one flank (PlayFlank::load_force),
//
//   o_k = (b / 2) s_k,  s_k = +1 once F_k > F_h, -1 once F_k < -F_h, else s_{k-1}
//
// (a relay on the measured load, F_h three times its noise, so the noise does not chatter it;
// F > 0 opposes extension and holds the rod behind the nut): the rod crosses the gap where the
// force changes sign, which under a spring load is mid-stroke, not at the reversals;
// with l the screw lead [m/rev], gamma a lead (or resolver scale) error, tau a timing offset
// between the channels [s], w_k a random walk (the integrated speed noise: per-sample variance
// (l / 2 pi h sigma_omega)^2, sigma_omega the speed's noise; diffuse start, so it holds the rod's
// unknown offset too) and e_k the LVDT's white noise (sigma_x). It is fitted in prediction-error
// form: a Kalman filter for w turns the model's misfit into innovations, white when the model is
// right; gamma and tau by least squares on the filtered sequences, per recording; b common, by a
// profile search (a geometric grid, then golden section).
//
// Why this and not identification's one-step rows: those restart every step from the measured
// rod position, so a play of 20 um spread over the ~40 samples of a reversal moves each row by
// well under the LVDT's noise; integrated over seconds, the same play is a square wave of +-b/2
// against 5 um of white noise.
//
// cost = 1/2 sum nu_k^2 / S_k over the innovations nu_k and their variances S_k (the first,
// diffuse, sample left out); sigma_x and sigma_omega from noise_sigma.
#include <optional>
#include <utility>
#include <vector>

#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag {

/// What holds the rod against a flank of the play (the equations above).
enum class PlayFlank : unsigned char {
  motion,  ///< nothing: the nut takes the rod along, so the rod crosses where the motion reverses
  load_force,  ///< the load's force: the rod crosses where the force changes sign
};

/// The catalog's backlash_flank value of a flank (0 motion, 1 load force) and back (>= 0.5: load).
double flank_value(PlayFlank f);
PlayFlank flank_of_value(double v);

struct KinematicParityOptions {
  double max_gap_m = 1e-3;  ///< upper end of the search (the backlash_m bound of the catalog)
  /// The flank model searched; empty: both, the better kept (load_force needs a load channel in
  /// the position's rate group in every recording).
  std::optional<PlayFlank> flank = PlayFlank::motion;
};

struct KinematicParity {
  double gap_m = 0;                     ///< the play used: the one given, or the best one found
  PlayFlank flank = PlayFlank::motion;  ///< the flank model of gap_m
  double gap_stderr_m = 0;  ///< from the profile cost's curvature on the effective sample (fitted)
  double cost_without = 0;  ///< with no play
  double cost_with = 0;     ///< with gap_m
  double lag1_without = 0, lag1_with = 0;  ///< lag-1 autocorrelation of the residual
  double sigma_m = 0;                      ///< the LVDT's noise, the weight
  std::size_t samples = 0;
  /// Per recording: the measured rod position and its one-step prediction through the filter
  /// with gap_m [m] (the first sample predicted by itself).
  std::vector<std::pair<std::vector<double>, std::vector<double>>> position;
  /// Effective sample fraction of the residual with gap_m: (1 - rho) / (1 + rho), rho >= 0.
  double effective_fraction() const;
};

/// The screw lead on which the rod's travel and the integrated speed agree: the parity above
/// without play, x_k = a n_k + tau (l / 2 pi) omega_k + w_k + e_k with a common to every
/// recording (tau per recording), so the lead is a l. Linear in l but for the filter's gains
/// (its walk scales with l), so the start's lead matters to a hundredth of the standard error. Why
/// here and not in identification's one-step rows: those see the lead only through the load's
/// torque l F / (2 pi eta), where it trades with the efficiency (on a foreign stand's 20 s they put
/// it 0.6 % off, enough to carry an angle-periodic effect's phase a radian off over the stroke);
/// integrated over seconds, the rod's travel fixes it to a few ppm.
struct KinematicLead {
  double lead_m = 0;
  double stderr_m = 0;  ///< from the innovations' scatter on their effective sample
};

/// InputError as kinematic_parity; precondition: screw_lead_m > 0.
KinematicLead kinematic_lead(const std::vector<Recording>& recordings, double screw_lead_m);

/// True when every recording has position and velocity in one rate group.
bool has_kinematic_parity(const std::vector<Recording>& recordings);

/// The parity with the given play, or (gap_m empty) with the play that minimizes the cost.
/// InputError when a recording lacks position or velocity, or is shorter than 20 samples;
/// precondition: screw_lead_m > 0.
KinematicParity kinematic_parity(const std::vector<Recording>& recordings, double screw_lead_m,
                                 std::optional<double> gap_m,
                                 const KinematicParityOptions& options = {});

/// The parity of `model` on the recordings: its lead, and either its own play and flank (none
/// without the backlash effect) or, with fit_gap, the play and flank that fit best up to
/// backlash_m's upper bound (the model's, or the catalog's when the model lacks the effect).
/// With fit_flank (and fit_gap) both flank models are searched, else the model's backlash_flank.
KinematicParity kinematic_parity_of(const EmaModel& model, const std::vector<Recording>& recordings,
                                    bool fit_gap, bool fit_flank = true);

}  // namespace emadiag
