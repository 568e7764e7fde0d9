// The effect coulomb_friction (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// tau = T_c tanh(omega / omega_eps)
class CoulombFriction : public EffectImpl<CoulombFriction> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"coulomb_friction_Nm", "N m", 0.05, 0.0, 5.0,
                    "Coulomb (dry) friction torque on the motor shaft, independent of speed", 0.0}};
  static constexpr std::string_view kName = "coulomb_friction";
  static constexpr std::string_view kSummary =
      "dry friction: a constant torque opposing motion that flips sign with the speed";
  // Under a constant opposing load (F ~ F0 sign(v)) the dry torque is a constant times the load
  // torque wherever the speed is not near zero, i.e. a change of efficiency; only the reversals
  // tell them apart, and only where the samples resolve them (not a triangle's, where speed and
  // load flip within a sample).
  static constexpr std::string_view kExcitation =
      "speed reversals the samples resolve (slow ones: a sine profile), or a load that does not "
      "follow the speed's sign (a spring load)";
  static constexpr EffectTraits kTraits{.mimics_efficiency_under_opposing_load = true,
                                        .misfit_shape = "dry_friction"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    t.friction_torque += p[0] * smooth_sign(x.omega);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(coulomb_friction, CoulombFriction)

}  // namespace emadiag
