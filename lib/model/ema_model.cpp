#include "lib/model/ema_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>

#include "lib/error.h"

namespace emadiag {
namespace {

// Defaults for a MaxForce-class ballscrew EMA under 900-1800 lbf test loads; doc/model.md gives
// the reasoning for each. Bounds cover real actuators (doc/model.md), not only this one.
constexpr std::array kBase{
    ParameterSpec{"screw_lead_m", "m/rev", 0.00508, 0.001, 0.025,
                  "rod travel per screw revolution"},
    ParameterSpec{"torque_constant_Nm_A", "N m/A", 0.5, 0.02, 10.0,
                  "motor torque per ampere of torque-producing current"}
        .refitted_with_candidates(),
    ParameterSpec{"inertia_kg_m2", "kg m^2", 2e-4, 1e-6, 1e-1,
                  "rotor, screw and nut inertia reflected to the motor shaft"}
        .refitted_with_candidates(),
    ParameterSpec{"efficiency", "-", 0.9, 0.2, 0.99, "ballscrew efficiency (both directions)"}
        .refitted_with_candidates(),
    ParameterSpec{"viscous_friction_Nm_s_rad", "N m s/rad", 1e-3, 0.0, 1.0,
                  "viscous friction on the shaft (bearings, seals, lubricant)"}
        .refitted_with_candidates(),
    ParameterSpec{"winding_resistance_ohm", "ohm", 0.3, 0.005, 50.0,
                  "winding resistance seen by the torque-producing current (i^2 R heats it)"}
        .as_thermal()
        .refitted_with_candidates(),
    ParameterSpec{"winding_heat_capacity_J_K", "J/K", 600.0, 1.0, 1e5,
                  "winding and stator heat capacity"}
        .as_thermal(),
    ParameterSpec{"winding_thermal_resistance_K_W", "K/W", 0.3, 0.01, 100.0,
                  "thermal resistance winding -> ambient"}
        .as_thermal()
        .refitted_with_candidates(),
    ParameterSpec{"nut_heat_capacity_J_K", "J/K", 400.0, 1.0, 1e5,
                  "nut (and local screw) heat capacity"}
        .as_thermal(),
    ParameterSpec{"nut_thermal_resistance_K_W", "K/W", 0.25, 0.01, 100.0,
                  "thermal resistance nut -> ambient"}
        .as_thermal()
        .refitted_with_candidates(),
    ParameterSpec{"ambient_temperature_K", "K", (70.0 - 32.0) * 5.0 / 9.0 + 273.15, 200.0, 400.0,
                  "ambient temperature of the test cell (70 degF)"}
        .as_thermal(),
};

}  // namespace

std::span<const ParameterSpec> base_parameter_specs() {
  return kBase;
}

std::vector<std::string> parameters_refitted_with(ParameterDomain d) {
  std::vector<std::string> out;
  for (const ParameterSpec& s : kBase)
    if (s.refitted_with_effects && s.domain == d) out.emplace_back(s.name);
  return out;
}

const Parameter* EmaModel::kinematic_play() const {
  return parameter_with_role(ParameterRole::kinematic_play);
}

const Parameter* EmaModel::parameter_with_role(ParameterRole role) const {
  for (const Parameter& p : parameters_.all())
    if (p.spec.role == role) return &p;
  return nullptr;
}

EmaModel::EmaModel() {
  rebuild_parameters(nullptr);
}

EmaModel::EmaModel(const std::vector<std::string>& effects) : EmaModel() {
  for (const std::string& e : effects) add_effect(e);
}

void EmaModel::add_effect(const std::string& name) {
  const Effect& effect = find_effect(name);
  if (has_effect(name))
    throw InputError(fmt::format("effect '{}' is already in the model (effects: {})", name,
                                 fmt::join(effect_names(), ", ")));
  effects_.push_back(&effect);
  std::sort(effects_.begin(), effects_.end(), [](const Effect* a, const Effect* b) {
    return catalog_position(*a) < catalog_position(*b);
  });
  const ParameterSet previous = parameters_;
  rebuild_parameters(&previous);
}

bool EmaModel::has_effect(std::string_view name) const {
  return std::any_of(effects_.begin(), effects_.end(),
                     [&](const Effect* e) { return e->name() == name; });
}

std::vector<std::string> EmaModel::effect_names() const {
  std::vector<std::string> names;
  for (const Effect* e : effects_) names.emplace_back(e->name());
  return names;
}

// The base first, then each effect's parameters in catalog order; values already set survive.
void EmaModel::rebuild_parameters(const ParameterSet* previous) {
  parameters_ = ParameterSet();
  offsets_.clear();
  counts_.clear();
  models_the_load_ = false;
  for (const ParameterSpec& s : kBase) parameters_.add(s);
  for (const Effect* e : effects_) {
    models_the_load_ = models_the_load_ || e->traits().models_the_load;
    offsets_.push_back(parameters_.size());
    counts_.push_back(e->parameters().size());
    for (const ParameterSpec& s : e->parameters()) parameters_.add(s);
  }
  if (!previous) return;
  for (const Parameter& p : previous->all())
    if (parameters_.has(p.name)) parameters_.set(p.name, p.value, p.min, p.max);
}

double EmaModel::load_force(double theta, double omega, double measured) const {
  if (!models_the_load_) return measured;
  const std::vector<double> p = parameters_.values();
  const double ta = p[kAmbientTemperature];
  return measured +
         terms<double>(p, EmaState<double>{theta, omega, ta, ta}, EmaInputs<double>{0.0, measured})
             .unmeasured_load_force;
}

EmaRates<double> EmaModel::rates(const EmaState<double>& x, const EmaInputs<double>& u) const {
  const std::vector<double> p = parameters_.values();
  return rates<double>(std::span<const double>(p), x, u);
}

}  // namespace emadiag
