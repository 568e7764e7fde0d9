// The effect unmeasured_load (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// A load on the rod that the recording's load channel does not hold (no load cell, or one with an
// offset): F = F_measured + F0 + k x, a constant and a spring in the rod position. Its parameters
// are estimated with the actuator's, the load then a known-structure disturbance. A load of
// constant magnitude that always opposes the motion (F0 sign(v)) is not in it: that is a torque
// of the same shape as dry friction, which no fit can tell apart without a load cell.
class UnmeasuredLoad : public EffectImpl<UnmeasuredLoad> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"unmeasured_load_N", "N", 0.0, -1e5, 1e5,
                    "constant load on the rod beyond the measured one, positive opposing extension",
                    0.0},
      ParameterSpec{"unmeasured_load_stiffness_N_per_m", "N/m", 0.0, -1e7, 1e7,
                    "load per metre of rod position beyond the measured one (a spring)", 0.0}};
  static constexpr std::string_view kName = "unmeasured_load";
  static constexpr std::string_view kSummary =
      "a load the recording does not measure: a constant plus a spring in the rod position";
  static constexpr std::string_view kExcitation =
      "motion over the stroke (the spring) and both directions of motion (the constant, apart "
      "from friction)";
  static constexpr EffectTraits kTraits{
      .depends_on_rotor_angle = true,
      .models_the_load = true,
      .fit_caution =
          "the load is estimated as F = F0 + k x ({0}: {1}). A load of constant magnitude that "
          "always opposes the motion is not in that structure: it has the shape of dry "
          "friction, and shows as friction."};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    t.unmeasured_load_force += p[0] + p[1] * x.rod_position;
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(unmeasured_load, UnmeasuredLoad)

}  // namespace emadiag
