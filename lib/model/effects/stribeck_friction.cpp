// The effect stribeck_friction (doc/model.md has its equations and values).
#include <array>
#include <cmath>
#include <type_traits>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// tau = T_s exp(-|omega / omega_s|^delta) tanh(omega / omega_eps): friction in excess of Coulomb
// at low speed, falling off over the Stribeck speed. The exponent is the curve's shape
// (Armstrong-Helouvry's survey: 1 for Tustin's exponential fall, 2 for the Gaussian, between 0.5
// and 2 on measured machines); a rig's is its own, so explain's screen tries both.
class StribeckFriction : public EffectImpl<StribeckFriction> {
  template <class T>
  static double value(const T& x) {
    if constexpr (std::is_same_v<T, double>)
      return x;
    else
      return x.value();
  }

  // explain's screen tries a slow, a middling and a fast fall-off, each exponential and Gaussian
  static constexpr std::array kSpeeds{1.0, 5.0, 20.0};
  static constexpr std::array kExponents{2.0, 1.0};

 public:
  static constexpr std::array kParams{
      ParameterSpec{"stribeck_friction_Nm", "N m", 0.05, 0.0, 5.0,
                    "breakaway friction in excess of the Coulomb level, at zero speed", 0.0},
      ParameterSpec{"stribeck_speed_rad_s", "rad/s", 5.0, 0.1, 100.0,
                    "speed over which the excess friction falls off"}
          .as_shape(kSpeeds)
          .estimated_by_the_fit(),
      ParameterSpec{"stribeck_exponent", "-", 2.0, 0.5, 3.0,
                    "shape of the fall-off: exp(-|omega / omega_s|^exponent) (1 exponential, 2 "
                    "Gaussian)"}
          .as_shape(kExponents)};
  static constexpr std::string_view kName = "stribeck_friction";
  static constexpr std::string_view kSummary =
      "Stribeck friction: extra friction at low speed that falls off as the speed grows";
  static constexpr std::string_view kExcitation =
      "speed reversals and a range of speeds (slow and fast passes)";
  static constexpr EffectTraits kTraits{.acts_at_low_speed_only = true,
                                        .misfit_shape = "low_speed_friction"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::abs;
    using std::exp;
    using std::pow;
    const T r = x.omega / p[1];
    const double delta = value(p[2]);  // a shape the fit holds: no derivative is taken
    T fall;
    if (delta == 2.0)
      fall = r * r;
    else if (delta == 1.0)
      fall = abs(r);
    else
      fall = value(r) == 0.0 ? T(0.0 * r) : T(pow(abs(r), delta));
    t.friction_torque += p[0] * exp(-fall) * smooth_sign(x.omega);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(stribeck_friction, StribeckFriction)

}  // namespace emadiag
