#include "lib/model/parameter.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "lib/error.h"

namespace emadiag {

void ParameterSet::add(const ParameterSpec& spec) {
  EMADIAG_CHECK(!has(spec.name), "duplicate parameter " + std::string(spec.name));
  EMADIAG_CHECK(spec.min <= spec.default_value && spec.default_value <= spec.max,
                "default outside bounds for " + std::string(spec.name));
  parameters_.push_back(Parameter{
      std::string(spec.name), std::string(spec.unit), spec.default_value, spec.min, spec.max,
      std::string(spec.description), PhysicalRange::of(spec), spec.default_value, spec});
}

PhysicalRange PhysicalRange::of(const ParameterSpec& spec) {
  PhysicalRange r;
  if (spec.min >= 0.0) r.lower = 0.0, r.lower_open = spec.min > 0.0;
  if (spec.unit == "-" && spec.max <= 1.0) r.upper = 1.0;
  const double scale = std::pow(10.0, kPlausibleDecades);
  const double largest = scale * std::max(std::abs(spec.min), std::abs(spec.max));
  r.plausible_upper = largest;
  r.plausible_lower = spec.min > 0.0 ? spec.min / scale : -largest;
  return r;
}

std::string PhysicalRange::text() const {
  return fmt::format("{}{}, {}{}", lower_open || std::isinf(lower) ? "(" : "[", lower, upper,
                     std::isinf(upper) ? ")" : "]");
}

const Parameter* ParameterSet::find(std::string_view name) const {
  for (const Parameter& p : parameters_)
    if (p.name == name) return &p;
  return nullptr;
}

std::size_t ParameterSet::index(std::string_view name) const {
  for (std::size_t k = 0; k < parameters_.size(); ++k)
    if (parameters_[k].name == name) return k;
  throw InputError(fmt::format("unknown parameter '{}'; this model has: {}", name, names()));
}

void ParameterSet::set_value(std::string_view name, double value) {
  Parameter& p = parameters_[index(name)];
  if (!(value >= p.min && value <= p.max))
    throw InputError(fmt::format("parameter '{}' = {} is outside its bounds [{}, {}]", name, value,
                                 p.min, p.max));
  p.value = value;
}

void ParameterSet::set(std::string_view name, double value, double min, double max) {
  Parameter& p = parameters_[index(name)];
  const std::pair<const char*, double> given[] = {{"value", value}, {"min", min}, {"max", max}};
  for (const auto& [what, x] : given)
    if (!std::isfinite(x))
      throw InputError(fmt::format("parameter '{}': {} {} is not a finite number", name, what, x));
  if (!(min <= max))
    throw InputError(fmt::format("parameter '{}': min {} is greater than max {}", name, min, max));
  for (const auto& [what, bound] : {std::pair{"min", min}, std::pair{"max", max}})
    if (!p.physical.contains(bound))
      throw InputError(fmt::format("parameter '{}': {} {} is outside its physical range {}", name,
                                   what, bound, p.physical.text()));
  for (const auto& [what, x] : given)
    if (!p.physical.is_plausible(x))
      throw InputError(fmt::format(
          "parameter '{}': {} {} [{}] is more than {:g} decades outside the catalog's range "
          "(plausible: {:g} to {:g}); is its unit right?",
          name, what, x, p.unit, PhysicalRange::kPlausibleDecades,
          std::max(p.physical.plausible_lower, p.physical.lower),
          std::min(p.physical.plausible_upper, p.physical.upper)));
  if (!(value >= min && value <= max))
    throw InputError(
        fmt::format("parameter '{}' = {} is outside its bounds [{}, {}]", name, value, min, max));
  p.value = value;
  p.min = min;
  p.max = max;
}

std::vector<double> ParameterSet::values() const {
  std::vector<double> v;
  v.reserve(parameters_.size());
  for (const Parameter& p : parameters_) v.push_back(p.value);
  return v;
}

std::string ParameterSet::names() const {
  std::string out;
  for (const Parameter& p : parameters_) out += (out.empty() ? "" : ", ") + p.name;
  return out;
}

}  // namespace emadiag
