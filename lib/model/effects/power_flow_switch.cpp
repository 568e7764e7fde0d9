// The effect power_flow_switch (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// The width of the power flow's switch (ema_model.h: the blend w(tau_s omega / P_w) between the
// driving and the back-driven efficiency), as a parameter: a rig's screw changes over with its
// own sharpness (the balls' load reversing, the preload), and near every speed reversal under
// load the torque difference (1/eta - eta) tau_s across the switch dwarfs a friction effect.
class PowerFlowSwitch : public EffectImpl<PowerFlowSwitch> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"power_flow_width_W", "W", 1.0, 0.01, 100.0,
                    "power over which the screw's efficiency switches between driving and "
                    "back-driven"}
          .as_shape()
          .estimated_by_the_fit(),
      ParameterSpec{"power_flow_centre_W", "W", 0.0, -100.0, 100.0,
                    "power at which the switch is centred, from where the screw's loss changes "
                    "sign (a switch centred elsewhere has a loss of the other sign within it)",
                    0.0}};
  static constexpr std::string_view kName = "power_flow_switch";
  static constexpr std::string_view kSummary =
      "the power flow's switch between the driving and back-driven efficiency, its width fitted";
  static constexpr std::string_view kExcitation =
      "speed reversals or load sign changes under load, which the samples resolve";
  static constexpr EffectTraits kTraits{.shapes_the_base_model = true,
                                        .acts_at_the_power_flow_switch = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.power_flow_width = p[0];
    t.power_flow_centre = p[1];
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(power_flow_switch, PowerFlowSwitch)

}  // namespace emadiag
