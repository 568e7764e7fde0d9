// Benchmarks of the observers (issue 3): the Kalman step for fixed-size state dimensions, the
// machine's scalar FMA rate to compare it with, and the whole observer bank on a recording.
#include <benchmark/benchmark.h>

#include "datasets/scenarios.h"
#include "observers/kalman_filter.h"
#include "observers/observer_bank.h"

namespace emadiag {
namespace {

// Flops of one predict + update of KalmanFilter<N, P> (multiply and add counted apart).
constexpr double kalman_flops(double n, double p) {
  const double predict = 2 * n * n + 4 * n * n * n + n * n;      // F x; F P F'; + Q
  const double update = 2 * p * n                                // e = y - H x
                        + 2 * p * n * n + 2 * p * p * n + p * p  // S = H P H' + R
                        + p * p * p / 3                          // Cholesky of S
                        + 2 * p * p * n                          // K from two triangular solves
                        + 2 * n * p                              // x += K e
                        + 2 * n * n * p + n                      // I - K H
                        + 4 * n * n * n + 2 * n * p * p + 2 * n * n * p + n * n  // Joseph form
                        + 2 * p * p + 2 * p;                                     // NIS
  return predict + update;
}

template <int N, int P>
void BM_KalmanStep(benchmark::State& state) {
  using KF = KalmanFilter<N, P>;
  typename KF::Matrix F = KF::Matrix::Identity(), Q = 1e-3 * KF::Matrix::Identity();
  F.diagonal(1).setConstant(0.01);
  typename KF::MeasurementMatrix H = KF::MeasurementMatrix::Zero();
  for (int i = 0; i < P; ++i) H(i, 2 * i) = 1.0;
  const typename KF::MeasurementCovariance R = 0.1 * KF::MeasurementCovariance::Identity();
  KF kf(KF::Vector::Zero(), KF::Matrix::Identity());
  typename KF::Measurement y = KF::Measurement::Constant(0.5);
  for (auto _ : state) {
    kf.predict(F, Q);
    kf.update(y, H, R);
    benchmark::DoNotOptimize(kf.x().data());
    y[0] = -y[0];
  }
  state.counters["flops"] = kalman_flops(N, P);
  state.counters["flop_rate"] =
      benchmark::Counter(kalman_flops(N, P) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_KalmanStep<2, 1>);
BENCHMARK(BM_KalmanStep<4, 2>);
BENCHMARK(BM_KalmanStep<6, 3>);

// Scalar multiply-add throughput (x = x m + c; 2 flops): 8 independent chains, enough to hide the
// latency, compiled for the baseline x86-64 target the project builds for (no FMA instruction, so
// a multiply and an add). The KF goal compares its step with flops / this rate.
__attribute__((optimize("no-tree-vectorize", "no-tree-slp-vectorize"))) void scalar_chains(
    double* a) {
  const double m = 0.999999, c = 1e-7;
  for (int k = 0; k < 1000; ++k)
    for (int j = 0; j < 8; ++j) a[j] = a[j] * m + c;
}

void BM_ScalarFma(benchmark::State& state) {
  double a[8] = {1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7};
  for (auto _ : state) {
    scalar_chains(a);
    benchmark::DoNotOptimize(a);
  }
  state.counters["flop_rate"] =
      benchmark::Counter(2.0 * 8000 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScalarFma);

// The whole bank on a recorded 180 s scenario replayed from memory in 0.5 s chunks; with_fast = 0
// replays only the 3 kHz group (the 24 kHz residuals then disable themselves).
void BM_ObserverBank(benchmark::State& state) {
  static const Recording recording = [] {
    MemoryRecordingSink sink;
    simulate_test_stand(scenario_config(parse_scenario("sine-constant-high-ball_jam"), 1), sink);
    return sink.recording();
  }();
  const bool with_fast = state.range(0) != 0;
  std::vector<RateGroupLayout> layouts;
  for (std::size_t g = 0; g < (with_fast ? 2u : 1u); ++g) {
    RateGroupLayout l{"", recording.groups[g].sample_rate_hz(), {}, {}};
    for (const Channel& c : recording.groups[g].channels())
      l.names.push_back(c.name), l.si_units.push_back(c.unit);
    layouts.push_back(l);
  }
  const EmaModel model;
  for (auto _ : state) {
    ObserverBank bank(model);
    bank.begin(Metadata(), layouts);
    for (std::size_t start = 0; start < recording.groups[0].size(); start += 1500)
      for (std::size_t g = 0; g < layouts.size(); ++g) {
        const std::size_t per = g == 0 ? 1500 : 12000, from = g == 0 ? start : start * 8;
        std::vector<std::span<const double>> cols;
        for (const Channel& c : recording.groups[g].channels())
          cols.emplace_back(c.samples.data() + from, std::min(per, c.samples.size() - from));
        bank.write(g, cols);
      }
    bank.end();
    benchmark::DoNotOptimize(bank.result().windows.size());
  }
  const double slow_samples = static_cast<double>(recording.groups[0].size());
  state.counters["slow_samples_per_s"] =
      benchmark::Counter(slow_samples * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["x_real_time"] =
      benchmark::Counter(180.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObserverBank)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace emadiag

BENCHMARK_MAIN();
