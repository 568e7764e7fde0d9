// The effect churning_drag (doc/model.md has its equations and values; doc/adding-an-effect.md
// shows how it was added).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// tau = c omega |omega|: the drag of the lubricant the balls and the nut churn, and of the seals
// and the bearings' windage, grows as the square of the speed where viscous friction grows as
// the speed. A model with viscous friction alone takes too little loss at the fast passes and
// too much at the slow ones, and puts the difference into the efficiency and the inertia.
class ChurningDrag : public EffectImpl<ChurningDrag> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"churning_drag_Nm_s2_rad2", "N m s^2/rad^2", 2e-5, 0.0, 1e-2,
                    "drag torque on the shaft per squared speed (lubricant churning, seals)", 0.0}};
  static constexpr std::string_view kName = "churning_drag";
  static constexpr std::string_view kSummary =
      "churning drag: a torque opposing the motion that grows as the square of the speed";
  static constexpr std::string_view kExcitation =
      "a range of speeds up to fast passes: the drag's share grows with the speed, where the "
      "viscous friction's stays";
  static constexpr EffectTraits kTraits{.misfit_shape = "speed_squared"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::abs;
    t.friction_torque += p[0] * x.omega * abs(x.omega);
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(churning_drag, ChurningDrag)

}  // namespace emadiag
