// Benchmarks of the test-stand simulator (issue: foundation). Not tests: run by hand or by
// scripts/bench.sh; figures go to doc/performance.md.
#include <benchmark/benchmark.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "datasets/foreign_stand_run.h"
#include "datasets/scenarios.h"
#include "datasets/test_stand.h"
#include "lib/io/recording_sink.h"

namespace emadiag {
namespace {

class NullSink : public RecordingSink {
 public:
  void begin(const Metadata&, const std::vector<RateGroupLayout>&) override {}
  void write(std::size_t, const std::vector<std::span<const double>>& c) override {
    benchmark::DoNotOptimize(c.front().data());
  }
  void end() override {}
};

// One scenario, every channel, simulated into a sink that keeps nothing.
void BM_SimulateScenario(benchmark::State& state) {
  Scenario s = parse_scenario("sine-constant-high-spall");
  s.duration_s = static_cast<double>(state.range(0));
  s.onset_s = s.duration_s / 2;
  const TestStandConfig c = scenario_config(s, 1);
  for (auto _ : state) {
    NullSink sink;
    benchmark::DoNotOptimize(simulate_test_stand(c, sink));
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(s.duration_s * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateScenario)->Arg(180)->Unit(benchmark::kSecond)->Iterations(1);

// The same scenario on the foreign stand (datasets/foreign_stand_run.h): Heun at 48 kHz, its
// 24 kHz accelerometers and phase currents, into a sink that keeps nothing.
void BM_SimulateForeignScenario(benchmark::State& state) {
  Scenario s = parse_scenario("sine-constant-high-spall");
  s.duration_s = static_cast<double>(state.range(0));
  s.onset_s = s.duration_s / 2;
  for (auto _ : state) {
    NullSink sink;
    simulate_foreign_scenario("reference", s, 1, sink);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(s.duration_s * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateForeignScenario)->Arg(180)->Unit(benchmark::kSecond)->Iterations(1);

// The same, written to CSV (both rate groups, formatted as `emadiag simulate` writes them).
void BM_SimulateScenarioToCsv(benchmark::State& state) {
  Scenario s = parse_scenario("sine-constant-high-spall");
  s.duration_s = static_cast<double>(state.range(0));
  s.onset_s = s.duration_s / 2;
  const TestStandConfig c = scenario_config(s, 1);
  const auto dir = std::filesystem::temp_directory_path() / "emadiag-bench-sim";
  std::filesystem::create_directories(dir);
  for (auto _ : state) {
    CsvRecordingSink sink(dir.string(), "bench", test_stand_csv_formats(false));
    benchmark::DoNotOptimize(simulate_test_stand(c, sink));
  }
  std::filesystem::remove_all(dir);
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(s.duration_s * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateScenarioToCsv)->Arg(180)->Unit(benchmark::kSecond)->Iterations(1);

// The 48 fault scenarios of the catalog, 180 s each, on `threads` threads, into null sinks.
void BM_AllFaultScenarios(benchmark::State& state) {
  std::vector<Scenario> faults;
  for (const Scenario& s : scenario_catalog())
    if (s.fault != "nominal") faults.push_back(s);
  const auto threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&] {
        for (std::size_t k; (k = next++) < faults.size();) {
          NullSink sink;
          simulate_test_stand(scenario_config(faults[k], 1), sink);
        }
      });
    for (auto& t : pool) t.join();
  }
  state.counters["scenarios"] = static_cast<double>(faults.size());
}
BENCHMARK(BM_AllFaultScenarios)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace emadiag

BENCHMARK_MAIN();
