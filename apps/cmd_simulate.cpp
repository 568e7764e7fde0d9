// emadiag scenarios | simulate --scenario NAME|all [--seconds S] [--seed N] --out DIR
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "apps/commands.h"
#include "datasets/scenarios.h"
#include "lib/error.h"
#include "lib/io/output_directory.h"
#include "lib/model/effects_catalog.h"
#include "lib/parse_number.h"

namespace emadiag::cli {

void add_scenarios(CLI::App& app) {
  app.add_subcommand("scenarios", "list the scenario names (<profile>-<load>-<level>-<fault>)")
      ->callback([]() {
        for (const Scenario& s : scenario_catalog()) fmt::print("{}\n", s.name());
      });
}

namespace {

struct SimulateOptions {
  std::string scenario, out, units = "si", format = "csv";
  double seconds = 0.0, onset = -1.0;
  std::uint64_t seed = 1;
  int threads = 1;
  bool cold_start = false;
  double rate_hz = 3000.0;
  std::string load_step;
  std::vector<std::string> truth_effects, sensor_faults;
};

// The stand's step and the slow channels' decimation for --rate (datasets/test_stand.h): whole
// kHz, since the files are named by them (NAME.10k.csv).
StandRates stand_rates(double rate_hz) {
  if (!(rate_hz >= 1000.0 && rate_hz <= 12000.0) || std::fmod(rate_hz, 1000.0) != 0.0)
    throw UsageError(fmt::format(
        "--rate {}: expected a whole number of kHz from 1000 to 12000 Hz (e.g. 1000, 3000, 10000)",
        rate_hz));
  return stand_rates_for(rate_hz);
}

// --load-step SECONDS:FACTOR (empty: none); the run length is checked per scenario.
std::optional<LoadStep> parse_load_step(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const std::string_view all = text;
  const auto colon = all.find(':');
  const std::optional<double> time_s =
      colon == std::string_view::npos ? std::nullopt : parse_whole_number(all.substr(0, colon));
  const std::optional<double> factor =
      colon == std::string_view::npos ? std::nullopt : parse_whole_number(all.substr(colon + 1));
  if (!time_s || !factor || !(*time_s > 0.0) || !(*factor > 0.0 && *factor <= 4.0))
    throw UsageError(fmt::format(
        "--load-step '{}': expected SECONDS:FACTOR, a time after the start and a factor on the "
        "load in (0, 4], e.g. 60:0.25",
        text));
  return LoadStep{*time_s, *factor};
}

bool paper_units(const std::string& units) {
  if (units == "si") return false;
  if (units == "paper") return true;
  throw UsageError(fmt::format("--units '{}': expected si or paper", units));
}

// The scenarios --scenario names, with --seconds and --onset applied; an error naming the option
// when the onset or the load step falls after a run's end.
std::vector<Scenario> chosen_scenarios(const SimulateOptions& o,
                                       const std::optional<LoadStep>& load_step) {
  std::vector<Scenario> chosen;
  if (o.scenario == "all" || o.scenario == "faults" || o.scenario == "nominal") {
    for (const Scenario& s : scenario_catalog())
      if (o.scenario == "all" || (s.fault == "nominal") == (o.scenario == "nominal"))
        chosen.push_back(s);
  } else {
    try {
      chosen.push_back(parse_scenario(o.scenario));
    } catch (const InputError& e) {
      throw UsageError(fmt::format("--scenario: {}", e.what()));
    }
  }
  for (Scenario& s : chosen) {
    if (o.seconds > 0.0) {
      s.duration_s = o.seconds;
      s.onset_s = o.seconds / 2.0;
    }
    if (o.onset >= 0.0) s.onset_s = o.onset;
    if (s.onset_s > s.duration_s)
      throw UsageError(
          fmt::format("--onset {} is after the end of the run ({} s)", s.onset_s, s.duration_s));
    if (load_step && load_step->time_s >= s.duration_s)
      throw UsageError(
          fmt::format("--load-step '{}': the step at {} s is after the end of the run ({} s)",
                      o.load_step, load_step->time_s, s.duration_s));
  }
  return chosen;
}

// Simulates each of `chosen` with `make` building its config, --threads at a time, printing one
// line per scenario written; the first failure stops the others and is rethrown.
template <class MakeConfig>
void simulate_all(const std::vector<Scenario>& chosen, const SimulateOptions& o,
                  const std::vector<CsvChannelFormat>& formats, MakeConfig make) {
  std::atomic<std::size_t> next{0};
  std::mutex print;
  std::exception_ptr failure;
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next++;
      if (k >= chosen.size()) return;
      try {
        const auto start = std::chrono::steady_clock::now();
        const TestStandConfig config = make(chosen[k]);
        std::vector<std::string> paths;
        if (o.format == "mat") {
          MatRecordingSink sink(o.out, chosen[k].name(), formats);
          simulate_test_stand(config, sink);
          paths = sink.paths();
        } else {
          CsvRecordingSink sink(o.out, chosen[k].name(), formats);
          simulate_test_stand(config, sink);
          paths = sink.paths();
        }
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::lock_guard lock(print);
        fmt::print("[{}/{}] {} ({:.0f} s simulated in {:.1f} s): {}\n", k + 1, chosen.size(),
                   chosen[k].name(), chosen[k].duration_s, wall, fmt::join(paths, ", "));
        std::fflush(stdout);
      } catch (...) {
        std::lock_guard lock(print);
        if (!failure) failure = std::current_exception();
        next = chosen.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, o.threads); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

void run_simulate(const SimulateOptions& o) {
  const std::optional<LoadStep> load_step = parse_load_step(o.load_step);
  const std::vector<Scenario> chosen = chosen_scenarios(o, load_step);
  // Unknown names fail before any work.
  for (const std::string& e : o.truth_effects) find_effect(e);
  for (const std::string& f : o.sensor_faults) {
    try {
      parse_sensor_fault(f, 0.0);  // every --sensor-fault checked before any work
    } catch (const InputError& e) {
      throw UsageError(fmt::format("--sensor-fault: {}", e.what()));
    }
  }
  const auto formats = test_stand_csv_formats(paper_units(o.units));
  const StandRates rates = stand_rates(o.rate_hz);
  create_output_directory("--out", o.out);
  simulate_all(chosen, o, formats, [&](const Scenario& s) {
    std::vector<SensorFaultSpec> extra;
    for (const std::string& f : o.sensor_faults) extra.push_back(parse_sensor_fault(f, s.onset_s));
    TestStandConfig config = scenario_config(s, o.seed, o.truth_effects, extra);
    config.warm_start = !o.cold_start;
    config.fast_rate_hz = rates.fast_rate_hz;
    config.slow_decimation = rates.slow_decimation;
    config.load_step = load_step;
    return config;
  });
  fmt::print("{} scenario(s) written to {}\n", chosen.size(),
             std::filesystem::absolute(o.out).string());
}

}  // namespace

void add_simulate(CLI::App& app) {
  static SimulateOptions o;
  auto* cmd = app.add_subcommand(
      "simulate", "simulate test-stand recordings (one CSV or MAT-file per rate group)");
  cmd->add_option(
         "--scenario", o.scenario,
         "scenario name (see `emadiag scenarios`), 'all' (56), 'faults' (the 48) or 'nominal' (8)")
      ->required();
  cmd->add_option("--out", o.out, "output directory (DIR/NAME.3k.csv, DIR/NAME.24k.csv)")
      ->required();
  // A day at most: the 24 kHz file alone grows by 8.6 GB an hour, so a typo'd length would fill
  // the disk rather than end.
  cmd->add_option("--seconds", o.seconds,
                  "run length [s] (default 180, at most 86400); the fault starts halfway")
      ->check(CLI::Range(1e-3, 86400.0));
  cmd->add_option("--onset", o.onset, "fault onset [s] (default: halfway, 90 s of 180 s)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o.seed,
                  "study seed (default 1); each scenario derives its own from it");
  cmd->add_option("--threads", o.threads, "scenarios simulated at once (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--truth-effect", o.truth_effects,
                  "catalog effect in the simulated truth (repeatable), e.g. coulomb_friction");
  cmd->add_option(
      "--sensor-fault", o.sensor_faults,
      "extra sensor fault from the onset (repeatable): KIND:CHANNEL[:AMOUNT[:UNIT]], e.g. "
      "drift:temp_nut:0.05:F/s, bias:load:50:lbf, bias:temp_nut:200:%pp, dead:accel_y");
  cmd->add_flag(
      "--cold-start", o.cold_start,
      "start at ambient temperature (default: warmed up, at the condition's steady state)");
  cmd->add_option("--load-step", o.load_step,
                  "SECONDS:FACTOR: from then on the load is FACTOR times the condition's, e.g. "
                  "60:0.25 (with --cold-start, the warm-up that shows the winding resistance's "
                  "temperature coefficient)");
  cmd->add_option("--units", o.units, "column units: si (default) or paper (degF, lbf, in, g)");
  cmd->add_option("--format", o.format,
                  "csv (default; NAME.3k.csv, NAME.24k.csv) or mat (MAT-file v5: "
                  "NAME.3k.mat, NAME.24k.mat, each held in memory until written; doc/formats.md)")
      ->check(CLI::IsMember({"csv", "mat"}));
  cmd->add_option("--rate", o.rate_hz,
                  "sample rate of the slow channels [Hz] (default 3000; whole kHz, 1000-12000); a "
                  "rate that does not divide the stand's 24 kHz step steps the stand at the "
                  "smallest multiple above it (10000: 30 kHz, NAME.30k.csv)");
  cmd->callback([]() { run_simulate(o); });
}

}  // namespace emadiag::cli
