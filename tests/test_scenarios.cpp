#include <gtest/gtest.h>

#include <set>

#include "datasets/scenarios.h"
#include "lib/error.h"
#include "lib/io/recording_csv.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

TEST(Scenarios, CatalogHas48FaultScenariosAnd8NominalRuns) {
  const auto all = scenario_catalog();
  EXPECT_EQ(all.size(), 56u);
  std::set<std::string> names;
  int nominal = 0;
  for (const Scenario& s : all) {
    names.insert(s.name());
    nominal += s.fault == "nominal";
    EXPECT_EQ(s.duration_s, 180.0);
    EXPECT_EQ(s.onset_s, 90.0);
    EXPECT_EQ(parse_scenario(s.name()).name(), s.name());
  }
  EXPECT_EQ(names.size(), 56u);
  EXPECT_EQ(nominal, 8);
  EXPECT_TRUE(names.count("sine-spring-low-ball_jam"));
  EXPECT_TRUE(names.count("triangle-constant-high-accel_x_dead"));
}

TEST(Scenarios, PaperLoadLevels) {
  EXPECT_NEAR(parse_scenario("sine-constant-low-nominal").condition.peak_load_N(),
              900 * 4.4482216152605, 1e-9);
  EXPECT_NEAR(parse_scenario("sine-spring-high-nominal").condition.peak_load_N(),
              1725 * 4.4482216152605, 1e-9);
}

TEST(Scenarios, BadNamesSayWhatIsWrong) {
  auto message = [](const std::string& name) {
    try {
      parse_scenario(name);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("square-spring-low-spall").find("profile 'square'"), std::string::npos);
  EXPECT_NE(message("sine-hydraulic-low-spall").find("load 'hydraulic'"), std::string::npos);
  EXPECT_NE(message("sine-spring-medium-spall").find("level 'medium'"), std::string::npos);
  EXPECT_NE(message("sine-spring-low-gremlins").find("fault 'gremlins'"), std::string::npos);
  EXPECT_NE(message("sine").find("<profile>-<load>-<level>-<fault>"), std::string::npos);
}

TEST(Scenarios, LabelsInTheMetadata) {
  const TestStandConfig c = scenario_config(parse_scenario("triangle-spring-high-tc_drift"), 3);
  EXPECT_EQ(*c.metadata.find("class"), "tc_drift");
  EXPECT_EQ(*c.metadata.find("fault_onset_s"), "90");
  EXPECT_EQ(*c.metadata.find("condition"), "triangle-spring-high");
  ASSERT_EQ(c.sensor_faults.size(), 1u);
  EXPECT_FALSE(c.component_fault);
  const TestStandConfig j = scenario_config(parse_scenario("sine-constant-low-ball_jam"), 3);
  EXPECT_TRUE(j.truth.has_effect("ball_jam"));
  EXPECT_EQ(j.component_fault->onset_s, 90.0);
}

std::string simulate_files(const std::string& name, std::uint64_t seed, const testing::TempDir& dir,
                           const std::string& tag) {
  Scenario s = parse_scenario(name);
  s.duration_s = 1.0;
  s.onset_s = 0.5;
  TestStandConfig c = scenario_config(s, seed);
  CsvRecordingSink sink(dir.file(""), tag, test_stand_csv_formats(false));
  simulate_test_stand(c, sink);
  return testing::read_text(sink.paths()[0]) + testing::read_text(sink.paths()[1]);
}

TEST(Scenarios, OneSeedIdenticalFilesTwoSeedsDifferentFiles) {
  testing::TempDir dir("determinism");
  const std::string a = simulate_files("triangle-spring-low-spall", 42, dir, "a");
  const std::string b = simulate_files("triangle-spring-low-spall", 42, dir, "b");
  const std::string c = simulate_files("triangle-spring-low-spall", 43, dir, "c");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Scenarios, SimulatedFilesReadBackWithEveryChannelAtItsRate) {
  testing::TempDir dir("readback");
  Scenario s = parse_scenario("sine-constant-high-accel_x_dead");
  s.duration_s = 1.0;
  s.onset_s = 0.5;
  CsvRecordingSink sink(dir.file(""), "r", test_stand_csv_formats(false));
  simulate_test_stand(scenario_config(s, 1), sink);
  const Recording r = read_recording_csv(sink.paths());
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].sample_rate_hz(), 3000.0);
  EXPECT_EQ(r.groups[1].sample_rate_hz(), 24000.0);
  EXPECT_EQ(r.groups[0].size(), 3000u);
  EXPECT_EQ(r.groups[1].size(), 24000u);
  for (const char* c :
       {"position_cmd", "position", "velocity", "current", "load", "temp_motor", "temp_nut",
        "accel_x", "accel_y", "accel_z", "accel_nut", "phase_a", "phase_b", "phase_c"})
    EXPECT_TRUE(r.has(c)) << c;
  EXPECT_EQ(*r.metadata.find("class"), "accel_x_dead");
  const auto& ax = r.channel("accel_x").samples;
  EXPECT_NE(ax[11999], 0.0);
  for (std::size_t k = 12000; k < ax.size(); ++k) ASSERT_EQ(ax[k], 0.0);
}

// The load cylinder's level changes at the step: the peak load over a command period after it is
// `factor` times the peak before, for a constant and a spring load (the load cell's noise is
// 20 N, a quarter percent of these peaks).
TEST(Scenarios, ALoadStepScalesTheLoadFromItsTime) {
  for (const char* name : {"sine-constant-high-nominal", "sine-spring-high-nominal"}) {
    Scenario s = parse_scenario(name);
    s.duration_s = 5.0;
    TestStandConfig c = scenario_config(s, 1);
    c.load_step = LoadStep{2.5, 0.4};
    const Recording r = simulate_recording(c);
    const std::vector<double>& load = r.channel("load").samples;
    const auto peak = [&](double from_s, double to_s) {
      double p = 0;
      for (auto k = static_cast<std::size_t>(from_s * 3000); k < to_s * 3000; ++k)
        p = std::max(p, std::abs(load[k]));
      return p;
    };
    const double before = peak(0.5, 2.5), after = peak(3.0, 5.0);
    EXPECT_NEAR(before, s.condition.peak_load_N(), 0.02 * s.condition.peak_load_N()) << name;
    EXPECT_NEAR(after / before, 0.4, 0.01) << name;
    EXPECT_EQ(*r.metadata.find("load_step"), "2.5:0.4") << name;
  }
}

// A slow rate that does not divide the stand's 24 kHz step steps the stand at the smallest
// multiple of it above 24 kHz. The noise-free speed at the instants both rates sample is the same
// continuous trajectory: the two RK4 steps (1/24 and 1/30 ms) differ by their truncation error,
// far under the speed sensor's noise (0.05 rad/s).
TEST(Scenarios, ARateThatDoesNotDivideTheStepStepsAtItsSmallestMultipleAbove) {
  const auto rates = [](double hz) {
    const StandRates r = stand_rates_for(hz);
    return std::pair{r.fast_rate_hz, r.slow_decimation};
  };
  EXPECT_EQ(rates(3000), (std::pair{24000.0, 8}));
  EXPECT_EQ(rates(1000), (std::pair{24000.0, 24}));
  EXPECT_EQ(rates(24000), (std::pair{24000.0, 1}));
  EXPECT_EQ(rates(10000), (std::pair{30000.0, 3}));
  EXPECT_EQ(rates(7000), (std::pair{28000.0, 4}));
  EXPECT_EQ(rates(5000), (std::pair{25000.0, 5}));

  const auto velocity = [](double slow_hz) {
    Scenario s = parse_scenario("sine-spring-high-nominal");
    s.duration_s = 0.5;
    TestStandConfig c = scenario_config(s, 1);
    const StandRates r = stand_rates_for(slow_hz);
    c.fast_rate_hz = r.fast_rate_hz;
    c.slow_decimation = r.slow_decimation;
    c.noise = SensorNoise{0, 0, 0, 0, 0, 0, 0};
    const Recording rec = simulate_recording(c);
    EXPECT_EQ(rec.groups[0].sample_rate_hz(), slow_hz);
    EXPECT_EQ(rec.groups[1].sample_rate_hz(), r.fast_rate_hz);
    EXPECT_EQ(rec.groups[0].size(), static_cast<std::size_t>(0.5 * slow_hz));
    return rec.channel("velocity").samples;
  };
  const std::vector<double> v3 = velocity(3000), v10 = velocity(10000);
  double worst = 0, peak = 0;
  for (std::size_t m = 0; 3 * m < v3.size(); ++m) {  // every millisecond
    worst = std::max(worst, std::abs(v3[3 * m] - v10[10 * m]));
    peak = std::max(peak, std::abs(v3[3 * m]));
  }
  std::printf("10 kHz (30 kHz step) against 3 kHz (24 kHz step): max |dw| %.3g of %.3g rad/s\n",
              worst, peak);
  EXPECT_GT(peak, 10.0);
  EXPECT_LT(worst, 1e-3);
}

}  // namespace
}  // namespace emadiag
