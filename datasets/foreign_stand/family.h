#pragma once
// The foreign-stand family: named structural variations of the foreign stand (what real rigs do
// differently from emadiag's base model) and named hidden effects (the catalog's, by the
// catalog's names, and two the catalog lacks). A case of the family is a variation, an effect
// (or none), a profile, a load and a seed; `case_config` builds it.
#include <span>
#include <string>
#include <string_view>

#include "datasets/foreign_stand/foreign_stand.h"

namespace foreign_stand {

struct Variation {
  std::string_view name;
  std::string_view description;
  void (*apply)(Config&);
};
/// Every variation, "reference" first.
std::span<const Variation> variations();

struct Hidden {
  std::string_view name;  ///< the catalog effect's name, "none", or an outside effect's
  bool in_catalog;        ///< false for "none" and the outside effects
  std::string_view description;
  void (*apply)(Config&);
};
/// "none", the catalog effects the stand hides, then the two outside the catalog.
std::span<const Hidden> hidden_effects();

/// The variation or hidden effect named so; std::invalid_argument listing the names otherwise.
const Variation& find_variation(std::string_view name);
const Hidden& find_hidden(std::string_view name);

struct Case {
  std::string variation = "reference";
  std::string hidden = "none";
  Profile profile = Profile::kSine;
  Load load = Load::kSpring;
  double seconds = 20;
  std::uint64_t seed = 1;
};
Config case_config(const Case& c);
/// "variation/hidden/sine-spring/seed" and the metadata lines a recording of it carries.
std::string case_name(const Case& c);
std::vector<std::pair<std::string, std::string>> case_metadata(const Case& c);

}  // namespace foreign_stand
