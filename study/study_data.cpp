#include "study/study_data.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <charconv>
#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>

#include "datasets/foreign_stand_run.h"
#include "datasets/scenarios.h"
#include "datasets/sensor_fault_sink.h"
#include "estimation/ema_identification.h"
#include "estimation/windowed_parameters.h"
#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/model/effects_catalog.h"
#include "lib/parse_number.h"
#include "lib/random.h"
#include "lib/split_text.h"
#include "lib/units.h"
#include "observers/observer_bank.h"
#include "workbench/compare.h"

namespace emadiag {
namespace {

constexpr const char* kWindowParameterNames[] = {"efficiency_drive", "efficiency_back",
                                                 "viscous_friction", "coulomb_friction"};
constexpr const char* kPaperStatisticNames[] = {"temp_nut_mean",
                                                "temp_motor_mean",
                                                "temp_nut_slope",
                                                "temp_motor_slope",
                                                "sd_x",
                                                "sd_y",
                                                "sd_z",
                                                "lpi",
                                                "fi"};

/// A branch of a run: which sensor faults its stream gets.
struct BranchSpec {
  std::string name, fault, sweep_fault;
  double level = 0;
  std::vector<SensorFaultSpec> faults;
  std::string stream_label;
};

/// The sensor fault of a sweep point: the paper preset with its size replaced.
SensorFaultSpec sweep_fault(const std::string& fault, double level, double onset_s) {
  SensorFaultSpec s = paper_sensor_fault(fault, onset_s);
  s.amount = fault == "tc_drift" ? level * kKelvinPerFahrenheitDegree : level;
  return s;
}

std::vector<BranchSpec> nominal_run_branches(const StudyConfig& c, const TestCondition& cond) {
  std::vector<BranchSpec> out;
  const std::string base = cond.name() + "-";
  out.push_back({base + "nominal", "nominal", "", 0, {}, ""});
  for (const char* f : {"tc_drift", "tc_bias", "accel_z_scaling", "accel_x_dead"})
    out.push_back({base + f, f, "", 0, {paper_sensor_fault(f, c.onset_s)}, ""});
  for (const auto& [fault, levels] : c.sweeps)
    for (double v : levels) {
      const std::string label = fmt::format("@{}={}", fault, v);
      out.push_back(
          {base + fault + label, fault, fault, v, {sweep_fault(fault, v, c.onset_s)}, label});
    }
  return out;
}

/// Everything one branch streams into.
struct BranchSinks {
  BranchSinks(const EmaModel& model, const ObserverBankOptions& bank_options)
      : bank(model, bank_options), params(model), fan({&paper, &bank, &params}) {}
  PaperFeatureExtractor paper;
  ObserverBank bank;
  WindowedParameterEstimator params;
  FanOutSink fan;
  std::unique_ptr<SensorFaultSink> faults;
  RecordingSink& entry() { return faults ? static_cast<RecordingSink&>(*faults) : fan; }
};

BranchWindows collect(const BranchSpec& spec, BranchSinks& s, std::vector<std::string>& names) {
  BranchWindows b{spec.name, spec.fault, spec.sweep_fault, spec.level, s.paper.windows(), {}};
  const ObserverBankResult& r = s.bank.result();
  const std::vector<std::string> these = hybrid_feature_names(r.residuals);
  if (names.empty()) names = these;
  EMADIAG_CHECK(names == these, "every branch of a study has the same residuals");
  const std::size_t n = std::min({b.paper.size(), r.windows.size(), s.params.windows().size()});
  b.paper.resize(n);
  for (std::size_t w = 0; w < n; ++w) {
    EMADIAG_CHECK(std::abs(r.window_end_s[w] - b.paper[w].end_s) < 1e-9 &&
                      std::abs(s.params.windows()[w].end_s - b.paper[w].end_s) < 1e-9,
                  "the feature streams share one window grid");
    std::vector<double> h;
    for (const ResidualFeatures& f : r.windows[w]) h.push_back(f.mean), h.push_back(f.rms);
    const WindowedParameters& p = s.params.windows()[w];
    for (double v : {p.efficiency_drive, p.efficiency_back, p.viscous_friction, p.coulomb_friction})
      h.push_back(v);
    b.hybrid.push_back(std::move(h));
  }
  return b;
}

}  // namespace

std::vector<std::string> hybrid_feature_names(const std::vector<std::string>& residuals) {
  std::vector<std::string> out;
  for (const std::string& r : residuals) out.push_back(r + ".z"), out.push_back(r + ".rms");
  for (const char* p : kWindowParameterNames) out.push_back(p);
  return out;
}

std::vector<std::string> condition_branch_names(const StudyConfig& c, const TestCondition& cond) {
  std::vector<std::string> out;
  for (const BranchSpec& b : nominal_run_branches(c, cond)) out.push_back(b.name);
  for (const char* f : {"ball_jam", "spall"}) out.push_back(cond.name() + "-" + f);
  return out;
}

std::string ConditionData::name() const {
  return stand == kTestStand ? condition.name() : stand + ":" + condition.name();
}

std::string condition_cache_path(const std::string& dir, const std::string& stand,
                                 const TestCondition& condition) {
  const std::string v = foreign_variation(stand);
  return fmt::format("{}/{}{}.windows.csv", dir, v.empty() ? "" : "foreign_" + v + "-",
                     condition.name());
}

namespace {

// The seed the sensor faults injected into scenario s's run on `stand` draw from.
std::uint64_t sensor_fault_seed(const StudyConfig& c, const std::string& stand, const Scenario& s) {
  if (stand == kTestStand) return scenario_config(s, c.seed, c.effects).seed;
  return Rng::derive(c.seed, stand + "/sensor-faults/" + s.name()).next();
}

// Scenario s's run on `stand`, streamed to `sink`.
void simulate_study_run(const StudyConfig& c, const std::string& stand, const Scenario& s,
                        RecordingSink& sink) {
  if (stand == kTestStand)
    return void(simulate_test_stand(scenario_config(s, c.seed, c.effects), sink));
  simulate_foreign_scenario(foreign_variation(stand), s, c.seed, sink, c.effects);
}

}  // namespace

ConditionData generate_condition(const StudyConfig& c, const std::string& stand_name,
                                 const TestCondition& cond, const EmaModel& identified) {
  const auto t0 = std::chrono::steady_clock::now();
  ObserverBankOptions bank_options;
  bank_options.residuals.calibration_s = c.calibration_s();
  ConditionData data;
  data.stand = stand_name;
  data.condition = cond;
  const auto run = [&](const std::string& fault, const std::vector<BranchSpec>& specs) {
    const Scenario scenario{cond, fault, c.duration_s, c.onset_s};
    const std::uint64_t seed = sensor_fault_seed(c, stand_name, scenario);
    std::vector<std::unique_ptr<BranchSinks>> sinks;
    std::vector<RecordingSink*> entries;
    for (const BranchSpec& spec : specs) {
      sinks.push_back(std::make_unique<BranchSinks>(identified, bank_options));
      if (!spec.faults.empty())
        sinks.back()->faults = std::make_unique<SensorFaultSink>(
            sinks.back()->fan, spec.faults, seed, c.duration_s, spec.stream_label);
      entries.push_back(&sinks.back()->entry());
    }
    FanOutSink all(entries);
    simulate_study_run(c, stand_name, scenario, all);
    for (std::size_t k = 0; k < specs.size(); ++k)
      data.branches.push_back(collect(specs[k], *sinks[k], data.hybrid_names));
  };
  run("nominal", nominal_run_branches(c, cond));
  for (const char* f : {"ball_jam", "spall"}) run(f, {{cond.name() + "-" + f, f, "", 0, {}, ""}});
  data.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return data;
}

namespace {

// The first `seconds` of a stand's nominal low-load runs (all nominal runs when there are none),
// each from the scenario's own seed: the beginnings of its nominal runs. slow_only: each without
// its 24 kHz group (what compare reads), so that the runs held are an eighth of the size.
std::vector<Recording> nominal_runs(const StudyConfig& c, const std::string& stand, double seconds,
                                    bool slow_only = false) {
  std::vector<Recording> out;
  bool any_low = false;
  for (const auto& cond : c.conditions) any_low = any_low || cond.level == LoadLevel::kLow;
  for (const auto& cond : c.conditions) {
    if (any_low && cond.level != LoadLevel::kLow) continue;
    MemoryRecordingSink sink;  // the scenario's seed whatever its length: the run's first seconds
    simulate_study_run(c, stand, {cond, "nominal", seconds, c.onset_s}, sink);
    out.push_back(std::move(sink.recording()));
    if (slow_only) out.back().groups.resize(1);  // both stands write the 3 kHz group first
  }
  return out;
}

// The model the identification starts from: what the stand's datasheet says.
EmaModel datasheet_model(const StudyConfig& c) {
  return foreign_variation(c.stand).empty() ? EmaModel() : foreign_stand_datasheet();
}

constexpr const char* kMechanics[] = {"torque_constant_Nm_A", "inertia_kg_m2", "efficiency",
                                      "viscous_friction_Nm_s_rad"};

// `start` with the mechanics (and, with_effects, the stand's effects' own parameters) identified.
EmaModel identify_from(const StudyConfig& c, EmaModel start, bool with_effects,
                       std::string* summary) {
  std::vector<std::string> free(std::begin(kMechanics), std::end(kMechanics));
  if (with_effects)
    for (const std::string& e : c.effects) {
      start.add_effect(e);
      for (const ParameterSpec& p : find_effect(e).parameters()) free.emplace_back(p.name);
    }
  const std::vector<Recording> recordings = nominal_runs(c, c.stand, c.identification_s);
  IdentificationOptions options;
  for (const auto& p : start.parameters().all())
    if (std::find(free.begin(), free.end(), p.name) == free.end()) options.fixed.push_back(p.name);
  const IdentificationResult r = identify_parameters(start, recordings, options);
  if (!r.converged())
    throw InputError(
        fmt::format("identifying the study's model did not converge: {}", r.summary.message));
  if (summary) {
    std::string values;
    for (const auto& p : r.parameters)
      if (!p.fixed)
        values += fmt::format(" {}={:.6g}(+-{:.2g})", p.name, p.value, p.standard_error);
    *summary = fmt::format(
        "identified on {} nominal low-load runs x {} s of {} in {:.1f} s, {} "
        "iterations:{}",
        recordings.size(), c.identification_s, c.stand, r.summary.seconds, r.summary.iterations,
        values);
  }
  return r.model;
}

}  // namespace

EmaModel identify_study_model(const StudyConfig& c, std::string* summary) {
  return identify_from(c, datasheet_model(c), false, summary);
}

EmaModel study_model_of_kind(const StudyConfig& c, const std::string& kind, std::string* summary) {
  if (kind == "identified" || kind == "identified_with_effects")
    return identify_from(c, datasheet_model(c), kind != "identified", summary);
  EMADIAG_CHECK(kind == "datasheet" || (kind == "true" && foreign_variation(c.stand).empty()),
                "a model kind the configuration allows");
  EmaModel m = kind == "datasheet" ? datasheet_model(c) : EmaModel(c.effects);
  if (summary)
    *summary = kind == "datasheet"
                   ? fmt::format("the datasheet's values of {}, not identified", c.stand)
                   : fmt::format("the test stand's truth: the base model{} at the catalog's values",
                                 c.effects.empty()
                                     ? std::string()
                                     : " with " + fmt::format("{}", fmt::join(c.effects, ", ")));
  return m;
}

double study_model_fit_percent(const StudyConfig& c, const EmaModel& model,
                               const std::string& stand) {
  const double from = c.identification_s,
               to = std::min(c.duration_s, c.identification_s + kModelFitSeconds);
  std::vector<Recording> held_out;
  for (const Recording& r : nominal_runs(c, stand, to, true))
    held_out.push_back(time_span(r, from, to));
  CompareOptions options;
  options.horizon_s = kModelFitHorizonS;
  const Comparison k = compare_model(model, held_out, options);
  for (const ChannelComparison& ch : k.channels)
    if (ch.channel == "velocity") return ch.horizon_fit_percent;
  return NAN;
}

namespace {

// The cache's last line: its row count and the FNV-1a digest of its rows' text (each with its
// line end). A file cut at a line boundary parses as fewer rows, and was once used as cached.
std::string end_line(std::size_t rows, std::string_view text) {
  return fmt::format("# end: rows {} fnv1a {:016x}\n", rows, Rng::fnv1a(text));
}

}  // namespace

void write_condition_cache(const std::string& path, const std::string& key,
                           const ConditionData& d) {
  std::string out = fmt::format(
      "# emadiag study cache\n# key: {}\n# stand: {}\n# condition: {}\n# seconds: {}\n"
      "# hybrid: {}\n",
      key, d.stand, d.condition.name(), d.seconds, fmt::join(d.hybrid_names, ","));
  for (std::size_t k = 0; k < d.branches.size(); ++k) {
    const BranchWindows& b = d.branches[k];
    out += fmt::format("# branch: {},{},{},{},{}\n", k, b.name, b.fault,
                       b.sweep_fault.empty() ? "-" : b.sweep_fault, b.sweep_level);
  }
  out += fmt::format("branch,end_s,{},{}\n", fmt::join(kPaperStatisticNames, ","),
                     fmt::join(d.hybrid_names, ","));
  std::string rows;
  std::size_t n = 0;
  for (std::size_t k = 0; k < d.branches.size(); ++k) {
    const BranchWindows& b = d.branches[k];
    for (std::size_t w = 0; w < b.paper.size(); ++w, ++n) {
      const PaperWindowStatistics& p = b.paper[w];
      rows += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", k, p.end_s, p.temp_nut_mean,
                          p.temp_motor_mean, p.temp_nut_slope, p.temp_motor_slope, p.sd_x, p.sd_y,
                          p.sd_z, p.lpi, p.fi, fmt::join(b.hybrid[w], ","));
    }
  }
  write_file_atomically(path, out + rows + end_line(n, rows));
}

namespace {

// One number of a cache file, or an error naming the file.
double cache_number(const std::string& path, std::string_view text) {
  if (const std::optional<double> v = parse_whole_number(text)) return *v;
  throw InputError(fmt::format("{}: '{}' is not a number (a damaged cache)", path, text));
}

// The cache's '#' lines up to its column header: condition, length, hybrid names, branches.
// False when the file was written for another configuration (its key differs).
bool read_cache_header(std::istream& in, const std::string& path, const std::string& key,
                       ConditionData& d) {
  std::string line;
  std::vector<std::string_view> parts;
  bool key_ok = false;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    const auto value = [&](const char* tag) -> std::optional<std::string> {
      const std::string prefix = std::string("# ") + tag + ": ";
      if (line.rfind(prefix, 0) != 0) return std::nullopt;
      return line.substr(prefix.size());
    };
    if (auto v = value("key")) key_ok = *v == key;
    if (auto v = value("stand")) d.stand = *v;
    if (auto v = value("condition")) d.condition = parse_scenario(*v + "-nominal").condition;
    if (auto v = value("seconds")) d.seconds = cache_number(path, *v);
    if (auto v = value("hybrid"); v && !v->empty()) {
      split_text(*v, ',', parts);
      d.hybrid_names.assign(parts.begin(), parts.end());
    }
    if (auto v = value("branch")) {
      split_text(*v, ',', parts);
      if (parts.size() != 5) throw InputError(fmt::format("{}: damaged branch line", path));
      d.branches.push_back({std::string(parts[1]),
                            std::string(parts[2]),
                            parts[3] == "-" ? "" : std::string(parts[3]),
                            cache_number(path, parts[4]),
                            {},
                            {}});
    }
  }
  return key_ok;
}

// The window rows after the header, each into its branch.
void read_cache_rows(std::istream& in, const std::string& path, ConditionData& d) {
  const std::size_t columns = 11 + d.hybrid_names.size();
  std::string line, text;
  std::vector<std::string_view> p;
  std::size_t rows = 0;
  bool ended = false;
  for (std::size_t row = 1; std::getline(in, line); ++row) {
    if (line.starts_with("# end: ")) {
      if (line + "\n" != end_line(rows, text) || std::getline(in, line))
        throw InputError(
            fmt::format("{}: its rows do not match its end line (a damaged cache)", path));
      ended = true;
      break;
    }
    text += line + "\n";
    ++rows;
    // a row without hybrid inputs was written with a trailing comma
    split_text(std::string_view(line).substr(0, line.size() - (line.ends_with(',') ? 1 : 0)), ',',
               p);
    if (p.size() != columns)
      throw InputError(fmt::format("{}: row {} has {} columns, expected {} (a damaged cache)", path,
                                   row, p.size(), columns));
    const auto k = static_cast<std::size_t>(cache_number(path, p[0]));
    if (k >= d.branches.size()) throw InputError(fmt::format("{}: unknown branch {}", path, k));
    PaperWindowStatistics s;
    double* fields[] = {&s.end_s,
                        &s.temp_nut_mean,
                        &s.temp_motor_mean,
                        &s.temp_nut_slope,
                        &s.temp_motor_slope,
                        &s.sd_x,
                        &s.sd_y,
                        &s.sd_z,
                        &s.lpi,
                        &s.fi};
    for (std::size_t f = 0; f < 10; ++f) *fields[f] = cache_number(path, p[f + 1]);
    std::vector<double> h;
    for (std::size_t f = 11; f < columns; ++f) h.push_back(cache_number(path, p[f]));
    d.branches[k].paper.push_back(s);
    d.branches[k].hybrid.push_back(std::move(h));
  }
  if (!ended)
    throw InputError(fmt::format(
        "{}: no end line after {} rows: the cache was cut short (a damaged cache)", path, rows));
}

}  // namespace

std::optional<ConditionData> read_condition_cache(const std::string& path, const std::string& key,
                                                  const std::vector<std::string>& wanted) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  ConditionData d;
  if (!read_cache_header(in, path, key, d)) return std::nullopt;  // another configuration's data
  read_cache_rows(in, path, d);
  std::vector<BranchWindows> kept;
  for (const std::string& name : wanted) {
    auto it = std::find_if(d.branches.begin(), d.branches.end(),
                           [&](const BranchWindows& b) { return b.name == name; });
    if (it == d.branches.end()) return std::nullopt;  // generated for fewer sweep points
    kept.push_back(std::move(*it));
  }
  d.branches = std::move(kept);
  return d;
}

}  // namespace emadiag
