// The effect backlash (doc/model.md has its equations and values).
#include <array>
#include <type_traits>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// A dead zone between nut and rod: the rod (LVDT) lags the nut by up to half the gap either way.
class Backlash : public EffectImpl<Backlash> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"backlash_m", "m", 2e-5, 0.0, 1e-3, "total axial play between nut and rod", 0.0}
          .as_kinematic_play()};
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
