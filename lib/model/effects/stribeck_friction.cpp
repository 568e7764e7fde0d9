// The effect stribeck_friction (doc/model.md has its equations and values).
#include <array>
#include <cmath>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// tau = T_s exp(-(omega / omega_s)^2) tanh(omega / omega_eps): friction in excess of Coulomb at
// low speed, falling off over the Stribeck speed.
class StribeckFriction : public EffectImpl<StribeckFriction> {
  // explain's screen tries a slow, a middling and a fast fall-off
  static constexpr std::array kSpeeds{1.0, 5.0, 20.0};

 public:
  static constexpr std::array kParams{
      ParameterSpec{"stribeck_friction_Nm", "N m", 0.05, 0.0, 5.0,
                    "breakaway friction in excess of the Coulomb level, at zero speed", 0.0},
      ParameterSpec{"stribeck_speed_rad_s", "rad/s", 5.0, 0.1, 100.0,
                    "speed over which the excess friction falls off"}
          .as_shape(kSpeeds)
          .estimated_by_the_fit()};
  static constexpr std::string_view kName = "stribeck_friction";
  static constexpr std::string_view kSummary =
      "Stribeck friction: extra friction at low speed that falls off as the speed grows";
  static constexpr std::string_view kExcitation =
      "speed reversals and a range of speeds (slow and fast passes)";
  static constexpr EffectTraits kTraits{.acts_at_low_speed_only = true,
                                        .misfit_shape = "low_speed_friction"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::exp;
    const T r = x.omega / p[1];
    t.friction_torque += p[0] * exp(-(r * r)) * smooth_sign(x.omega);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(stribeck_friction, StribeckFriction)

}  // namespace emadiag
