// The effect ball_jam (doc/model.md has its equations and values).
#include <array>

#include "lib/model/effect.h"

namespace emadiag {
namespace {

// A jammed ball return: balls stop recirculating in one circuit and slide, so the screw behaves
// more like a less efficient (towards a jackscrew) one in both power-flow directions.
class BallJam : public EffectImpl<BallJam> {
 public:
  static constexpr std::array kParams{ParameterSpec{
      "jam_efficiency_factor", "-", 0.7, 0.1, 1.0,
      "factor on the screw efficiency (both directions) with one ball return jammed", 1.0}};
  static constexpr std::string_view kName = "ball_jam";
  static constexpr std::string_view kSummary =
      "ball return jam: lower screw efficiency, more current and nut heat";
  static constexpr std::string_view kExcitation = "load (the loss scales with the load power)";
  static constexpr EffectTraits kTraits{.acts_on_the_screw_efficiency = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.efficiency_drive *= p[0];
    t.efficiency_backdrive *= p[0];
  }
};

}  // namespace

EMADIAG_DEFINE_EFFECT(ball_jam, BallJam)

}  // namespace emadiag
