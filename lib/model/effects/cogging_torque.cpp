// The effect cogging_torque (doc/model.md has its equations and values).
#include <array>
#include <cmath>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// tau = T_cog sin(N theta + phi): the magnets' preference for some rotor positions; conservative.
// N is the lcm of the motor's slots and poles and phi where the rotor's angle 0 (the rod at 0)
// sits among them; neither follows from the recording's other channels.
class CoggingTorque : public EffectImpl<CoggingTorque> {
  // explain's screen tries the period counts of common slot and pole pairings (the lcm of 9/6,
  // 12/8, 9/8, 12/10, 12/14, 18/16, ...) ...
  static constexpr std::array kPeriods{6.0,  12.0, 18.0, 24.0, 30.0,  36.0,
                                       48.0, 60.0, 72.0, 84.0, 108.0, 144.0};
  // ... and a sine and a cosine, so that one of them holds at least half the ripple's power
  // whatever its phase; the fit then estimates the phase
  static constexpr std::array kPhases{0.0, 1.5707963267948966};

 public:
  static constexpr std::array kParams{
      ParameterSpec{"cogging_torque_Nm", "N m", 0.02, 0.0, 1.0, "cogging torque amplitude", 0.0},
      ParameterSpec{"cogging_periods_per_rev", "1/rev", 36.0, 1.0, 200.0,
                    "cogging periods per motor revolution (lcm of slots and poles)"}
          .as_shape(kPeriods),
      ParameterSpec{"cogging_phase_rad", "rad", 0.0, -6.3, 6.3,
                    "the ripple's phase at rotor angle 0 (the rod at position 0)"}
          .as_shape(kPhases)
          .estimated_by_the_fit()};
  static constexpr std::string_view kName = "cogging_torque";
  static constexpr std::string_view kSummary =
      "cogging: a torque ripple periodic in the rotor angle";
  static constexpr std::string_view kExcitation = "slow motion over many revolutions";
  static constexpr EffectTraits kTraits{.depends_on_rotor_angle = true,
                                        .periods_per_rev_parameter = "cogging_periods_per_rev"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::sin;
    t.conservative_torque += p[0] * sin(p[1] * x.theta + p[2]);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(cogging_torque, CoggingTorque)

}  // namespace emadiag
