// The effect cogging_torque (doc/model.md has its equations and values).
#include <array>
#include <cmath>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// tau = T_cog sin(N theta): the magnets' preference for some rotor positions; conservative.
class CoggingTorque : public EffectImpl<CoggingTorque> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"cogging_torque_Nm", "N m", 0.02, 0.0, 1.0, "cogging torque amplitude", 0.0},
      ParameterSpec{"cogging_periods_per_rev", "1/rev", 36.0, 1.0, 200.0,
                    "cogging periods per motor revolution (lcm of slots and poles)"}
          .as_shape()};
  static constexpr std::string_view kName = "cogging_torque";
  static constexpr std::string_view kSummary =
      "cogging: a torque ripple periodic in the rotor angle";
  static constexpr std::string_view kExcitation = "slow motion over many revolutions";
  static constexpr EffectTraits kTraits{.depends_on_rotor_angle = true,
                                        .periods_per_rev_parameter = "cogging_periods_per_rev"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::sin;
    t.conservative_torque += p[0] * sin(p[1] * x.theta);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(cogging_torque, CoggingTorque)

}  // namespace emadiag
