// emadiag effort --reference HEALTHY.csv... --data REC.csv... [--json OUT]: the effort model
// (workbench/effort_model.h) fitted to healthy recordings and to others, and what changed in each
// against the healthy actuator (workbench/effort_reference.h, doc/your-data.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "apps/cli_support.h"
#include "apps/commands.h"
#include "workbench/effort_model.h"
#include "workbench/effort_reference.h"

namespace emadiag::cli {
namespace {

struct EffortCommandOptions {
  std::vector<std::string> reference, data;
  std::string json;
  double lead_mm = 0.0, false_alarm_rate = 0.001, steady_fraction = 0.5;
  bool flag_idle_current = false;
};

nlohmann::json vector_json(const Eigen::Vector3d& v) {
  nlohmann::json out = nlohmann::json::object();
  for (int j = 0; j < 3; ++j) out[EffortFit::kNames[j]] = v[j];
  return out;
}

std::vector<EffortFit> fits_of(const std::vector<std::string>& paths, const EffortOptions& o) {
  const std::vector<Recording> recordings = read_recordings(paths, {"the effort model", 2.0});
  std::vector<EffortFit> fits;
  for (std::size_t k = 0; k < paths.size(); ++k)
    fits.push_back(fit_effort(recordings[k], paths[k], o));
  return fits;
}

void run_effort(const EffortCommandOptions& o) {
  const EffortOptions fit_options{o.steady_fraction};
  const EffortReference ref =
      build_effort_reference(fits_of(o.reference, fit_options), o.reference);
  fmt::print(
      "reference: {} healthy recordings; idle current {:.3g} A, friction effort {:.3g} +- "
      "{:.2g} A, load effort {:.3g} +- {:.2g} A (scatter between recordings), stroke "
      "{:.4g} mm/s\n",
      ref.recordings, ref.mean[0], ref.mean[1], std::sqrt(ref.covariance(1, 1)), ref.mean[2],
      std::sqrt(ref.covariance(2, 2)), ref.stroke_speed_m_s * 1e3);
  const EffortChangeOptions change_options{o.false_alarm_rate, o.lead_mm * 1e-3,
                                           o.flag_idle_current};
  const std::vector<EffortFit> fits = fits_of(o.data, fit_options);
  nlohmann::json results = nlohmann::json::array();
  int flagged = 0;
  std::vector<EffortChange> changes;
  for (const EffortFit& f : fits) changes.push_back(compare_with_reference(ref, f, change_options));
  // The cautions every verdict carries are printed once, at the end; the others with theirs.
  std::vector<std::string> common =
      changes.empty() ? std::vector<std::string>{} : changes[0].cautions;
  for (const EffortChange& c : changes)
    std::erase_if(common, [&](const std::string& w) {
      return std::find(c.cautions.begin(), c.cautions.end(), w) == c.cautions.end();
    });
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const EffortChange& c = changes[k];
    flagged += c.flagged;
    fmt::print("{}: {}\n", o.data[k], c.words(ref));
    for (const std::string& w : c.cautions)
      if (std::find(common.begin(), common.end(), w) == common.end())
        fmt::print("  caution: {}\n", w);
    results.push_back({{"data", o.data[k]},
                       {"effort", vector_json(fits[k].theta)},
                       {"standard_error", vector_json(fits[k].standard_error)},
                       {"residual_rms_A", fits[k].residual_rms_A},
                       {"stroke_speed_m_s", fits[k].stroke_speed_m_s},
                       {"change", vector_json(c.delta)},
                       {"change_sigma", vector_json(c.sigma)},
                       {"z", vector_json(c.z)},
                       {"d2", c.d2},
                       {"threshold", c.threshold},
                       {"flagged", c.flagged},
                       {"verdict", to_string(c.kind)},
                       {"words", c.words(ref)},
                       {"cautions", c.cautions}});
  }
  fmt::print("{} of {} flagged. Cautions:\n", flagged, fits.size());
  for (const std::string& c : common) fmt::print("  - {}\n", c);
  if (!o.json.empty())
    write_json(o.json, {{"reference",
                         {{"recordings", o.reference},
                          {"mean", vector_json(ref.mean)},
                          {"scatter", vector_json(ref.covariance.diagonal().cwiseSqrt())},
                          {"stroke_speed_m_s", ref.stroke_speed_m_s}}},
                        {"false_alarm_rate", o.false_alarm_rate},
                        {"results", results}});
}

}  // namespace

void add_effort(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "effort",
      "what changed against a healthy actuator, from the effort its drive spends on each stroke "
      "(current magnitude or signed; no speed or load channel needed; doc/your-data.md)");
  static EffortCommandOptions o;
  cmd->add_option("--reference", o.reference, "recordings (CSV or .mat) of the healthy actuator (at least 5)")
      ->required();
  cmd->add_option("--data", o.data, "recordings to judge against the reference")->required();
  cmd->add_option("--lead-mm", o.lead_mm,
                  "the screw's lead, for the rate's cautions (default: unknown)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--false-alarm-rate", o.false_alarm_rate,
                  "chance a healthy recording is flagged (default 0.001)")
      ->check(CLI::Range(1e-9, 0.5));
  cmd->add_option("--steady-fraction", o.steady_fraction,
                  "a stroke is steady where the speed is within this fraction of its peak (0.5)")
      ->check(CLI::Range(0.05, 0.95));
  cmd->add_flag("--flag-idle-current", o.flag_idle_current,
                "judge the drive's current at rest as well as the friction and load efforts (by "
                "default a change there is a caution: a stepper's drive sets it)");
  cmd->add_option("--json", o.json, "write the fits and changes as JSON");
  cmd->callback([]() { run_effort(o); });
}

}  // namespace emadiag::cli
