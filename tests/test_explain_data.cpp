// explain on the data a user brings: a step in one sensor, a warm-up, other rates and units, an
// actuator far from our defaults, and a back-driven efficiency that rests on the power flow's
// switch alone.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "datasets/scenarios.h"
#include "datasets/sensor_faults.h"
#include "estimation/kinematic_parity.h"
#include "lib/io/recording_csv.h"
#include "lib/io/recording_sink.h"
#include "test_helpers.h"
#include "workbench/explain.h"
#include "workbench/model_ledger.h"
#include "workbench/parameter_change.h"
#include "workbench/workbench_report.h"
#include "workbench_recordings.h"

namespace emadiag {
namespace {

using testing::candidate;
using testing::hidden;
using testing::simulated;

// 60 s of sine-constant-high from a cold stand, the load halved at 40 s (to the papers' low
// level): the winding warms by about 4 K while its mean i^2 is high, then its heating drops
// fourfold. The model's own thermal parameters cannot follow both (at one steady current the
// coefficient is another resistance and thermal resistance, doc/workbench.md), the temperature
// coefficient can: it is named (dBIC +174 when this was written). The same warm-up with the RTD
// drifting instead is a sensor fault on temp_motor: the coefficient's refit takes part of the
// ramp (cost 10012), but the sensor's ramp refitted with the thermal model takes more (15225).
Recording warm_up(const std::vector<std::string>& effects, std::vector<SensorFaultSpec> faults) {
  const Scenario s = parse_scenario("sine-constant-high-nominal");
  TestStandConfig c = scenario_config({s.condition, "nominal", 60.0, 30.0}, 1, effects, faults);
  c.warm_start = false;
  c.load_step = LoadStep{40.0, 0.5};
  return simulate_recording(c);
}

TEST(Explain, AWarmUpWithALoadStepShowsTheWindingTemperatureCoefficient) {
  const Explanation x =
      explain_residual(EmaModel(), {warm_up({"winding_resistance_temperature"}, {})});
  EXPECT_EQ(x.missing_effect, std::optional<std::string>("winding_resistance_temperature"))
      << x.verdict;
  EXPECT_FALSE(x.sensor_fault_channel.has_value()) << x.verdict;
  ASSERT_FALSE(x.candidates.empty());
  EXPECT_GT(x.candidates[0].delta_bic, 50.0);

  SensorFaultSpec drift;
  drift.kind = SensorFaultKind::kDrift;
  drift.channel = "temp_motor";
  drift.onset_s = 20.0;
  drift.amount = 0.01;  // K/s: 0.4 K by the end, against the warm-up's ~5 K
  const Explanation y = explain_residual(EmaModel(), {warm_up({}, {drift})});
  EXPECT_FALSE(y.missing_effect.has_value()) << y.verdict;
  ASSERT_TRUE(y.sensor_fault_channel.has_value()) << y.verdict;
  EXPECT_EQ(*y.sensor_fault_channel, "temp_motor");
  // the coefficient's refit did take part of the ramp: it is the drift's own refit that wins
  ASSERT_FALSE(y.candidates.empty());
  EXPECT_EQ(y.candidates[0].effect, "winding_resistance_temperature");
  EXPECT_GT(y.candidates[0].delta_bic, 1000.0);
}

// Recordings from elsewhere: the same run written in the papers' units (lbf, in, degF) and at 6 kHz
// instead of 3 kHz, through the CSV reader; explain names the same hidden effect.
Recording from_csv(int slow_decimation, bool paper_units, const std::string& tag,
                   const std::vector<std::string>& effects = {"cogging_torque"},
                   const std::string& condition = "sine-spring-high", std::uint64_t seed = 1) {
  const Scenario s = parse_scenario(condition + "-nominal");
  TestStandConfig c = scenario_config({s.condition, "nominal", 10.0, 5.0}, seed, effects);
  c.slow_decimation = slow_decimation;
  testing::TempDir dir(tag);
  CsvRecordingSink sink(dir.file(""), tag, test_stand_csv_formats(paper_units));
  simulate_test_stand(c, sink);
  return read_recording_csv({sink.paths()[0]});  // the 3 kHz-class group alone
}

// A torque's share of the one-step error goes as h^2, so at 12 kHz a true cogging torque held out
// one step ahead gains about a sixteenth of what it gains at 3 kHz (+0.5 to +0.6 % on the spans
// without the start from rest, against the 1 % asked at 3 kHz). The threshold falls with the
// rate (ExplainOptions::one_step_gain_rate_hz) and the torque is named; held at the 3 kHz
// threshold it is refused.
TEST(Explain, AtTwelveKilohertzTheOneStepHeldOutThresholdFallsWithTheRate) {
  const Recording r = from_csv(2, false, "wb-12k-cogging");
  const Explanation x = explain_residual(EmaModel(), {r});
  ASSERT_EQ(x.missing_effect.value_or("none"), "cogging_torque") << x.verdict;
  std::vector<double> gains = candidate(x, "cogging_torque")->held_out_gains;
  ASSERT_EQ(gains.size(), 4u);
  std::sort(gains.begin(), gains.end());
  const double median = 0.5 * (gains[1] + gains[2]);
  EXPECT_LT(median, 0.01);
  EXPECT_GT(median, 0.01 / 16.0);
  ExplainOptions unscaled;
  unscaled.one_step_gain_rate_hz = 12000.0;  // 1 % at 12 kHz
  const Explanation y = explain_residual(EmaModel(), {r}, unscaled);
  EXPECT_FALSE(y.missing_effect.has_value()) << y.verdict;
  EXPECT_NE(y.verdict.find("by 1 % or more"), std::string::npos) << y.verdict;
}

// At 1 kHz the start from rest misses by about 97 sigma in its one step (the current jumps within
// the first sample, which the first step reads with its own clamped stencil). It is now one of the
// steps the samples do not resolve: neither the base model's refit nor a candidate is credited
// with it (on nominal sine-spring-high at 1 kHz the base refit had been said to remove 46 % of the
// residual, mostly there, and efficiency asymmetry had been named at dBIC +30, half of it there).
TEST(Explain, AtOneKilohertzTheStartFromRestIsAnUnresolvedStep) {
  const Recording r = from_csv(24, false, "wb-1k-nominal", {});
  const std::vector<std::vector<double>> times = unresolved_input_times({r});
  ASSERT_FALSE(times.at(0).empty());
  EXPECT_EQ(times[0].front(), 0.0);
  const Explanation x = explain_residual(EmaModel(), {r});
  EXPECT_FALSE(x.missing_effect) << x.verdict;
  EXPECT_EQ(x.verdict.find("Identify the model"), std::string::npos) << x.verdict;
}

// A refit's cost drop, split between the steps the samples resolve and those they do not, is
// compared row by row between two fits: both weighted as the refits were, from the start model's
// K_t and J. With each fit's own weights, a refitted inertia rescaled every speed row at 1 kHz,
// the split credited efficiency asymmetry or Stribeck friction with gains on resolved rows that
// were not there, and nominal sine-spring-low (seed 2) had Stribeck friction named at dBIC +43.
TEST(Explain, AtOneKilohertzRefitsAreComparedInOneWeighting) {
  const Recording r = from_csv(24, false, "wb-1k-ssl2", {}, "sine-spring-low", 2);
  const Explanation x = explain_residual(EmaModel(), {r});
  EXPECT_FALSE(x.missing_effect) << x.verdict;
  EmaModel heavier;
  heavier.parameters().set_value("inertia_kg_m2", 2.0 * heavier.parameter("inertia_kg_m2"));
  const EmaModel start;
  const double own = evaluate_model_fit(heavier, {r}, {}).sigma.at("velocity");
  const double from_start = evaluate_model_fit(heavier, {r}, {}, {}, &start).sigma.at("velocity");
  EXPECT_DOUBLE_EQ(from_start, evaluate_model_fit(start, {r}, {}).sigma.at("velocity"));
  EXPECT_LT(own, 0.95 * from_start);  // (h K_t sigma_i / J)^2 is a large share of it at 1 kHz
}

// A candidate with a shape parameter is refitted at every point of its shape grid. With Stribeck
// friction in the truth (5 rad/s) under a constant load at 1 kHz, the screen preferred 1 rad/s,
// whose refit (dBIC +231) lost to Coulomb friction's (+283), which was named; at 5 rad/s it
// gains +497.
TEST(Explain, AtOneKilohertzEveryShapeOfTheGridIsRefitted) {
  const Recording r = from_csv(24, false, "wb-1k-str", {"stribeck_friction"}, "sine-constant-low");
  const Explanation x = explain_residual(EmaModel(), {r});
  ASSERT_EQ(x.missing_effect, std::optional<std::string>("stribeck_friction")) << x.verdict;
  const auto dbic = [&](const std::string& effect) {
    for (const CandidateEffect& c : x.candidates)
      if (c.effect == effect) return c.delta_bic;
    return -1e300;
  };
  EXPECT_GT(dbic("stribeck_friction"), dbic("coulomb_friction") + 100.0) << x.verdict;
}

TEST(Explain, OtherUnitsAndRatesGiveTheSameAnswer) {
  const Comparison si = compare_model(EmaModel(), {from_csv(8, false, "wb-si")});
  const Comparison paper = compare_model(EmaModel(), {from_csv(8, true, "wb-paper")});
  ASSERT_EQ(si.channels.size(), paper.channels.size());
  for (std::size_t k = 0; k < si.channels.size(); ++k) {
    EXPECT_EQ(si.channels[k].unit, paper.channels[k].unit);  // reported in SI either way
    // the written decimals differ (about 1/50 of each sensor's noise): fits agree to 0.2 points
    EXPECT_NEAR(si.channels[k].fit_percent, paper.channels[k].fit_percent, 0.2)
        << si.channels[k].channel;
  }
  const Explanation fast = explain_residual(EmaModel(), {from_csv(4, true, "wb-6k")});
  ASSERT_TRUE(fast.missing_effect.has_value()) << fast.verdict;
  EXPECT_EQ(*fast.missing_effect, "cogging_torque") << fast.verdict;
}

// The play read from the papers' units (position in inches) at 1 and 6 kHz: the kinematic parity
// works on the SI the reader converts to, at any rate.
TEST(Explain, BacklashInOtherUnitsAndRates) {
  for (int decimation : {24, 4}) {
    const Recording r =
        from_csv(decimation, true, "wb-bl" + std::to_string(decimation), {"backlash"});
    const Explanation x = explain_residual(EmaModel(), {r});
    EXPECT_EQ(x.missing_effect, std::optional<std::string>("backlash")) << x.verdict;
    EXPECT_EQ(x.verdict.find("Caution: at"), std::string::npos) << x.verdict;  // even at 1 kHz
    const KinematicParity p = kinematic_parity({r}, 0.00508, std::nullopt);
    EXPECT_NEAR(p.gap_m, 2e-5, 0.03 * 2e-5) << decimation;
  }
}

// At 1 kHz a named effect is a candidate, and the verdict says so; backlash, tested on the
// kinematic parity, carries no such caution. (Cogging's refit on three quarters of the 10 s
// predicts the quarter held out better in two of four folds, -34 % to +11 %: the median, +2.6 %,
// passes.)
TEST(Explain, AtOneKilohertzANameCarriesACaution) {
  const Explanation cog = explain_residual(EmaModel(), {from_csv(24, false, "wb-1k-cog")});
  ASSERT_EQ(cog.missing_effect, std::optional<std::string>("cogging_torque")) << cog.verdict;
  EXPECT_NE(cog.verdict.find("Caution: at 1000 Hz"), std::string::npos) << cog.verdict;
  const Explanation at3k = explain_residual(EmaModel(), {from_csv(8, false, "wb-3k-cog")});
  EXPECT_EQ(at3k.missing_effect, std::optional<std::string>("cogging_torque")) << at3k.verdict;
  EXPECT_EQ(at3k.verdict.find("Caution: at"), std::string::npos) << at3k.verdict;
}

// An actuator far from our defaults (inside the bounds): twice the inertia, 1.6x the torque
// constant, 0.8 efficiency, 3x the viscous friction; explain starts from the defaults all the same.
TEST(Explain, AnActuatorFarFromTheDefaults) {
  const Scenario s = parse_scenario("sine-spring-high-nominal");
  TestStandConfig c = scenario_config({s.condition, "nominal", 10.0, 5.0}, 3, {"cogging_torque"});
  ParameterSet& p = c.truth.parameters();
  p.set_value("inertia_kg_m2", 4e-4);
  p.set_value("torque_constant_Nm_A", 0.8);
  p.set_value("efficiency", 0.8);
  p.set_value("viscous_friction_Nm_s_rad", 3e-3);
  const Recording r = simulate_recording(c);
  // from the defaults: the model is off, and explain says so rather than blame a sensor
  const Explanation off = explain_residual(EmaModel(), {r});
  EXPECT_EQ(off.kind, VerdictKind::model_off) << off.verdict;
  EXPECT_NE(off.verdict.find("Identify the model"), std::string::npos) << off.verdict;
  EXPECT_FALSE(off.missing_effect.has_value()) << off.verdict;
  EXPECT_FALSE(off.sensor_fault_channel.has_value()) << off.verdict;
  // identified first (the mechanics; thermal and lead from the datasheet), it names the effect
  IdentificationOptions o;
  const EmaModel defaults;
  for (const Parameter& q : defaults.parameters().all())
    if (q.name != "inertia_kg_m2" && q.name != "torque_constant_Nm_A" && q.name != "efficiency" &&
        q.name != "viscous_friction_Nm_s_rad")
      o.fixed.push_back(q.name);
  const IdentificationResult id = identify_parameters(defaults, {r}, o);
  ASSERT_TRUE(id.converged()) << id.summary.message;
  const Explanation x = explain_residual(id.model, {r});
  ASSERT_TRUE(x.missing_effect.has_value()) << x.verdict;
  EXPECT_EQ(*x.missing_effect, "cogging_torque") << x.verdict;
}

// With the torque constant free, a back-driven efficiency of its own is a change of K_t and the
// efficiency in the mechanics everywhere but at the power flow's switch (K_t' = K_t
// sqrt(eta_d / eta_b), eta' = sqrt(eta_d eta_b)); what tells it apart away from the switch is the
// nut's heat (the screw's loss). Identified from base first, as doc/workbench.md's loop goes:
// with the temperatures the asymmetry is named plainly; without them its gain sits at the switch
// alone, where a switch unlike the model's would gain too, and the name carries that Caution;
// with the datasheet's torque constant and lead held (identify --fix, explain --fix) it is named
// plainly again.
TEST(Explain, AnAsymmetryRestingOnTheSwitchAloneIsCautioned) {
  const Recording r = hidden({"efficiency_asymmetry"});
  const IdentificationResult free_kt = identify_parameters(EmaModel(), {r});
  ASSERT_TRUE(free_kt.summary.converged());
  // the absorption: K_t 0.5 sqrt(0.9 / 0.8) = 0.530, the efficiency sqrt(0.9 0.8) = 0.849
  EXPECT_NEAR(free_kt.model.parameter("torque_constant_Nm_A"), 0.530, 0.01);
  EXPECT_NEAR(free_kt.model.parameter("efficiency"), 0.849, 0.01);
  const std::string caution = "Caution: away from the power flow's switch";
  const Explanation with_heat = explain_residual(free_kt.model, {r});
  EXPECT_EQ(with_heat.missing_effect.value_or("none"), "efficiency_asymmetry") << with_heat.verdict;
  EXPECT_EQ(with_heat.verdict.find(caution), std::string::npos) << with_heat.verdict;

  Recording mechanics = r;
  for (RateGroup& g : mechanics.groups) {
    auto& ch = g.channels();
    ch.erase(std::remove_if(
                 ch.begin(), ch.end(),
                 [](const Channel& c) { return c.name == "temp_motor" || c.name == "temp_nut"; }),
             ch.end());
  }
  const IdentificationResult m1 = identify_parameters(EmaModel(), {mechanics});
  ASSERT_TRUE(m1.summary.converged());
  const Explanation at_switch = explain_residual(m1.model, {mechanics});
  EXPECT_EQ(at_switch.missing_effect.value_or("none"), "efficiency_asymmetry") << at_switch.verdict;
  EXPECT_NE(at_switch.verdict.find(caution), std::string::npos) << at_switch.verdict;

  IdentificationOptions datasheet;  // at the stand's 0.5 N m/A and 5.08 mm
  datasheet.fixed = {"torque_constant_Nm_A", "screw_lead_m"};
  const IdentificationResult held = identify_parameters(EmaModel(), {mechanics}, datasheet);
  ASSERT_TRUE(held.summary.converged());
  ExplainOptions explain_held;
  explain_held.identification.fixed = datasheet.fixed;
  const Explanation x = explain_residual(held.model, {mechanics}, explain_held);
  EXPECT_EQ(x.missing_effect.value_or("none"), "efficiency_asymmetry") << x.verdict;
  EXPECT_EQ(x.verdict.find(caution), std::string::npos) << x.verdict;
}

}  // namespace
}  // namespace emadiag
