// The effect efficiency_asymmetry (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// The back-driven efficiency becomes a parameter of its own (the base uses one efficiency both
// ways).
class EfficiencyAsymmetry : public EffectImpl<EfficiencyAsymmetry> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"backdrive_efficiency", "-", 0.8, 0.2, 0.99,
                    "screw efficiency while the load back-drives the motor"}
          .absent_at_value_of("efficiency")};
  static constexpr std::string_view kName = "efficiency_asymmetry";
  static constexpr std::string_view kSummary =
      "the screw's efficiency differs between driving and being back-driven";
  static constexpr std::string_view kExcitation =
      "both power-flow directions: an aiding load (spring returning, load sign changes)";
  static constexpr EffectTraits kTraits{.needs_back_driven_power = true,
                                        .acts_on_the_screw_efficiency = true,
                                        .misfit_shape = "back_driven_load"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.efficiency_backdrive = p[0];
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(efficiency_asymmetry, EfficiencyAsymmetry)

}  // namespace emadiag
