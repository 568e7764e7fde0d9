// emadiag model base | model effects | model residuals | model check FILE
#include <fmt/format.h>

#include "apps/commands.h"
#include "lib/model/effects_catalog.h"
#include "lib/model/model_toml.h"
#include "observers/ema_residuals.h"
#include "workbench/explain.h"

namespace emadiag::cli {
namespace {

// What explain's "cannot show" rules ask of a recording for this effect (workbench/explain.h's
// defaults), beyond velocity, current and load.
std::vector<std::string> resolution_needs(const Effect& e) {
  const ExplainOptions o;
  const EffectTraits t = e.traits();
  std::vector<std::string> out;
  if (t.depends_on_rotor_angle)
    out.push_back("a rod position channel (the rotor angle each step acts at)");
  if (!t.periods_per_rev_parameter.empty())
    out.push_back(fmt::format(
        "{:g} samples a period of its angle at {:.0f} % of the moving samples: a rate of at least "
        "{:g} x {} x |omega| / 2 pi",
        o.min_samples_per_angle_period, 100 * o.min_resolved_angle_share,
        o.min_samples_per_angle_period, t.periods_per_rev_parameter));
  if (t.acts_on_the_screw_efficiency)
    out.push_back("a load channel, where the model estimates the load (unmeasured_load)");
  if (t.needs_a_motor_side_angle)
    out.push_back(
        "a speed or angle channel measured at the motor beside the rod position (not derived "
        "from it)");
  if (t.acts_at_low_speed_only)
    out.push_back(fmt::format("a median of {:g} samples per pass through its low-speed band",
                              o.min_slow_pass_samples));
  if (t.needs_back_driven_power)
    out.push_back(fmt::format("the load back-driving the screw at {:g} % of the speed samples",
                              100 * o.min_back_driven_share));
  if (t.mimics_efficiency_under_opposing_load)
    out.push_back(fmt::format(
        "a load that back-drives the screw, or a median of {:g} samples per load reversal",
        o.min_load_reversal_samples));
  return out;
}

}  // namespace

void add_model(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("model", "print the base model, list the effects, check a model file");
  cmd->require_subcommand(1);
  cmd->add_subcommand("base", "print the starting model (the base, no effects) as TOML")
      ->callback([]() { fmt::print("{}", model_to_toml(EmaModel())); });
  cmd->add_subcommand("effects", "list the effects catalog with parameters and what reveals them")
      ->callback([]() {
        for (const Effect* e : effects_catalog()) {
          fmt::print("{}: {}\n  needs: {}\n", e->name(), e->summary(), e->excitation());
          if (e->traits().models_the_load)
            fmt::print(
                "  models the load, not the actuator: recordings may lack the load channel, and "
                "explain never names it\n");
          for (const std::string& r : resolution_needs(*e))
            fmt::print("  cannot show without {}\n", r);
          for (const ParameterSpec& p : e->parameters())
            fmt::print("  {} [{}] default {} in [{}, {}]: {}\n", p.name, p.unit, p.default_value,
                       p.min, p.max, p.description);
        }
      });
  cmd->add_subcommand("residuals",
                      "list the residual generators with the channels, rate and excitation each "
                      "needs")
      ->callback([]() {
        for (const auto& g : make_ema_residual_generators(EmaModel(), EmaResidualOptions())) {
          const ResidualNeeds n = g->needs();
          fmt::print("{}: {}\n  channels: {}\n  needs: {}\n", fmt::join(g->names(), ", "),
                     g->description(), fmt::join(g->required_channels(), ", "), n.excitation);
          if (n.min_rate_hz > 0)
            fmt::print("  cannot show below {:g} Hz: {}\n", n.min_rate_hz, n.rate_reason);
          if (n.needs_a_measured_speed)
            fmt::print("  cannot show with a speed derived from the rod position\n");
        }
      });
  auto* check =
      cmd->add_subcommand("check", "read a model file and print it back as emadiag reads it");
  static std::string path;
  check->add_option("MODEL", path, "TOML model file or 'base'")->required();
  check->callback([]() { fmt::print("{}", model_to_toml(load_model(path))); });
}

}  // namespace emadiag::cli
