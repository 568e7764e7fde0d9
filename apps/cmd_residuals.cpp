// emadiag residuals --data REC.csv [--data REC.24k.csv] --model M --out RES.csv [--json OUT]
//                   [--reference HEALTHY.csv | --baselines B.json] [--baselines-out B.json]
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <fstream>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "lib/error.h"
#include "lib/io/recording_csv.h"
#include "lib/model/model_toml.h"
#include "observers/observer_bank.h"

namespace emadiag::cli {
namespace {

struct ResidualsOptions {
  std::vector<std::string> data, reference;
  std::string model = "base", out, json, features, baselines, baselines_out;
  double calibration_s = 40.0, false_alarm_rate = 1e-4;
};

// NAME.3k.csv (or NAME.3k.mat) given alone: its NAME.24k sibling of the same format joins when it
// exists.
std::vector<std::string> with_sibling(std::vector<std::string> paths) {
  if (paths.size() != 1) return paths;
  const std::string p = paths.front();
  for (const std::string extension : {".csv", ".mat"}) {
    const std::string tag = ".3k" + extension;
    if (p.size() <= tag.size() || p.compare(p.size() - tag.size(), tag.size(), tag) != 0) continue;
    const std::string fast = p.substr(0, p.size() - tag.size()) + ".24k" + extension;
    if (std::filesystem::exists(fast)) {
      fmt::print(stderr, "notice: reading {} with {}\n", fast, p);
      paths.push_back(fast);
    }
    break;
  }
  return paths;
}

// A table of dimensionless columns, one row per window (time_s = the window's end), written whole.
void write_window_table(const std::string& path, const std::vector<std::string>& names,
                        const std::vector<std::vector<double>>& columns, double hop_s,
                        double first_end_s) {
  const CsvWriteOptions csv{6, 2, {}, false};
  RecordingCsvWriter writer(path, Metadata(), names,
                            std::vector<Unit>(names.size(), *find_unit("V")), 1.0 / hop_s,
                            first_end_s, csv);
  writer.write(std::vector<std::span<const double>>(columns.begin(), columns.end()));
  writer.commit();
}

// The classifier's residual features per window and residual (mean z, rms, peak, cusum), one
// column each, written to path.
void write_residual_features(const std::string& path, const ObserverBankResult& r, double hop_s) {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  for (std::size_t k = 0; k < r.residuals.size(); ++k)
    for (const char* f : {"mean", "rms", "peak", "cusum"}) {
      names.push_back(r.residuals[k] + "_" + f);
      std::vector<double> c;
      for (const auto& w : r.windows) {
        const ResidualFeatures& x = w[k];
        c.push_back(f[0] == 'm' ? x.mean : f[0] == 'r' ? x.rms : f[0] == 'p' ? x.peak : x.cusum);
      }
      cols.push_back(std::move(c));
    }
  write_window_table(path, names, cols, hop_s, r.window_end_s.front());
}

// Prints the alarms and the decision; returns them as --json's object.
nlohmann::json report_residuals(const ObserverBankResult& r, const ResidualsOptions& o) {
  const bool referenced = !o.reference.empty() || !o.baselines.empty();
  fmt::print("{} residuals over {} windows ({}) -> {}\n", r.residuals.size(), r.window_end_s.size(),
             referenced ? fmt::format("baselines of the healthy reference; tested after {:g} s",
                                      r.calibration_end_s)
                        : fmt::format("calibration: first {} s", o.calibration_s),
             o.out);
  nlohmann::json alarms = nlohmann::json::array();
  for (const ResidualAlarm& a : r.alarms) {
    fmt::print("  alarm {:<14} first at {:7.1f} s  points to {}\n", a.residual, a.first_alarm_s,
               a.points_to);
    alarms.push_back(
        {{"residual", a.residual}, {"first_alarm_s", a.first_alarm_s}, {"points_to", a.points_to}});
  }
  fmt::print("decision: {}\n",
             r.decision.points_to.empty() ? "no fault detected" : r.decision.points_to);
  return {{"alarms", alarms},
          {"decision", r.decision.points_to.empty() ? nlohmann::json(nullptr)
                                                    : nlohmann::json(r.decision.points_to)},
          {"consistent_candidates", r.decision.consistent},
          {"residuals", r.residuals},
          {"disabled", r.disabled},
          {"calibration_s", referenced ? nlohmann::json(nullptr) : nlohmann::json(o.calibration_s)},
          {"tested_from_s", r.calibration_end_s},
          {"reference",
           o.reference.empty() ? nlohmann::json(o.baselines) : nlohmann::json(o.reference)}};
}

nlohmann::json baselines_json(const std::vector<ResidualBaseline>& baselines,
                              const ResidualsOptions& o) {
  nlohmann::json list = nlohmann::json::array();
  for (const ResidualBaseline& b : baselines)
    list.push_back({{"residual", b.residual}, {"mu", b.mu}, {"sigma", b.sigma}, {"rms0", b.rms0}});
  return {{"model", o.model},
          {"source", o.reference.empty() ? o.data : o.reference},
          {"calibration_s", o.calibration_s},
          {"baselines", list}};
}

// Baselines written by --baselines-out; an InputError names the file and the entry.
std::vector<ResidualBaseline> read_baselines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the file for reading", path));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not JSON ({})", path, e.what()));
  }
  if (!j.contains("baselines") || !j["baselines"].is_array())
    throw InputError(fmt::format("{}: no \"baselines\" list (written by --baselines-out)", path));
  std::vector<ResidualBaseline> out;
  for (std::size_t k = 0; k < j["baselines"].size(); ++k) {
    const nlohmann::json& b = j["baselines"][k];
    const auto number = [&](const char* field) {
      if (!b.contains(field) || !b[field].is_number())
        throw InputError(fmt::format("{}: baselines[{}].{} must be a number", path, k, field));
      return b[field].get<double>();
    };
    if (!b.contains("residual") || !b["residual"].is_string())
      throw InputError(fmt::format("{}: baselines[{}].residual must be a name", path, k));
    out.push_back(
        {b["residual"].get<std::string>(), number("mu"), number("sigma"), number("rms0")});
    if (!(out.back().sigma > 0.0) || !(out.back().rms0 > 0.0))
      throw InputError(fmt::format("{}: baselines[{}] ({}): sigma and rms0 must be positive", path,
                                   k, out.back().residual));
  }
  return out;
}

// The healthy reference's baselines: its own calibration over its first calibration_s.
std::vector<ResidualBaseline> calibrate_on_reference(const EmaModel& model,
                                                     ObserverBankOptions options,
                                                     const ResidualsOptions& o) {
  ObserverBank reference(model, options);
  std::vector<std::string> notices;
  stream_recording(with_sibling(o.reference), reference, &notices);
  for (const std::string& n : notices) fmt::print(stderr, "notice: {}\n", n);
  const ObserverBankResult& r = reference.result();
  if (r.window_end_s.empty() || r.window_end_s.back() <= o.calibration_s)
    throw InputError(fmt::format(
        "--reference {}: {:.1f} s of data, but its calibration takes {} s (--calibration-s sets "
        "how much of the healthy recording is used)",
        o.reference.front(), r.window_end_s.empty() ? 0.0 : r.window_end_s.back(),
        o.calibration_s));
  if (!r.alarms.empty())
    fmt::print(stderr,
               "warning: the reference {} itself alarms after its calibration ({} first at "
               "{:.1f} s): is it healthy?\n",
               o.reference.front(), r.alarms.front().residual, r.alarms.front().first_alarm_s);
  return r.baselines;
}

void run_residuals(const ResidualsOptions& o) {
  const EmaModel model = load_model(o.model);
  ObserverBankOptions options;
  options.residuals.calibration_s = o.calibration_s;
  options.false_alarm_rate = o.false_alarm_rate;
  if (!o.reference.empty()) options.reference = calibrate_on_reference(model, options, o);
  if (!o.baselines.empty()) options.reference = read_baselines(o.baselines);
  ObserverBank bank(model, options);
  std::vector<std::string> notices;
  stream_recording(with_sibling(o.data), bank, &notices);
  for (const std::string& n : notices) fmt::print(stderr, "notice: {}\n", n);
  const ObserverBankResult& r = bank.result();
  for (const std::string& d : r.disabled) fmt::print(stderr, "warning: {}\n", d);
  if (r.residuals.empty())
    throw InputError(fmt::format(
        "{}: no residual generator can run on this recording ({}); `emadiag model residuals` "
        "lists what each needs",
        o.data.front(),
        r.disabled.empty() ? std::string("none enabled")
                           : fmt::format("{}", fmt::join(r.disabled, "; "))));
  if (r.window_end_s.empty())
    throw InputError(fmt::format("{}: too short for one 1 s window of residuals", o.data.front()));
  if (r.window_end_s.back() <= r.calibration_end_s)
    throw InputError(
        options.reference.empty()
            ? fmt::format("{}: {:.1f} s of data, but the calibration alone takes {} s "
                          "(--calibration-s; or check it against a healthy recording: --reference)",
                          o.data.front(), r.window_end_s.back(), r.calibration_end_s)
            : fmt::format("{}: {:.1f} s of data, but the observers settle for {} s", o.data.front(),
                          r.window_end_s.back(), r.calibration_end_s));

  // The CSV: window end time and each residual's normalized value z (doc/residuals.md).
  std::vector<std::vector<double>> z(r.residuals.size());
  for (const auto& w : r.windows)
    for (std::size_t k = 0; k < w.size(); ++k) z[k].push_back(w[k].mean);
  write_window_table(o.out, r.residuals, z, options.hop_s, r.window_end_s.front());
  if (!o.features.empty()) write_residual_features(o.features, r, options.hop_s);
  if (!o.baselines_out.empty()) write_json(o.baselines_out, baselines_json(r.baselines, o));
  const nlohmann::json summary = report_residuals(r, o);
  if (!o.json.empty()) write_json(o.json, summary);
}

}  // namespace

void add_residuals(CLI::App& app) {
  static ResidualsOptions o;
  auto* cmd = app.add_subcommand(
      "residuals", "observer-bank residuals of a recording, alarms and the isolated fault");
  cmd->add_option(
         "--data", o.data,
         "recording CSV or .mat (repeat for the 24 kHz file; NAME.3k.csv finds NAME.24k.csv, "
         "NAME.3k.mat NAME.24k.mat)")
      ->required();
  cmd->add_option("--model", o.model, "model TOML or 'base' (default)");
  cmd->add_option("--out", o.out, "CSV of normalized residuals, one row per 1 s window every 0.5 s")
      ->required();
  cmd->add_option("--json", o.json,
                  "alarms as JSON: {\"alarms\": [{residual, first_alarm_s, points_to}]}");
  cmd->add_option(
      "--features", o.features,
      "CSV of the classifier's residual features per window: <residual>_mean|rms|peak|cusum");
  cmd->add_option("--calibration-s", o.calibration_s,
                  "leading fault-free segment for the baselines (default 40; of the reference "
                  "when one is given)")
      ->check(CLI::PositiveNumber);
  auto* ref = cmd->add_option("--reference", o.reference,
                              "a healthy recording to calibrate on instead of the data's first "
                              "seconds, so that a recording of any length is checked "
                              "(NAME.3k.csv finds NAME.24k.csv, .mat alike; doc/residuals.md)");
  cmd->add_option("--baselines", o.baselines,
                  "baselines a previous run wrote with --baselines-out, instead of --reference")
      ->excludes(ref);
  cmd->add_option("--baselines-out", o.baselines_out,
                  "write the baselines used (JSON), to check later recordings against them");
  cmd->add_option("--false-alarm-rate", o.false_alarm_rate,
                  "per window and residual (default 1e-4)")
      ->check(CLI::Range(1e-12, 0.5));
  cmd->callback([]() { run_residuals(o); });
}

}  // namespace emadiag::cli
