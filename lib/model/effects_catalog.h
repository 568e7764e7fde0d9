#pragma once
// The effects catalog (doc/model.md): every effect a model may add to the base.
#include <span>
#include <string>
#include <string_view>

#include "lib/model/effect.h"

namespace emadiag {

/// All effects, in the order their terms are applied.
std::span<const Effect* const> effects_catalog();
/// The effect called `name`; InputError listing the catalog when there is none.
const Effect& find_effect(std::string_view name);
/// Catalog position (application order) of an effect.
std::size_t catalog_position(const Effect& effect);
std::string effect_names();
/// The first parameter of the catalog with `role` (the play's bounds where a model lacks it), or
/// nullptr.
const ParameterSpec* catalog_parameter_with_role(ParameterRole role);

}  // namespace emadiag
