// The effect winding_resistance_temperature (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// R = R_0 (1 + alpha (T_w - T_amb)): copper's resistance grows with its temperature.
class WindingResistanceTemperature : public EffectImpl<WindingResistanceTemperature> {
 public:
  static constexpr std::array kParams{ParameterSpec{
      "winding_temperature_coefficient_1_K", "1/K", 0.00393, 0.0, 0.01,
      "relative change of winding resistance per kelvin above ambient (copper: 0.00393)", 0.0}
                                          .as_thermal()};
  static constexpr std::string_view kName = "winding_resistance_temperature";
  static constexpr std::string_view kSummary =
      "the winding resistance rises with winding temperature, so heating accelerates";
  // At a steady mean current the coefficient is the base model with another resistance and
  // thermal resistance (doc/workbench.md): the swing alone does not show it.
  static constexpr std::string_view kExcitation =
      "a winding warm-up of several kelvin during which the current's level changes (a cold "
      "start with a load step)";
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    t.winding_resistance *= 1.0 + p[0] * (x.winding_temperature - x.ambient_temperature);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(winding_resistance_temperature, WindingResistanceTemperature)

}  // namespace emadiag
