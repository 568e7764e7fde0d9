// The effect thermal_coupling (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// A heat path between winding and nut (through shaft, bearings and housing).
class ThermalCoupling : public EffectImpl<ThermalCoupling> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"winding_nut_thermal_resistance_K_W", "K/W", 4.0, 0.05, 1e4,
                    "thermal resistance of the heat path from winding to nut", 1e4}
          .as_thermal()};
  static constexpr std::string_view kName = "thermal_coupling";
  static constexpr std::string_view kSummary =
      "winding and nut exchange heat, so each temperature follows the other's losses";
  static constexpr std::string_view kExcitation =
      "winding and nut temperatures that differ and change at different rates";
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.winding_nut_conductance += 1.0 / p[0];
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(thermal_coupling, ThermalCoupling)

}  // namespace emadiag
