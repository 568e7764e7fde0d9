#pragma once
// Where a friction effect acts, does the residual look like friction? The physical signature
// test explain applies before it names an effect that acts at low speed (Stribeck friction).
//
// A torque missing from the model at speed omega leaves, in each one-step speed row, a weighted
// residual r = (model - measured) / sigma of the sign of that torque. Friction opposes the motion
// whatever drives it: its excess e = r sign(omega) is positive in all four quadrants of
// (sign omega, sign of the power tau_s omega): speed either way, motor driving the load (P > 0)
// or load back-driving the motor (P < 0). A misfit of the power flow's switch (its sharpness,
// where it sits) instead changes sign with P. So within |omega| < band the test takes the mean
// excess per quadrant and its z = mean / (s / sqrt(f n)), f the effective sample fraction of the
// residual's autocorrelation, and says the signature holds when no quadrant the recording
// visits is significantly negative and the whole band is significantly positive.
#include <array>

#include "estimation/model_fit.h"

namespace emadiag {

struct FrictionQuadrant {
  int speed_sign = 0;  ///< +1 or -1
  int power_sign = 0;  ///< +1 motor driving the load, -1 load back-driving
  std::size_t rows = 0;
  double mean_excess = 0;  ///< mean of r sign(omega) [weighted residual units]
  double z = 0;            ///< mean over its standard error (0 with fewer than 2 rows)
};

struct FrictionSignature {
  double band_rad_s = 0;
  std::array<FrictionQuadrant, 4> quadrants;  ///< (+,+), (+,-), (-,+), (-,-)
  double z_all = 0;                           ///< the whole band's
  /// Friction-like at low speed as a whole (z_all above z_accept) and in every quadrant that
  /// holds at least min_share of the band's rows (none of those below -z_reject). A quadrant the
  /// recording barely visits says little of friction: under a constant load opposing the motion
  /// the back-driven quadrants are the load's reversal alone (0.7 % of the band on a 240 s
  /// warm-up, z = -10 and -8.5 with Stribeck friction hidden, where the base model's reversal
  /// misfits whatever the friction).
  bool holds(double z_accept = 3.0, double z_reject = 3.0, double min_share = 0.1) const;
  /// Of the quadrants holding at least min_share of the rows, the one with the most negative z
  /// (the first quadrant when none does).
  const FrictionQuadrant& most_contrary(double min_share = 0.1) const;
};

/// The signature over the velocity rows of `fit` with |omega| < band_rad_s.
FrictionSignature low_speed_friction_signature(const ModelFit& fit, double band_rad_s,
                                               double effective_fraction);

}  // namespace emadiag
