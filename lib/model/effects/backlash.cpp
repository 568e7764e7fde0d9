// The effect backlash (doc/model.md has its equations and values).
#include <array>
#include <type_traits>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// A dead zone between nut and rod: the rod (LVDT) lags the nut by up to half the gap either way,
// on the flank that its own friction (it crosses the gap where the motion reverses) or the load's
// force (where the force changes sign: mid-stroke under a spring) holds it against
// (estimation/kinematic_parity.h has both).
class Backlash : public EffectImpl<Backlash> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"backlash_m", "m", 2e-5, 0.0, 1e-3, "total axial play between nut and rod", 0.0}
          .as_kinematic_play(),
      ParameterSpec{"backlash_flank", "-", 0.0, 0.0, 1.0,
                    "what holds the rod against a flank: 0 the motion (the rod crosses the gap "
                    "where it reverses), 1 the load's force (where the force changes sign)",
                    0.0}
          .as_kinematic_flank()};
  static constexpr std::string_view kName = "backlash";
  static constexpr std::string_view kSummary =
      "axial play between nut and rod: the rod stops while the nut crosses the gap";
  static constexpr std::string_view kExcitation = "position reversals";
  static constexpr EffectTraits kTraits{.needs_a_motor_side_angle = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    if constexpr (std::is_same_v<T, double>)
      t.backlash_gap = p[0];
    else
      t.backlash_gap = p[0].value();
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(backlash, Backlash)

}  // namespace emadiag
