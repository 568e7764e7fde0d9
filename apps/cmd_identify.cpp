// emadiag identify --data REC.csv [--data ...] --model M [--add EFFECT]... [--fix NAME=VALUE]...
//                  --out NEW.toml [--json OUT]
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "estimation/ema_identification.h"
#include "lib/error.h"
#include "lib/io/output_directory.h"
#include "lib/io/recording_csv.h"
#include "lib/model/model_toml.h"
#include "lib/parse_number.h"
#include "workbench/model_ledger.h"

namespace emadiag::cli {
namespace {

struct IdentifyOptions {
  std::vector<std::string> data, add, fix;
  std::string model = "base", out, json, hessian = "gauss-newton", derivatives = "exact";
  bool global = false, fit_undetermined = false, require_usable = false;
  int max_iterations = 200;
  double seconds = 0.0;
  bool compensate_input_noise = IdentificationOptions().compensate_input_noise;
  double leave_out_beyond = IdentificationOptions().outlier_sigma;
};

// The solver's options from the command line; --fix NAME=VALUE also sets the value in `model`.
IdentificationOptions identification_options(const IdentifyOptions& o, EmaModel& model) {
  IdentificationOptions options;
  for (const std::string& f : o.fix) {
    const auto eq = f.find('=');
    const std::string name = f.substr(0, eq);
    if (!model.parameters().has(name))
      throw UsageError(fmt::format("--fix {}: unknown parameter '{}'; this model has: {}", f, name,
                                   model.parameters().names()));
    if (eq != std::string::npos) {
      const std::optional<double> v = parse_whole_number(std::string_view(f).substr(eq + 1));
      if (!v) throw UsageError(fmt::format("--fix {}: '{}' is not a number", f, f.substr(eq + 1)));
      model.parameters().set_value(name, *v);
    }
    options.fixed.push_back(name);
  }
  if (o.hessian == "lbfgs" || o.hessian == "limited-memory")
    options.solver.hessian = HessianApproximation::kLimitedMemory;
  else if (o.hessian != "gauss-newton")
    throw UsageError(fmt::format("--hessian '{}': expected gauss-newton or lbfgs", o.hessian));
  if (o.derivatives == "fd")
    options.solver.derivatives = Derivatives::kFiniteDifference;
  else if (o.derivatives != "exact")
    throw UsageError(fmt::format("--derivatives '{}': expected exact or fd", o.derivatives));
  options.solver.global_start = o.global;
  options.solver.max_iterations = o.max_iterations;
  options.compensate_input_noise = o.compensate_input_noise;
  options.outlier_sigma = o.leave_out_beyond;
  options.hold_undetermined = !o.fit_undetermined;
  return options;
}

// Prints the solver's report, the estimates, notes and fits; returns them as --json's object.
nlohmann::json report_identification(const IdentificationResult& result) {
  const LeastSquaresSummary& s = result.summary;
  fmt::print("{}\n", s.report());
  fmt::print("  {:<38} {:>14} {:>12}  {}\n", "parameter", "value", "stderr", "unit");
  nlohmann::json params = nlohmann::json::object();
  for (const ParameterEstimate& e : result.parameters) {
    fmt::print("  {:<38} {:>14.7g} {:>12}  {}{}\n", e.name, e.value,
               e.fixed ? "fixed" : fmt::format("{:.3g}", e.standard_error), e.unit,
               e.flags.empty() ? "" : "   <- " + e.flags.front());
    for (std::size_t k = 1; k < e.flags.size(); ++k) fmt::print("  {:>72}<- {}\n", "", e.flags[k]);
    params[e.name] = {
        {"value", e.value},
        {"stderr", e.fixed ? nlohmann::json(nullptr) : nlohmann::json(e.standard_error)},
        {"unit", e.unit},
        {"fixed", e.fixed},
        {"flags", e.flags}};
  }
  for (const std::string& w : result.warnings) fmt::print("  note: {}\n", w);
  if (result.usable)
    fmt::print("  usable: yes\n");
  else
    fmt::print(
        "  usable: NO: {} {} not determined (the cautions say why); the other values stand\n",
        fmt::join(result.undetermined, ", "), result.undetermined.size() == 1 ? "is" : "are");
  for (const std::string& c : result.cautions) fmt::print("  caution: {}\n", c);
  nlohmann::json fit = nlohmann::json::object();
  // Two fits per channel are printed: these, of the fit's own predictions (one step ahead, and
  // the thermal model from fitted initial temperatures), and the ledger's, of compare (the
  // temperatures from the first samples on), which can differ by tens of points on a thermometer.
  if (!result.fit_percent.empty())
    fmt::print("  fit of the identification's predictions (compare's is in the ledger line):\n");
  for (const auto& [c, f] : result.fit_percent) {
    fmt::print("  fit {:<12} {:>6} %\n", c, fit_text(f, 2));
    fit[c] = f;
  }
  return {{"converged", s.converged()},
          {"status", std::string(to_string(s.status))},
          {"iterations", s.iterations},
          {"message", s.message},
          {"final_cost", s.final_cost},
          {"seconds", s.seconds},
          {"parameters", params},
          {"fit_percent", fit},
          {"warnings", result.warnings},
          {"usable", result.usable},
          {"undetermined", result.undetermined},
          {"cautions", result.cautions},
          {"held_undetermined", result.held_undetermined}};
}

// One line per model version of the ledger: its effects, BIC and fit per channel.
void print_ledger(const nlohmann::json& ledger) {
  for (const auto& v : ledger) {
    std::string fits;
    for (const auto& [ch, f] : v["fit_percent"].items()) {
      const auto over = v.contains("horizon_fit_percent") && v["horizon_fit_percent"].contains(ch)
                            ? fmt::format(" ({} % over {:g} s)",
                                          fit_text(v["horizon_fit_percent"][ch].get<double>()),
                                          v["horizon_s"].get<double>())
                            : std::string();
      fits += fmt::format(" {} {} %{}{}", ch, fit_text(f.is_number() ? f.get<double>() : NAN), over,
                          v["white"][ch].get<bool>() ? " (white)" : "");
    }
    fmt::print("  v{} [{}] BIC {:.1f}:{}\n", v["version"].get<int>(),
               fmt::join(v["effects"].get<std::vector<std::string>>(), " "), v["bic"].get<double>(),
               fits);
  }
}

void run_identify(const IdentifyOptions& o) {
  // before any work, and before the ledger records a model that could not be saved
  check_output_file("--out", o.out);
  if (!o.json.empty()) check_output_file("--json", o.json);
  EmaModel model = load_model(o.model);
  for (const std::string& e : o.add) {
    try {
      model.add_effect(e);
    } catch (const InputError& err) {
      throw UsageError(fmt::format("--add {}: {}", e, err.what()));
    }
  }
  const IdentificationOptions options = identification_options(o, model);
  const std::vector<Recording> recordings =
      read_recordings(o.data, {"identification", 1.0, o.seconds});
  const IdentificationResult result = identify_parameters(model, recordings, options);
  const nlohmann::json summary = report_identification(result);
  if (!o.json.empty()) write_json(o.json, summary);
  if (!result.summary.converged())
    throw InputError(
        fmt::format("identification did not converge ({}); the best point so far is above{}",
                    result.summary.message, o.json.empty() ? "" : " and in " + o.json));
  if (o.require_usable && !result.usable)
    throw InputError(fmt::format(
        "--require-usable: the fit is not usable ({} not determined: {}); no model written{}",
        fmt::join(result.undetermined, ", "), result.cautions.front(),
        o.json.empty() ? "" : "; the estimates are in " + o.json));
  // the ledger first: a failure there leaves no model without its history
  const Comparison after = compare_model(result.model, recordings);
  const nlohmann::json ledger = append_model_version(o.model, o.out, result, after);
  save_model(result.model, o.out);
  fmt::print("identified model written to {}; its ledger ({} versions) to {}\n", o.out,
             ledger.size(), ledger_path(o.out));
  print_ledger(ledger);
}

}  // namespace

void add_identify(CLI::App& app) {
  static IdentifyOptions o;
  auto* cmd = app.add_subcommand("identify",
                                 "identify the model's parameters from recordings (Ipopt, NLopt)");
  cmd->add_option(
         "--data", o.data,
         "recording CSV or .mat with velocity, current, load (+ position, temperatures); "
         "repeatable")
      ->required();
  cmd->add_option("--model", o.model, "starting model TOML or 'base' (default)");
  cmd->add_option("--add", o.add, "add a catalog effect before fitting (repeatable)");
  cmd->add_option("--fix", o.fix,
                  "hold a parameter, optionally at a value: NAME or NAME=VALUE (repeatable)");
  cmd->add_option("--out", o.out, "identified model TOML")->required();
  cmd->add_option("--json", o.json,
                  "result JSON: converged, status, usable, undetermined, cautions, iterations, "
                  "parameters (value, "
                  "stderr, unit), fit_percent, held_undetermined");
  cmd->add_flag("--global", o.global, "NLopt global search over the bounds before Ipopt");
  cmd->add_flag("--fit-undetermined", o.fit_undetermined,
                "also fit the parameters the recordings cannot determine (by default they are "
                "held at their start values, with a note each; doc/identification.md)");
  cmd->add_flag("--require-usable", o.require_usable,
                "write no model, and exit 1, when the fit is not usable: a parameter at a bound, "
                "with a standard error over 100 %, or correlated beyond 0.99 with another "
                "(doc/identification.md)");
  cmd->add_option("--hessian", o.hessian, "gauss-newton (default) or lbfgs");
  cmd->add_option("--derivatives", o.derivatives,
                  "exact (default, automatic differentiation) or fd");
  cmd->add_option("--max-iterations", o.max_iterations, "Ipopt iteration limit (default 200)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seconds", o.seconds, "use only the first S seconds of each recording")
      ->check(CLI::PositiveNumber);
  add_switch(cmd, "--compensate-input-noise", "--no-compensate-input-noise",
             o.compensate_input_noise,
             "bias-compensate the fit for the current's and load's noise (errors in variables; "
             "the default; doc/identification.md)",
             "fit by plain least squares instead");
  cmd->add_option("--leave-out-beyond", o.leave_out_beyond,
                  "leave out one-step rows beyond SIGMA robust sigmas and refit (default 4; 0 "
                  "keeps every row)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([]() { run_identify(o); });
}

}  // namespace emadiag::cli
