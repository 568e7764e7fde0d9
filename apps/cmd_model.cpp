// emadiag model base | model effects | model check FILE
#include <fmt/format.h>

#include "apps/commands.h"
#include "lib/model/effects_catalog.h"
#include "lib/model/model_toml.h"

namespace emadiag::cli {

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
          for (const ParameterSpec& p : e->parameters())
            fmt::print("  {} [{}] default {} in [{}, {}]: {}\n", p.name, p.unit, p.default_value,
                       p.min, p.max, p.description);
        }
      });
  auto* check =
      cmd->add_subcommand("check", "read a model file and print it back as emadiag reads it");
  static std::string path;
  check->add_option("MODEL", path, "TOML model file or 'base'")->required();
  check->callback([]() { fmt::print("{}", model_to_toml(load_model(path))); });
}

}  // namespace emadiag::cli
