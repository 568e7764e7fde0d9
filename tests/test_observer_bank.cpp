// The observer bank on simulated scenarios: it names the faulty sensor, or the screw for a
// component fault, and stays silent on a nominal run. Runs are shortened to 60 s (calibration in
// the first 40 s, fault from 45 s) and streamed from the simulator into the bank.
#include <gtest/gtest.h>

#include "datasets/scenarios.h"
#include "observers/fault_signature.h"
#include "observers/observer_bank.h"
#include "observers/redundant_sensors.h"

namespace emadiag {
namespace {

ObserverBankResult run_bank(const std::string& scenario,
                            const std::vector<std::string>& extra_faults = {},
                            const std::vector<std::string>& drop_channels = {}) {
  Scenario s = parse_scenario(scenario);
  s.duration_s = 60.0;
  s.onset_s = 45.0;
  std::vector<SensorFaultSpec> extra;
  for (const std::string& f : extra_faults) extra.push_back(parse_sensor_fault(f, s.onset_s));
  const TestStandConfig c = scenario_config(s, 3, {}, extra);
  ObserverBank bank{EmaModel()};
  if (drop_channels.empty()) {
    simulate_test_stand(c, bank);
    return bank.result();
  }
  // A recording without some channels: filter them out on the way in.
  class Filter : public RecordingSink {
   public:
    Filter(RecordingSink& to, std::vector<std::string> drop) : to_(to), drop_(std::move(drop)) {}
    void begin(const Metadata& m, const std::vector<RateGroupLayout>& groups) override {
      std::vector<RateGroupLayout> kept = groups;
      keep_.assign(groups.size(), {});
      for (std::size_t g = 0; g < groups.size(); ++g) {
        kept[g].names.clear();
        kept[g].si_units.clear();
        for (std::size_t k = 0; k < groups[g].names.size(); ++k) {
          if (std::count(drop_.begin(), drop_.end(), groups[g].names[k])) continue;
          keep_[g].push_back(k);
          kept[g].names.push_back(groups[g].names[k]);
          kept[g].si_units.push_back(groups[g].si_units[k]);
        }
      }
      to_.begin(m, kept);
    }
    void write(std::size_t g, const std::vector<std::span<const double>>& c) override {
      std::vector<std::span<const double>> kept;
      for (std::size_t k : keep_[g]) kept.push_back(c[k]);
      to_.write(g, kept);
    }
    void end() override { to_.end(); }

   private:
    RecordingSink& to_;
    std::vector<std::string> drop_;
    std::vector<std::vector<std::size_t>> keep_;
  } filter(bank, drop_channels);
  simulate_test_stand(c, filter);
  return bank.result();
}

void expect_points_to(const ObserverBankResult& r, const std::string& expected, double onset) {
  EXPECT_EQ(r.decision.points_to, expected);
  ASSERT_FALSE(r.alarms.empty());
  for (const ResidualAlarm& a : r.alarms)
    EXPECT_GT(a.first_alarm_s, onset) << a.residual << " before the onset";
  EXPECT_EQ(r.alarms.front().points_to, expected);
}

TEST(ObserverBank, NominalRunRaisesNoAlarm) {
  for (const char* s : {"sine-constant-high-nominal", "triangle-spring-low-nominal"}) {
    const ObserverBankResult r = run_bank(s);
    EXPECT_TRUE(r.alarms.empty()) << s << ": "
                                  << (r.alarms.empty() ? "" : r.alarms.front().residual);
    EXPECT_EQ(r.decision.points_to, "");
    EXPECT_TRUE(r.disabled.empty());
    EXPECT_EQ(r.residuals.size(), 12u);
  }
}

TEST(ObserverBank, PapersSensorFaultsNameTheSensor) {
  expect_points_to(run_bank("sine-spring-high-tc_drift"), "temp_nut", 45.0);
  expect_points_to(run_bank("triangle-constant-low-tc_bias"), "temp_nut", 45.0);
  expect_points_to(run_bank("sine-constant-low-accel_z_scaling"), "accel_z", 45.0);
  expect_points_to(run_bank("triangle-spring-high-accel_x_dead"), "accel_x", 45.0);
}

TEST(ObserverBank, BiasOnLvdtCurrentAndLoadCellNamesTheSensor) {
  expect_points_to(run_bank("sine-constant-high-nominal", {"bias:position:1:mm"}), "position",
                   45.0);
  expect_points_to(run_bank("triangle-spring-low-nominal", {"bias:current:0.5:A"}), "current",
                   45.0);
  expect_points_to(run_bank("sine-constant-high-nominal", {"bias:load:100:lbf"}), "load", 45.0);
}

TEST(ObserverBank, BallJamAndSpallPointToTheScrewThroughTorqueParity) {
  const ObserverBankResult jam = run_bank("sine-constant-high-ball_jam");
  expect_points_to(jam, "screw", 45.0);
  bool torque = false;
  for (const ResidualAlarm& a : jam.alarms) torque = torque || a.residual == "torque_gain";
  EXPECT_TRUE(torque) << "a jam must move the torque/force parity";
  expect_points_to(run_bank("triangle-spring-low-spall"), "screw", 45.0);
}

TEST(ObserverBank, MissingChannelDisablesOnlyItsResiduals) {
  const ObserverBankResult r = run_bank("sine-spring-high-tc_drift", {}, {"load", "phase_a"});
  ASSERT_EQ(r.disabled.size(), 3u);  // current (phase_a), torque (load), thermal_nut (load)
  std::string all;
  for (const std::string& m : r.disabled) all += m + "\n";
  EXPECT_NE(all.find("current disabled: channel(s) phase_a absent"), std::string::npos) << all;
  EXPECT_NE(all.find("torque_bias, torque_gain disabled: channel(s) load absent"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("thermal_nut disabled: channel(s) load absent"), std::string::npos) << all;
  EXPECT_EQ(r.residuals.size(), 8u);  // the others still run
  EXPECT_TRUE(r.alarms.empty());      // and the drift's residual is the one that went
}

// Each residual's needs (ResidualNeeds) as "cannot show": a 500 Hz recording has every channel
// but the torque balance (1 kHz) and the accelerometers (10 kHz) off, with the rate and why; a
// speed derived from the rod turns the kinematic parity off; 3 kHz and 24 kHz keep all on.
TEST(ObserverBank, AResidualBelowTheRateItNeedsIsDisabledWithTheReason) {
  const std::vector<std::string> slow{"position_cmd", "position",   "velocity", "current",
                                      "load",         "temp_motor", "temp_nut"};
  const std::vector<std::string> fast{"phase_a", "phase_b", "phase_c",  "accel_x",
                                      "accel_y", "accel_z", "accel_nut"};
  const auto disabled = [&](double slow_hz, double fast_hz, const Metadata& m) {
    ObserverBank bank{EmaModel()};
    bank.begin(m, {{"slow", slow_hz, slow, std::vector<std::string>(slow.size(), "")},
                   {"fast", fast_hz, fast, std::vector<std::string>(fast.size(), "")}});
    std::string all;
    for (const std::string& d : bank.result().disabled) all += d + "\n";
    return std::pair{bank.result().disabled.size(), all};
  };
  EXPECT_EQ(disabled(3000, 24000, {}).first, 0u) << disabled(3000, 24000, {}).second;
  const auto [n, text] = disabled(500, 4000, {});
  EXPECT_EQ(n, 2u) << text;
  EXPECT_NE(text.find("torque_bias, torque_gain disabled: its channels are at 500 Hz, and it needs "
                      "1000 Hz or faster"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("accel_common disabled: its channels are at 4000 Hz, and it needs 10000 Hz"),
            std::string::npos)
      << text;
  Metadata derived;
  derived.set("velocity_derived_from", "position");
  const auto [nd, text_d] = disabled(3000, 24000, derived);
  EXPECT_EQ(nd, 1u) << text_d;
  EXPECT_NE(text_d.find("kinematic disabled: the speed was derived from the rod (position)"),
            std::string::npos)
      << text_d;
}

TEST(ObserverBank, ResidualFeaturesPerWindow) {
  const ObserverBankResult r = run_bank("sine-constant-low-accel_x_dead");
  ASSERT_EQ(r.window_end_s.size(), 119u);  // 1 s windows every 0.5 s over 60 s
  EXPECT_DOUBLE_EQ(r.window_end_s.front(), 1.0);
  const auto k = static_cast<std::size_t>(
      std::find(r.residuals.begin(), r.residuals.end(), "accel_x") - r.residuals.begin());
  const auto& before = r.windows[80][k];  // 40.5 s
  const auto& after = r.windows[100][k];  // 50.5 s
  EXPECT_LT(std::abs(before.mean), 4.0);
  EXPECT_LT(after.mean, -50.0);  // the dead sensor's level collapses
  EXPECT_GT(after.cusum, 100.0);
}

// Against a healthy reference a 13 s recording is checked: the baselines of a 60 s nominal run's
// calibration, then 13 s runs of another seed, nominal and with faults from 3 s.
ObserverBankResult run_against(const std::vector<ResidualBaseline>& reference,
                               const std::string& scenario, std::uint64_t seed, double onset_s) {
  Scenario s = parse_scenario(scenario);
  s.duration_s = 13.0;
  s.onset_s = onset_s;
  ObserverBankOptions options;
  options.reference = reference;
  ObserverBank bank(EmaModel(), options);
  simulate_test_stand(scenario_config(s, seed, {}, {}), bank);
  return bank.result();
}

TEST(ObserverBank, AgainstAHealthyReferenceAShortRecordingIsChecked) {
  Scenario healthy = parse_scenario("sine-spring-low-nominal");
  healthy.duration_s = 60.0;
  ObserverBank calibration{EmaModel()};
  simulate_test_stand(scenario_config(healthy, 3, {}, {}), calibration);
  const std::vector<ResidualBaseline> reference = calibration.result().baselines;
  ASSERT_EQ(reference.size(), 12u);
  for (std::uint64_t seed : {7, 8}) {
    const ObserverBankResult nominal = run_against(reference, "sine-spring-low-nominal", seed, 3);
    EXPECT_TRUE(nominal.alarms.empty()) << nominal.alarms.front().residual;
    EXPECT_DOUBLE_EQ(nominal.calibration_end_s, 2.0);
    EXPECT_EQ(nominal.window_end_s.size(), 25u);  // 1 s windows every 0.5 s over 13 s
    // The accelerometers learn their baseline from the recording itself: not run.
    ASSERT_EQ(nominal.disabled.size(), 1u);
    EXPECT_NE(nominal.disabled.front().find("accel_x, accel_y"), std::string::npos);
    EXPECT_EQ(nominal.residuals.size(), 7u);
  }
  expect_points_to(run_against(reference, "sine-spring-low-tc_bias", 7, 3.0), "temp_nut", 3.0);
  const ObserverBankResult jam = run_against(reference, "sine-spring-low-ball_jam", 7, 3.0);
  ASSERT_FALSE(jam.alarms.empty());
  EXPECT_LT(jam.alarms.front().first_alarm_s, 4.5);
  EXPECT_EQ(jam.alarms.front().residual.substr(0, 6), "torque");
  // A residual the reference lacks is not tested, and said.
  std::vector<ResidualBaseline> partial(reference.begin() + 1, reference.end());
  const ObserverBankResult missing = run_against(partial, "sine-spring-low-nominal", 7, 3.0);
  bool said = false;
  for (const std::string& d : missing.disabled)
    said |= d == reference.front().residual + " not tested: the reference has no baseline for it";
  EXPECT_TRUE(said);
}

TEST(FaultSignature, DecisionRules) {
  const auto& sig = ema_fault_signatures();
  EXPECT_EQ(isolate({}, sig).points_to, "");
  EXPECT_EQ(isolate({"thermal_nut"}, sig).points_to, "temp_nut");
  EXPECT_EQ(isolate({"thermal_nut", "torque_gain", "accel_common"}, sig).points_to, "screw");
  EXPECT_EQ(isolate({"accel_common"}, sig).points_to, "screw");
  EXPECT_EQ(isolate({"kinematic"}, sig).points_to, "velocity");
  EXPECT_EQ(isolate({"kinematic", "tracking"}, sig).points_to, "position");
  EXPECT_EQ(isolate({"torque_bias"}, sig).points_to, "load");
  EXPECT_EQ(isolate({"current", "torque_bias"}, sig).points_to, "current");
  EXPECT_EQ(isolate({"tracking", "accel_x"}, sig).points_to, "unknown");
  // Dominance: a spall moves every axis (accel_common) far more than the nut's share.
  EXPECT_EQ(isolate({"accel_common", "accel_nut"}, sig).points_to, "accel_nut");
  EXPECT_EQ(isolate({"accel_common", "accel_nut"}, sig, "accel_common").points_to, "screw");
  EXPECT_EQ(isolate({"accel_common", "accel_nut"}, sig, "accel_nut").points_to, "accel_nut");
}

TEST(RedundantSensors, DedicatedAndGeneralizedSchemesIsolateOneFault) {
  const std::vector<double> y{0.01, -0.02, 0.9, 0.0};  // sensor 2 reads high
  EXPECT_EQ(isolate_generalized(generalized_residuals(y), 0.3), 2);
  EXPECT_EQ(isolate_dedicated(dedicated_residuals(y), 0.3), 2);
  const std::vector<double> clean{0.01, -0.02, 0.03, 0.0};
  EXPECT_EQ(isolate_generalized(generalized_residuals(clean), 0.3), -1);
  EXPECT_EQ(isolate_dedicated(dedicated_residuals(clean), 0.3), -1);
  EXPECT_NEAR(generalized_residuals(y)[2], 0.9, 1e-12);  // the others' median is 0
}

}  // namespace
}  // namespace emadiag
