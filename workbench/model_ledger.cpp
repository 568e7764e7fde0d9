#include "workbench/model_ledger.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "lib/error.h"
#include "lib/io/atomic_file.h"

namespace emadiag {

std::string ledger_path(const std::string& model_path) {
  return model_path + ".ledger.json";
}

nlohmann::json append_model_version(const std::string& start_model, const std::string& out_model,
                                    const IdentificationResult& result,
                                    const Comparison& comparison) {
  nlohmann::json ledger = nlohmann::json::array();
  if (start_model != "base" && std::filesystem::exists(ledger_path(start_model))) {
    std::ifstream in(ledger_path(start_model));
    try {
      ledger = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("{}: not a model ledger ({}); move it away to start a new one",
                                   ledger_path(start_model), e.what()));
    }
  }
  nlohmann::json parameters = nlohmann::json::object();
  int free = 0;
  for (const ParameterEstimate& p : result.parameters) {
    parameters[p.name] = p.value;
    free += !p.fixed;
  }
  nlohmann::json fit = nlohmann::json::object(), white = nlohmann::json::object(),
                 horizon_fit = nlohmann::json::object();
  for (const ChannelComparison& c : comparison.channels) {
    fit[c.channel] = c.fit_percent;
    white[c.channel] = c.white;
    if (std::isfinite(c.horizon_fit_percent)) horizon_fit[c.channel] = c.horizon_fit_percent;
  }
  if (comparison.kinematic) {
    fit[comparison.kinematic->channel] = comparison.kinematic->fit_percent;
    white[comparison.kinematic->channel] = comparison.kinematic->white;
  }
  const double n = static_cast<double>(comparison.fit.r.size());
  ledger.push_back({{"version", ledger.size() + 1},
                    {"model", out_model},
                    {"started_from", start_model},
                    {"effects", result.model.effect_names()},
                    {"parameters", parameters},
                    {"fit_percent", fit},
                    {"white", white},
                    {"horizon_s", comparison.horizon_s},
                    {"horizon_fit_percent", horizon_fit},
                    {"cost", result.cost_every_row},
                    {"objective", result.objective_every_row},
                    {"bic", 2.0 * result.objective_every_row + free * std::log(std::max(2.0, n))}});
  write_file_atomically(ledger_path(out_model), ledger.dump(2) + "\n");
  return ledger;
}

}  // namespace emadiag
