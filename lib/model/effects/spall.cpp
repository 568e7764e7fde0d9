// The effect spall (doc/model.md has its equations and values).
#include <array>
#include <cmath>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// A spall on the screw: each time a ball rolls over the flaw it drags, a narrow friction pulse
// periodic in the shaft angle: tau = A ((1 + cos(N theta)) / 2)^16 tanh(omega / omega_eps).
class Spall : public EffectImpl<Spall> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"spall_torque_Nm", "N m", 0.15, 0.0, 5.0,
                    "peak drag torque while a ball crosses the spall", 0.0},
      ParameterSpec{"spall_events_per_rev", "1/rev", 3.0, 0.1, 50.0,
                    "ball crossings of the spall per screw revolution"}
          .as_shape()};
  static constexpr std::string_view kName = "spall";
  static constexpr std::string_view kSummary =
      "spall: friction pulses (and vibration impulses) each time a ball crosses the flaw";
  static constexpr std::string_view kExcitation = "motion across the spalled region";
  static constexpr EffectTraits kTraits{.depends_on_rotor_angle = true,
                                        .acts_where_fast = true,
                                        .periods_per_rev_parameter = "spall_events_per_rev",
                                        .impacts_the_structure = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::cos;
    T bump = 0.5 * (1.0 + cos(p[1] * x.theta));
    bump = bump * bump;  // ^2
    bump = bump * bump;  // ^4
    bump = bump * bump;  // ^8
    bump = bump * bump;  // ^16
    t.friction_torque += p[0] * bump * smooth_sign(x.omega);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(spall, Spall)

}  // namespace emadiag
