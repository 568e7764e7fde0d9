// The effects catalog: the list of effects, in the order their terms are applied. Each effect is
// one file in lib/model/effects/ (its class and EMADIAG_DEFINE_EFFECT) and one line below
// (doc/adding-an-effect.md).
#include "lib/model/effects_catalog.h"

#include <fmt/format.h>

#include <array>

#include "lib/error.h"

// Order matters where effects modify the same term: efficiency_asymmetry sets the back-driven
// efficiency before ball_jam scales both.
#define EMADIAG_CATALOG(X)          \
  X(coulomb_friction)               \
  X(stribeck_friction)              \
  X(efficiency_asymmetry)           \
  X(backlash)                       \
  X(cogging_torque)                 \
  X(winding_resistance_temperature) \
  X(thermal_coupling)               \
  X(ball_jam)                       \
  X(spall)                          \
  X(churning_drag)                  \
  X(unmeasured_load)                \
  X(power_flow_switch)

namespace emadiag {

#define EMADIAG_DECLARE_EFFECT(name) const Effect& name##_effect();
EMADIAG_CATALOG(EMADIAG_DECLARE_EFFECT)
#undef EMADIAG_DECLARE_EFFECT

namespace {

#define EMADIAG_CATALOG_ENTRY(name) &name##_effect(),
#define EMADIAG_CATALOG_NAME(name) #name,

const auto& catalog() {
  static const std::array kCatalog{EMADIAG_CATALOG(EMADIAG_CATALOG_ENTRY)};
  static const bool named_as_listed = [] {
    constexpr std::array kListed{EMADIAG_CATALOG(EMADIAG_CATALOG_NAME)};
    for (std::size_t k = 0; k < kCatalog.size(); ++k)
      EMADIAG_CHECK(kCatalog[k]->name() == kListed[k], "an effect's kName is its catalog name");
    return true;
  }();
  (void)named_as_listed;
  return kCatalog;
}

}  // namespace

std::span<const Effect* const> effects_catalog() {
  return catalog();
}

std::string effect_names() {
  std::string out;
  for (const Effect* e : catalog()) out += (out.empty() ? "" : ", ") + std::string(e->name());
  return out;
}

const Effect& find_effect(std::string_view name) {
  for (const Effect* e : catalog())
    if (e->name() == name) return *e;
  throw InputError(fmt::format("unknown effect '{}'; the catalog has: {}", name, effect_names()));
}

const ParameterSpec* catalog_parameter_with_role(ParameterRole role) {
  for (const Effect* e : catalog())
    if (const ParameterSpec* s = parameter_with_role(*e, role)) return s;
  return nullptr;
}

std::size_t catalog_position(const Effect& effect) {
  for (std::size_t k = 0; k < catalog().size(); ++k)
    if (catalog()[k] == &effect) return k;
  EMADIAG_CHECK(false, "effect not in the catalog");
  return 0;
}

}  // namespace emadiag
