#pragma once
// Where the model fails, in physical words: the score test of explain (explain.h, step 1) run on
// a small dictionary of torque shapes that are functions of the operating point, not catalog
// effects. It tells a user what to add when no catalog effect explains the residual ("a torque
// opposing the motion that grows as omega |omega|", "dry friction on the stroke between 4 and
// 12 mm").
//
// A torque g missing on the shaft changes the one-step speed prediction by -(h / J) g, so its
// sensitivity column is g(row) on the speed rows (a constant scale, which the test does not
// see) and 0 elsewhere. With Q_b an orthonormal basis of the model's own sensitivities (its
// parameters and the nuisance initial temperatures), the statistic is
//   T_g = f |Q_g^T r_perp|^2,  r_perp = r - Q_b Q_b^T r,  Q_g = normalized (g - Q_b Q_b^T g)
// (chi-square with 1 dof when g is absent), and the torque's amplitude is
// a = (J sigma_w / h) (g_perp^T r_perp) / |g_perp|^2 [N m per unit of g], sigma_w the speed
// rows' weight. Stroke bands are five equal bands of the measured rod position.
#include <string>
#include <vector>

#include "estimation/model_fit.h"

namespace emadiag {

struct MisfitShape {
  std::string shape;  ///< a short key: "dry_friction", "speed_squared", "stroke_band_2", ...
  std::string words;  ///< what it is, physically, with its band where it has one
  double score = 0;   ///< T_g
  double p_value = 1;
  /// The torque's amplitude on the shaft [N m] at the shape's unit, positive against positive
  /// rotation (so opposing the motion for friction-like shapes).
  double amplitude_Nm = 0;
  /// The catalog effect whose term has this shape, or empty.
  std::string catalog_effect;
  /// The shape opposes the motion (g has the sign of omega): a positive amplitude is friction
  /// the model lacks, a negative one friction the model has too much of.
  bool friction_like = false;
};

struct MisfitShapeOptions {
  double speed_band_rad_s = 5;  ///< of the low-speed friction shape exp(-|omega| / band)
};

/// Every shape of the dictionary, best (highest T_g) first. `fit` must hold the Jacobian of the
/// model's own columns (and its nuisance columns); inertia_kg_m2 and the speed rows' time step
/// turn the projection into a torque.
std::vector<MisfitShape> screen_misfit_shapes(const ModelFit& fit, double effective_fraction,
                                              double inertia_kg_m2, double step_s,
                                              const MisfitShapeOptions& options = {});

}  // namespace emadiag
