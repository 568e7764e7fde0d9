// emadiag compare --data REC.csv --model M [--json OUT] [--predictions OUT.csv]
// emadiag explain --data REC.csv --model M [--json OUT]
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <optional>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/io/output_directory.h"
#include "lib/io/recording_csv.h"
#include "lib/model/model_toml.h"
#include "workbench/explain.h"
#include "workbench/parameter_change.h"
#include "workbench/predictions_csv.h"
#include "workbench/workbench_report.h"

namespace emadiag::cli {
namespace {

struct WorkbenchOptions {
  std::vector<std::string> data;
  std::string model = "base", json, report, before;
  std::string predictions;             ///< compare: the predictions beside the measurements, as CSV
  std::vector<std::string> reference;  ///< compare: healthy recordings to identify the model on
  bool compensated_refits = ExplainOptions().compensated_refits;
  int held_out_tests = ExplainOptions().held_out_tests;
  std::vector<std::string> fixed;       ///< explain's refits hold these (the datasheet's values)
  std::vector<std::string> candidates;  ///< explain screens only these effects (empty: all)
};

// The report's title: the command, the model and the recordings, and the version that wrote it
// (no date, so that the same inputs give the same report).
std::string report_title(const char* command, const WorkbenchOptions& o) {
  return fmt::format("emadiag {} {}: model {} on {}", version(), command, o.model,
                     fmt::join(o.data, ", "));
}

// What the workbench needs of a recording.
const RecordingNeeds kWorkbenchNeeds{"the workbench", 2.0};

nlohmann::json channel_json(const ChannelComparison& ch) {
  nlohmann::json j = {{"fit_percent", ch.fit_percent},
                      {"rmse", ch.rmse},
                      {"unit", ch.unit},
                      {"white", ch.white},
                      {"autocorrelation", ch.autocorrelation},
                      {"band99", ch.band},
                      {"cross_correlation", ch.cross_correlation}};
  if (std::isfinite(ch.horizon_fit_percent))
    j["horizon_fit_percent"] = ch.horizon_fit_percent, j["horizon_rmse"] = ch.horizon_rmse;
  return j;
}

nlohmann::json comparison_json(const Comparison& c) {
  nlohmann::json channels = nlohmann::json::object();
  for (const ChannelComparison& ch : c.channels) channels[ch.channel] = channel_json(ch);
  nlohmann::json regimes = nlohmann::json::array();
  for (const RegimeBin& b : c.regimes)
    regimes.push_back(
        {{"regime", b.regime}, {"bin", b.bin}, {"rows", b.rows}, {"mean", b.mean}, {"rms", b.rms}});
  nlohmann::json worst = nlohmann::json::array();
  for (const ResidualWindow& w : c.worst)
    worst.push_back({{"recording", w.recording + 1},
                     {"start_s", w.start_s},
                     {"end_s", w.end_s},
                     {"rms", w.rms},
                     {"doing", w.doing}});
  nlohmann::json out = {{"channels", channels},
                        {"overall_fit_percent", c.overall_fit_percent},
                        {"regimes", regimes},
                        {"worst_windows", worst}};
  if (c.horizon_s > 0) out["horizon_s"] = c.horizon_s;
  if (c.kinematic) out["kinematic_parity"] = channel_json(*c.kinematic);
  return out;
}

// The fit over the horizon, or blank where it is not computed.
std::string horizon_text(double fit) {
  return std::isfinite(fit) ? fit_text(fit) : "";
}

void print_channel(const ChannelComparison& ch) {
  fmt::print("  {:<12} {:>9} {:>9} {:>12.4g}  {:<6} {} ({:.0f} % of lags outside the 99 % band)\n",
             ch.channel, fit_text(ch.fit_percent), horizon_text(ch.horizon_fit_percent), ch.rmse,
             ch.unit, ch.white ? "white" : "NOT white", 100 * ch.outside_fraction);
  if (!std::isfinite(ch.fit_percent))
    fmt::print("  {:<12} does not vary: its fit is undefined (a stuck or dead sensor?)\n",
               ch.channel);
}

void print_comparison(const Comparison& c) {
  fmt::print("  {:<12} {:>9} {:>9} {:>12}  {:<6} {}\n", "channel", "fit %",
             c.horizon_s > 0 ? fmt::format("{:g} s", c.horizon_s) : "", "RMSE", "unit", "residual");
  for (const ChannelComparison& ch : c.channels) print_channel(ch);
  fmt::print("  overall fit {} %\n  speed residual by regime (normalized; RMS 1 = noise):\n",
             fit_text(c.overall_fit_percent));
  for (const RegimeBin& b : c.regimes)
    fmt::print("    {:<16} {:<42} RMS {:6.3f}  mean {:+.3f}\n", b.regime, b.bin, b.rms, b.mean);
  if (c.kinematic) {
    fmt::print("  the rod against the speed integrated through the model's play (backlash):\n");
    print_channel(*c.kinematic);
  }
  fmt::print("  worst windows:\n");
  for (const ResidualWindow& w : c.worst)
    fmt::print("    {:6.1f}-{:<6.1f} s  RMS {:6.3f}  {}\n", w.start_s, w.end_s, w.rms, w.doing);
}

// compare --reference: the model identified on the healthy recordings and on the data, and the
// parameters' changes between the two (workbench/parameter_change.h).
void run_compare_with_reference(const WorkbenchOptions& o) {
  const EmaModel model = load_model(o.model);
  const std::vector<Recording> healthy = read_recordings(o.reference, {"--reference", 1.0});
  const std::vector<Recording> now = read_recordings(o.data, kWorkbenchNeeds);
  const IdentificationResult h = identify_parameters(model, healthy);
  if (!h.converged())
    throw InputError(
        fmt::format("--reference: the model's identification on the healthy "
                    "recording did not converge ({})",
                    h.summary.message));
  const IdentificationResult n = identify_parameters(h.model, now);
  if (!n.converged())
    throw InputError(fmt::format("identification on {} did not converge ({})", o.data.front(),
                                 n.summary.message));
  const ParameterChanges changes = compare_parameters(h, n);
  fmt::print("  {:<36} {:>12} {:>12} {:>12} {:>8}  {}\n", "parameter", "healthy", "now", "change",
             "z", "unit");
  nlohmann::json list = nlohmann::json::array();
  for (const ParameterChange& c : changes.changes) {
    fmt::print("  {:<36} {:>12.5g} {:>12.5g} {:>+12.3g} {:>+8.2f}  {}{}\n", c.name, c.healthy,
               c.now, c.delta, c.z, c.unit, c.significant ? "   <- changed" : "");
    list.push_back({{"parameter", c.name},
                    {"unit", c.unit},
                    {"healthy", c.healthy},
                    {"now", c.now},
                    {"change", c.delta},
                    {"sigma", c.sigma},
                    {"z", c.z},
                    {"changed", c.significant}});
  }
  fmt::print("verdict: {}\n", changes.words());
  for (const std::string& c : changes.cautions) fmt::print("caution: {}\n", c);
  if (!o.json.empty())
    write_json(o.json, {{"reference", o.reference},
                        {"changes", list},
                        {"z_threshold", changes.z_threshold},
                        {"verdict", changes.words()},
                        {"cautions", changes.cautions}});
}

void run_compare(const WorkbenchOptions& o) {
  if (!o.reference.empty()) return run_compare_with_reference(o);
  if (!o.report.empty()) create_output_directory("--report", o.report);  // before the work
  const EmaModel model = load_model(o.model);
  const std::vector<Recording> recordings = read_recordings(o.data, kWorkbenchNeeds);
  const Comparison c = compare_model(model, recordings);
  std::optional<Comparison> before;
  if (!o.before.empty()) before = compare_model(load_model(o.before), recordings);
  if (before)
    for (std::size_t k = 0; k < c.channels.size() && k < before->channels.size(); ++k)
      fmt::print("  {:<12} fit {:>9} % -> {:>9} %{}\n", c.channels[k].channel,
                 fit_text(before->channels[k].fit_percent), fit_text(c.channels[k].fit_percent),
                 std::isfinite(c.channels[k].horizon_fit_percent)
                     ? fmt::format("; over {:g} s {} % -> {} %", c.horizon_s,
                                   horizon_text(before->channels[k].horizon_fit_percent),
                                   horizon_text(c.channels[k].horizon_fit_percent))
                     : "");
  if (before && before->kinematic && c.kinematic)
    fmt::print("  {:<12} fit {:>9} % -> {:>9} %\n", c.kinematic->channel,
               fit_text(before->kinematic->fit_percent), fit_text(c.kinematic->fit_percent));
  print_comparison(c);
  if (!o.json.empty()) write_json(o.json, comparison_json(c));
  if (!o.predictions.empty()) write_file_atomically(o.predictions, predictions_csv(c.fit));
  if (!o.report.empty()) {
    write_workbench_report({report_title("compare", o), &c, before ? &*before : nullptr, nullptr},
                           o.report);
    fmt::print("report written to {}/report.html\n", o.report);
  }
}

// explain's options from the command line's, each --fix and --candidate checked against the model.
ExplainOptions explain_options_of(const WorkbenchOptions& o, const EmaModel& model) {
  ExplainOptions options;
  options.compensated_refits = o.compensated_refits;
  options.held_out_tests = o.held_out_tests;
  for (const std::string& name : o.fixed)
    if (!model.parameters().has(name))
      throw UsageError(fmt::format("--fix {}: unknown parameter; this model has: {}", name,
                                   model.parameters().names()));
  options.identification.fixed = o.fixed;
  for (const std::string& name : o.candidates) try {
      check_candidate(model, name);
    } catch (const InputError& error) {
      throw UsageError(fmt::format("--{}", error.what()));
    }
  options.candidates = o.candidates;
  return options;
}

// The candidates' table ("resolved": dBIC away from the steps the samples do not resolve, the
// one the naming uses).
void print_candidates(const Explanation& x) {
  fmt::print("  {:<32} {:>10} {:>9} {:>9} {:>10}\n", "candidate", "screen", "dBIC", "resolved",
             "explained");
  for (const CandidateEffect& c : x.candidates)
    fmt::print("  {:<32} {:>10.1f} {:>9} {:>9} {:>10}\n", c.effect, c.score,
               c.refitted ? fmt::format("{:+.1f}", c.delta_bic) : "-",
               c.refitted ? fmt::format("{:+.1f}", c.delta_bic_resolved) : "-",
               c.refitted ? fmt::format("{:.2f} %", 100 * c.explained_fraction) : "-");
}

// The identify command that adds the named effect to the model explained, with the shapes explain
// chose held (a cogging's period count) and explain's own held parameters.
std::string add_command(const Explanation& x, const WorkbenchOptions& o) {
  std::string out = fmt::format("emadiag identify --data {} --model {} --add {}",
                                fmt::join(o.data, " --data "), o.model, *x.missing_effect);
  std::vector<std::string> fixed = o.fixed;
  for (const CandidateEffect& c : x.candidates)
    if (c.effect == *x.missing_effect)
      for (const auto& [name, value] : c.chosen_shape)
        fixed.push_back(fmt::format("{}={:g}", name, value));
  for (const std::string& f : fixed) out += " --fix " + f;
  return out + " --out MODEL.toml";
}

// explain --json (doc/formats.md).
nlohmann::json explanation_json(const Explanation& x) {
  const auto refitted = [](const CandidateEffect& c, double v) {
    return c.refitted ? nlohmann::json(v) : nlohmann::json();
  };
  const auto or_null = [](const std::optional<std::string>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json();
  };
  nlohmann::json candidates = nlohmann::json::array();
  for (const CandidateEffect& c : x.candidates)
    candidates.push_back({{"effect", c.effect},
                          {"score", c.score},
                          {"p_value", c.p_value},
                          {"explained_fraction", c.explained_fraction},
                          {"delta_bic", refitted(c, c.delta_bic)},
                          {"delta_bic_resolved", refitted(c, c.delta_bic_resolved)},
                          {"unresolved_share", refitted(c, c.unresolved_share)},
                          {"held_out_gains", c.held_out_gains},
                          {"shape", c.chosen_shape},
                          {"evidence", c.evidence}});
  nlohmann::json shapes = nlohmann::json::array();
  for (const MisfitShape& m : x.misfit_shapes)
    shapes.push_back(
        {{"shape", m.shape},
         {"words", m.words},
         {"score", m.score},
         {"p_value", m.p_value},
         {"amplitude_Nm", m.amplitude_Nm},
         {"catalog_effect",
          m.catalog_effect.empty() ? nlohmann::json() : nlohmann::json(m.catalog_effect)}});
  nlohmann::json refused = nlohmann::json::array();
  for (const RefusedCandidate& r : x.refused)
    refused.push_back({{"effect", r.effect}, {"reason", r.reason}});
  return {{"candidates", candidates},
          {"kind", std::string(to_string(x.kind))},
          {"refused", refused},
          {"look_alikes", x.look_alikes},
          {"missing_effect", or_null(x.missing_effect)},
          {"sensor_fault_channel", or_null(x.sensor_fault_channel)},
          {"verdict", x.verdict},
          {"cautions", x.cautions},
          {"misfit_shapes", shapes},
          {"comparison", comparison_json(x.comparison)}};
}

void run_explain(const WorkbenchOptions& o) {
  if (!o.reference.empty()) return run_compare_with_reference(o);
  if (!o.report.empty()) create_output_directory("--report", o.report);  // before the work
  const EmaModel model = load_model(o.model);
  const Explanation x = explain_residual(model, read_recordings(o.data, kWorkbenchNeeds),
                                         explain_options_of(o, model));
  print_candidates(x);
  fmt::print("verdict: {}\n", x.verdict);
  for (const std::string& c : x.cautions) fmt::print("caution: {}\n", c);
  if (x.missing_effect) fmt::print("next: {}\n", add_command(x, o));
  if (!o.report.empty()) {
    write_workbench_report({report_title("explain", o), &x.comparison, nullptr, &x}, o.report);
    fmt::print("report written to {}/report.html\n", o.report);
  }
  if (!o.json.empty()) write_json(o.json, explanation_json(x));
}

void add_common(CLI::App* cmd, WorkbenchOptions& o) {
  cmd->add_option("--data", o.data,
                  "recording CSV or .mat (velocity, current, load; + position, "
                  "temperatures); repeatable")
      ->required();
  cmd->add_option("--model", o.model, "model TOML or 'base' (default)");
  cmd->add_option("--json", o.json, "result JSON (doc/workbench.md)");
  cmd->add_option("--report", o.report, "write DIR/report.html (self-contained, SVG plots)");
}

}  // namespace

void add_workbench(CLI::App& app) {
  static WorkbenchOptions compare, explain;
  auto* c = app.add_subcommand("compare", "the model against a recording: fit, whiteness, regimes");
  add_common(c, compare);
  c->add_option("--before", compare.before, "the model before a change: before/after view");
  c->add_option("--predictions", compare.predictions,
                "write the predictions beside the measurements as CSV (recording, channel, "
                "time_s, unit, measured, predicted; doc/formats.md)");
  c->add_option("--reference", compare.reference,
                "healthy recordings: identify the model on them and on --data, and say which "
                "parameters changed, by how much, with their uncertainty (doc/workbench.md)");
  c->callback([]() { run_compare(compare); });
  auto* e = app.add_subcommand("explain", "which catalog effect the model is missing, in words");
  add_common(e, explain);
  add_switch(e, "--compensated-refits", "--plain-refits", explain.compensated_refits,
             "the refits keep identify's input-noise term (the default; doc/workbench.md)",
             "the refits are plain least squares");
  e->add_option("--held-out-tests", explain.held_out_tests,
                "candidates tested on held-out time spans before one is named (0: no test; "
                "doc/workbench.md)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  e->add_option("--reference", explain.reference,
                "healthy recordings: say which parameters changed against them instead of which "
                "effect is missing (as compare --reference)");
  e->add_option("--fix", explain.fixed,
                "hold a parameter at the model's value in every refit (repeatable; e.g. the "
                "datasheet's torque_constant_Nm_A and screw_lead_m, doc/workbench.md)");
  e->add_option("--candidate", explain.candidates,
                "screen only this catalog effect (repeatable; default: every effect the model "
                "lacks), e.g. to test a look-alike of the one named (doc/workbench.md)");
  e->callback([]() { run_explain(explain); });
}

}  // namespace emadiag::cli
