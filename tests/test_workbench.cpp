// The workbench on recordings with a hidden effect: compare shows where, explain names it (a fast
// subset of doc/workbench.md's confusion table), says nothing is missing when nothing is, and calls
// a step in one sensor a sensor fault; the ledger keeps the versions.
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

namespace emadiag {
namespace {

/// `seconds` of the nominal run of `condition` (e.g. "triangle-constant-low") with `effects` in
/// the truth.
Recording simulated(const std::string& condition, const std::vector<std::string>& effects = {},
                    std::uint64_t seed = 1, std::vector<SensorFaultSpec> faults = {},
                    double seconds = 10.0) {
  const Scenario s = parse_scenario(condition + "-nominal");
  return simulate_recording(
      scenario_config({s.condition, "nominal", seconds, 5.0}, seed, effects, faults));
}

/// 10 s of sine-spring-high (speed and load both swing, back-driving half the time).
Recording hidden(const std::vector<std::string>& effects, std::uint64_t seed = 1,
                 std::vector<SensorFaultSpec> faults = {}, double seconds = 10.0) {
  return simulated("sine-spring-high", effects, seed, std::move(faults), seconds);
}

/// The candidate for `effect` among x's, or nullptr.
const CandidateEffect* candidate(const Explanation& x, const std::string& effect) {
  for (const CandidateEffect& c : x.candidates)
    if (c.effect == effect) return &c;
  return nullptr;
}

const RegimeBin& bin(const Comparison& c, const std::string& regime, int k) {
  std::vector<const RegimeBin*> v;
  for (const RegimeBin& b : c.regimes)
    if (b.regime == regime) v.push_back(&b);
  return *v.at(static_cast<std::size_t>(k));
}

TEST(Compare, NothingMissingGivesWhiteResidualsAndNoRegimeBias) {
  const Comparison c = compare_model(EmaModel(), {hidden({})});
  for (const ChannelComparison& ch : c.channels)
    if (ch.channel == "velocity") {
      EXPECT_TRUE(ch.white) << ch.outside_fraction;
      EXPECT_GT(ch.fit_percent, 99.5);
      EXPECT_EQ(ch.unit, "rad_s");
    }
  EXPECT_LT(std::abs(bin(c, "speed sign", 0).mean), 0.1);
  EXPECT_LT(std::abs(bin(c, "speed sign", 1).mean), 0.1);
  EXPECT_NEAR(bin(c, "speed sign", 0).rms, 1.0, 0.1);  // normalized: noise has RMS 1
  EXPECT_EQ(c.worst.size(), 5u);
  EXPECT_GE(c.worst.front().rms, c.worst.back().rms);
}

TEST(Compare, HiddenCoulombFrictionShowsWithTheSignOfTheSpeed) {
  const Comparison c = compare_model(EmaModel(), {hidden({"coulomb_friction"})});
  const double up = bin(c, "speed sign", 0).mean, down = bin(c, "speed sign", 1).mean;
  EXPECT_GT(up, 0.3);
  EXPECT_LT(down, -0.3);
  for (const ChannelComparison& ch : c.channels)
    if (ch.channel == "velocity") {
      EXPECT_FALSE(ch.white);
    }
}

// The one-step fit of the speed is bound by the noise of the speed each step starts from; over
// compare's 0.1 s horizon a missing torque accumulates. With Coulomb friction hidden, the model
// that has it (at the truth's catalog value) beats the base model by far more over the horizon
// than one step ahead; the thermal channels have no horizon figure.
TEST(Compare, OverAHorizonAMissingTorqueAccumulates) {
  const Recording r = hidden({"coulomb_friction"});
  EmaModel truth;
  truth.add_effect("coulomb_friction");
  const Comparison base = compare_model(EmaModel(), {r});
  const Comparison right = compare_model(truth, {r});
  EXPECT_EQ(base.horizon_s, 0.1);
  const auto speed = [](const Comparison& c) {
    for (const ChannelComparison& ch : c.channels)
      if (ch.channel == "velocity") return ch;
    return ChannelComparison{};
  };
  const ChannelComparison b = speed(base), t = speed(right);
  // measured: one step 99.830 -> 99.879 %, over 0.1 s 89.45 -> 99.51 %
  EXPECT_LT(b.horizon_fit_percent, 95.0);
  EXPECT_GT(t.horizon_fit_percent, 99.3);
  EXPECT_GT(t.horizon_fit_percent - b.horizon_fit_percent, 10 * (t.fit_percent - b.fit_percent));
  for (const ChannelComparison& ch : base.channels)
    if (ch.channel == "temp_motor" || ch.channel == "temp_nut") {
      EXPECT_TRUE(std::isnan(ch.horizon_fit_percent)) << ch.channel;
    } else {
      EXPECT_TRUE(std::isfinite(ch.horizon_fit_percent)) << ch.channel;
    }
  CompareOptions one_step;
  one_step.horizon_s = 0;
  const Comparison c = compare_model(EmaModel(), {r}, one_step);
  EXPECT_EQ(c.horizon_s, 0.0);
  EXPECT_TRUE(std::isnan(speed(c).horizon_fit_percent));
  EXPECT_EQ(speed(c).fit_percent, b.fit_percent);
}

// A thermocouple stuck at one reading: its fit is undefined (NaN, "n/a"), and the overall fit is
// the mean of the other channels' instead of NaN.
TEST(Compare, AChannelThatDoesNotVaryHasNoFitAndLeavesTheOverallFit) {
  Recording r = hidden({}, 1, {}, 4.0);
  const Comparison healthy = compare_model(EmaModel(), {r});
  for (double& t : r.groups[0].channel("temp_nut").samples) t = 300.0;
  const Comparison c = compare_model(EmaModel(), {r});
  double others = 0;
  int n = 0;
  for (const ChannelComparison& ch : c.channels)
    if (ch.channel == "temp_nut") {
      EXPECT_TRUE(std::isnan(ch.fit_percent));
      EXPECT_EQ(fit_text(ch.fit_percent), "n/a");
    } else {
      others += ch.fit_percent, ++n;
    }
  ASSERT_EQ(n, static_cast<int>(c.channels.size()) - 1);
  EXPECT_NEAR(c.overall_fit_percent, others / n, 1e-12);
  EXPECT_EQ(fit_text(healthy.overall_fit_percent),
            fmt::format("{:.3f}", healthy.overall_fit_percent));
}

// A fast subset of the confusion table: three hidden effects and the nominal case.
TEST(TimeSpan, KeepsTheSamplesInTheSpanOfEveryRateGroup) {
  Recording r;
  r.metadata.set("scenario", "x");
  for (double rate : {3000.0, 24000.0}) {
    RateGroup g(rate, 0.5);
    Channel c{"velocity", "rad/s", {}, 0, 0};
    for (int k = 0; k < static_cast<int>(rate); ++k) c.samples.push_back(k);  // 1 s
    g.add(std::move(c));
    r.groups.push_back(std::move(g));
  }
  const Recording s = time_span(r, 0.75, 1.0);  // the second quarter of the second
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_EQ(s.groups[0].size(), 750u);
  EXPECT_EQ(s.groups[1].size(), 6000u);
  EXPECT_DOUBLE_EQ(s.groups[0].start_time_s(), 0.75);
  EXPECT_DOUBLE_EQ(s.groups[1].channel("velocity").samples.front(), 6000.0);
  EXPECT_DOUBLE_EQ(s.groups[1].channel("velocity").samples.back(), 11999.0);
  EXPECT_EQ(*s.metadata.find("scenario"), "x");
}

// The cross-validation over time spans: with Coulomb friction in the truth, its refit on three
// quarters of 10 s predicts the quarter held out better in every fold (the 0.1 s speed
// prediction's squared error 86 % lower); on the nominal recording the same refit gains nothing
// there (it can only fit the noise).
TEST(HeldOutPrediction, AnEffectInTheTruthPredictsTheSpansHeldOutBetter) {
  const EmaModel base;
  EmaModel with = base;
  with.add_effect("coulomb_friction");
  IdentificationOptions without_fit, with_fit;
  for (const Parameter& p : base.parameters().all())
    if (p.name != "efficiency" && p.name != "viscous_friction_Nm_s_rad")
      without_fit.fixed.push_back(p.name), with_fit.fixed.push_back(p.name);
  const HeldOutPrediction coulomb = held_out_prediction(
      base, &without_fit, with, with_fit, {hidden({"coulomb_friction"})}, {"velocity", "bogus"});
  ASSERT_TRUE(coulomb.is_usable());
  EXPECT_EQ(coulomb.channels, std::vector<std::string>{"velocity"});
  ASSERT_EQ(coulomb.folds.size(), 4u);
  EXPECT_DOUBLE_EQ(coulomb.folds[1].from_s, 2.5);
  for (const HeldOutFold& f : coulomb.folds) EXPECT_GT(f.gain(), 0.5);  // 0.79 to 0.91
  EXPECT_GT(coulomb.gain(), 0.5);                                       // 0.86, the median
  EXPECT_TRUE(coulomb.improves());
  const HeldOutPrediction nominal =
      held_out_prediction(base, &without_fit, with, with_fit, {hidden({})}, {"velocity"});
  EXPECT_LT(std::abs(nominal.gain()), 0.005);  // 2e-6
  HeldOutOptions longer;
  longer.min_span_s = 3.0;  // 10 s in four spans of 2.5 s: too short to cut
  EXPECT_FALSE(
      held_out_prediction(base, &without_fit, with, with_fit, {hidden({})}, {"velocity"}, longer)
          .is_usable());
}

// The median rule and the every-span rule on folds of known gains (1 - with / without).
TEST(HeldOutPrediction, OneStepAheadEverySpanMustGain) {
  HeldOutPrediction h;
  h.channels = {"velocity"};
  for (double with : {0.999, 1.001, 0.999, 0.999}) h.folds.push_back({0, 0, {1.0}, {with}});
  EXPECT_NEAR(h.gain(), 0.001, 1e-12);  // the median of +0.1, -0.1, +0.1, +0.1 %
  EXPECT_TRUE(h.improves());
  EXPECT_FALSE(h.improves_on_every_span());
  h.folds[1].error_with = {0.9};
  EXPECT_TRUE(h.improves_on_every_span());
  EXPECT_FALSE(h.improves_on_every_span(0.05));
  EXPECT_FALSE(HeldOutPrediction{}.improves_on_every_span());  // not usable
}

// An effect periodic in the rotor angle is held out one step ahead: over 0.1 s its torque is
// evaluated at a predicted angle, whose error puts it out of phase. On 10 s of
// sine-constant-low, seed 2, a hidden cogging torque's refit gains dBIC +1174, and predicted over
// 0.1 s its refit did 2.7 % worse in the median over the spans held out (+12.4, -38.5, +0.2,
// -5.6 %), so explain refused it; one step ahead each span is predicted 6.8 to 9.4 % better, and
// one step ahead every span must gain (HeldOutPrediction::improves_on_every_span).
TEST(Explain, AnAnglePeriodicEffectIsHeldOutOneStepAhead) {
  const Explanation x =
      explain_residual(EmaModel(), {simulated("sine-constant-low", {"cogging_torque"}, 2)});
  ASSERT_EQ(x.missing_effect.value_or("none"), "cogging_torque") << x.verdict;
  const CandidateEffect& c = *candidate(x, "cogging_torque");
  ASSERT_EQ(c.held_out_gains.size(), 4u);
  for (double g : c.held_out_gains) EXPECT_GT(g, 0.03) << x.verdict;  // 0.068 to 0.094
  EXPECT_NE(x.verdict.find("speed one step ahead"), std::string::npos) << x.verdict;
}

TEST(Explain, NamesTheHiddenEffectAndNothingWhenNothingIsMissing) {
  for (const char* effect :
       {"spall", "cogging_torque", "efficiency_asymmetry", "backlash", "churning_drag"}) {
    const Explanation x = explain_residual(EmaModel(), {hidden({effect})});
    ASSERT_TRUE(x.missing_effect.has_value()) << effect << ": " << x.verdict;
    EXPECT_EQ(*x.missing_effect, effect) << x.verdict;
    EXPECT_EQ(x.kind, VerdictKind::effect_missing);
    EXPECT_NE(x.verdict.find(effect), std::string::npos);
    EXPECT_GT(x.candidates.front().explained_fraction, 0.0);
  }
  const Explanation none = explain_residual(EmaModel(), {hidden({})});
  EXPECT_FALSE(none.missing_effect.has_value()) << none.verdict;
  EXPECT_EQ(none.kind, VerdictKind::nothing_missing);
  EXPECT_TRUE(none.refused.empty());
  EXPECT_NE(none.verdict.find("No catalog effect"), std::string::npos);
}

// ExplainOptions::candidates: only those effects are screened; one the catalog lacks, one the
// model has and one explain never names are refused by name.
TEST(Explain, ScreensOnlyTheCandidatesAsked) {
  const Recording r = hidden({"backlash"});
  ExplainOptions o;
  o.candidates = {"coulomb_friction", "backlash"};
  const Explanation x = explain_residual(EmaModel(), {r}, o);
  ASSERT_EQ(x.candidates.size(), 2u);
  for (const CandidateEffect& c : x.candidates)
    EXPECT_TRUE(c.effect == "coulomb_friction" || c.effect == "backlash") << c.effect;
  EXPECT_EQ(x.missing_effect.value_or("none"), "backlash") << x.verdict;
  for (const auto& [candidate, message] : std::vector<std::pair<std::string, std::string>>{
           {"warp_drive", "unknown effect 'warp_drive'"},
           {"coulomb_friction", "candidate coulomb_friction: the model has it already"},
           {"power_flow_switch", "candidate power_flow_switch: the model has it already, or"}}) {
    o.candidates = {candidate};
    const std::string error =
        testing::error_of([&] { explain_residual(EmaModel({"coulomb_friction"}), {r}, o); });
    EXPECT_NE(error.find(message), std::string::npos) << error;
  }
}

// explain's refits keep identify's input-noise term. On 10 s of sine-spring-high, seed 2, hidden
// Coulomb friction is the plain refits' one miss of doc/workbench.md's 10 s spring table (dBIC
// +7.7, under 10); compensated refits name it (+15.8), and the nominal recording of that seed
// still names nothing (-10.3).
TEST(Explain, CompensatedRefitsNameWhatPlainRefitsMiss) {
  const Recording r = hidden({"coulomb_friction"}, 2);
  const Explanation compensated = explain_residual(EmaModel(), {r});
  ASSERT_TRUE(compensated.missing_effect.has_value()) << compensated.verdict;
  EXPECT_EQ(*compensated.missing_effect, "coulomb_friction") << compensated.verdict;
  EXPECT_GT(compensated.candidates.front().delta_bic, 10.0);
  ExplainOptions plain;
  plain.compensated_refits = false;
  const Explanation x = explain_residual(EmaModel(), {r}, plain);
  EXPECT_FALSE(x.missing_effect.has_value()) << x.verdict;
  const Explanation nominal = explain_residual(EmaModel(), {hidden({}, 2)});
  EXPECT_FALSE(nominal.missing_effect.has_value()) << nominal.verdict;
  EXPECT_LT(nominal.candidates.front().delta_bic, 0.0);
}

// Why the refits keep the input-noise term (doc/decisions.md §54): plain least squares' bias
// from the inputs' noise depends on the signal levels, so on a recording that holds two load
// levels a candidate's extra parameters can take up the difference. 120 s of nominal
// sine-spring-high from a cold stand, the spring load halved at 60 s: plain refits give
// efficiency asymmetry dBIC +66.0, compensated ones -8.6 (on 240 s, +533 against nothing).
TEST(Explain, OnTwoLoadLevelsPlainRefitsGainWhereCompensatedOnesDoNot) {
  const Scenario s = parse_scenario("sine-spring-high-nominal");
  TestStandConfig c = scenario_config({s.condition, "nominal", 120.0, 60.0}, 1);
  c.warm_start = false;
  c.load_step = LoadStep{60.0, 0.5};
  const Recording r = simulate_recording(c);
  const Explanation compensated = explain_residual(EmaModel(), {r});
  EXPECT_FALSE(compensated.missing_effect) << compensated.verdict;
  const CandidateEffect* asym = candidate(compensated, "efficiency_asymmetry");
  ASSERT_NE(asym, nullptr);
  ASSERT_TRUE(asym->refitted);
  EXPECT_LT(asym->delta_bic, 0.0);
  ExplainOptions o;
  o.compensated_refits = false;
  const Explanation plain = explain_residual(EmaModel(), {r}, o);
  const CandidateEffect* plain_asym = candidate(plain, "efficiency_asymmetry");
  ASSERT_NE(plain_asym, nullptr);
  EXPECT_GT(plain_asym->delta_bic, 40.0);
}

// Only the channels the one-step speed rows need (speed, current, load). The prediction takes
// each step's rotor angle from the rod position: without it cogging (and spall) cannot be shown,
// nor the thermal effects without the temperatures, and explain says so with the channels each
// needs instead of passing over them; a model that has cogging cannot be compared with or fitted
// to such a recording: an error naming the channel and the effect, not a fit at angle 0.
TEST(Explain, WithoutTheChannelsAnEffectActsOnItCannotBeShown) {
  Recording r = hidden({"cogging_torque"});
  const auto dropped = [](const Channel& c) {
    return c.name == "position" || c.name == "temp_motor" || c.name == "temp_nut";
  };
  for (RateGroup& g : r.groups) {
    auto& ch = g.channels();
    ch.erase(std::remove_if(ch.begin(), ch.end(), dropped), ch.end());
  }
  ASSERT_FALSE(r.has("position") || r.has("temp_motor") || r.has("temp_nut"));
  const Explanation x = explain_residual(EmaModel(), {r});
  EXPECT_NE(x.missing_effect, std::optional<std::string>("cogging_torque")) << x.verdict;
  const CandidateEffect* cog = candidate(x, "cogging_torque");
  ASSERT_NE(cog, nullptr);
  EXPECT_FALSE(cog->refitted);
  EXPECT_NE(cog->evidence.find("cannot show it: the recording has no rod position"),
            std::string::npos)
      << cog->evidence;
  EXPECT_NE(x.verdict.find("cogging_torque (needs a rod position channel)"), std::string::npos)
      << x.verdict;
  EXPECT_NE(x.verdict.find("winding_resistance_temperature (needs temp_motor and temp_nut "
                           "channels)"),
            std::string::npos)
      << x.verdict;
  EmaModel with;
  with.add_effect("cogging_torque");
  for (const auto& attempt : {std::function<void()>([&] { compare_model(with, {r}); }),
                              std::function<void()>([&] { identify_parameters(with, {r}); })}) {
    try {
      attempt();
      ADD_FAILURE() << "expected an InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cogging_torque depends on the rotor angle"),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("channel 'position'"), std::string::npos) << e.what();
    }
  }
}

// An effect periodic in the rotor angle cannot show where its period spans too few samples: the
// rule asked for 60 samples a period (as if the recording were sampled 15 times slower), 36
// periods a revolution are resolved only below 8.7 rad/s, about 6 % of the moving samples.
TEST(Explain, AnAnglePeriodTheSamplesDoNotResolveCannotBeShown) {
  ExplainOptions options;
  options.min_samples_per_angle_period = 60;
  const Explanation x = explain_residual(EmaModel(), {hidden({"cogging_torque"})}, options);
  EXPECT_NE(x.missing_effect, std::optional<std::string>("cogging_torque")) << x.verdict;
  const CandidateEffect* cog = candidate(x, "cogging_torque");
  ASSERT_NE(cog, nullptr);
  EXPECT_FALSE(cog->refitted);
  EXPECT_NE(cog->evidence.find("its torque repeats 36 times a revolution"), std::string::npos)
      << cog->evidence;
  EXPECT_NE(cog->evidence.find("its shape is aliased"), std::string::npos) << cog->evidence;
  // With the default four samples a period the same recording shows it (Explain.NamesThe...).
}

// A speed derived from the rod position (a column mapping's velocity_from) restates the rod: play
// between motor and rod cannot show, and explain says so, with a caution on the verdict.
TEST(Explain, WithASpeedDerivedFromTheRodBacklashCannotBeShown) {
  Recording r = hidden({"backlash"}, 2);
  RateGroup& g = r.groups.front();
  const std::vector<double>& x = g.channel("position").samples;
  std::vector<double>& w = g.channel("velocity").samples;
  const double per_radian = EmaModel().rod_per_radian();
  for (std::size_t k = 0; k < x.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(x.size() - 1, k + 1);
    w[k] = (x[b] - x[a]) * g.sample_rate_hz() / static_cast<double>(b - a) / per_radian;
  }
  r.metadata.set("velocity_derived_from", "position, lead 5 mm");
  for (double& f : g.channel("load").samples) f = 500.0;  // no load cell: a constant
  const Explanation ex = explain_residual(EmaModel(), {r});
  EXPECT_NE(ex.missing_effect, std::optional<std::string>("backlash")) << ex.verdict;
  const CandidateEffect* play = candidate(ex, "backlash");
  ASSERT_NE(play, nullptr);
  EXPECT_FALSE(play->refitted);
  EXPECT_NE(play->evidence.find("derived from the rod (position, lead 5 mm)"), std::string::npos)
      << play->evidence;
  bool cautioned = false, listed = false, constant = false;
  for (const std::string& c : ex.cautions) {
    constant |= c ==
                "Recording 1: the load is a constant 500 N (no load cell: a constant or "
                "metadata value): the model takes it as exact, and the real load's variation "
                "is misfit.";
    cautioned |= c.find("The speed was derived from the rod") == 0;
    listed |= c.find("cannot show") != std::string::npos && c.find(
                                                                "backlash (needs a speed or "
                                                                "angle channel measured at "
                                                                "the motor)") != std::string::npos;
  }
  EXPECT_TRUE(cautioned);
  EXPECT_TRUE(listed);
  EXPECT_TRUE(constant);
}

// What changed against a healthy recording, on the EMA model: identified on 20 s of a healthy
// stand and on 13 s of another seed, nothing changes beyond the Bonferroni bound; with Coulomb
// friction hidden in the 13 s (0.05 N m, which the base model lacks), the base model's friction
// terms move: the viscous friction up and the efficiency down, each far beyond its uncertainty.
TEST(ParameterChanges, MoreFrictionIsFoundAgainstAHealthyRecording) {
  const IdentificationResult healthy = identify_parameters(EmaModel(), {hidden({}, 1, {}, 20.0)});
  ASSERT_TRUE(healthy.converged());
  const ParameterChanges same =
      compare_parameters(healthy, identify_parameters(healthy.model, {hidden({}, 2, {}, 13.0)}));
  EXPECT_FALSE(same.any()) << same.words();
  EXPECT_GE(same.changes.size(), 3u);
  EXPECT_NEAR(same.z_threshold, 3.76, 0.3);  // 1e-3 over the 6-7 parameters compared
  const ParameterChanges worn = compare_parameters(
      healthy, identify_parameters(healthy.model, {hidden({"coulomb_friction"}, 3, {}, 13.0)}));
  ASSERT_TRUE(worn.any()) << worn.words();
  bool viscous_up = false, efficiency_down = false;
  for (const ParameterChange& c : worn.changes) {
    viscous_up |= c.name == "viscous_friction_Nm_s_rad" && c.significant && c.delta > 0;
    efficiency_down |= c.name == "efficiency" && c.significant && c.delta < 0;
  }
  EXPECT_TRUE(viscous_up) << worn.words();
  EXPECT_TRUE(efficiency_down) << worn.words();
  EXPECT_NE(worn.words().find("viscous_friction_Nm_s_rad up by"), std::string::npos);
}

// Backlash shows only on the kinematic parity (the one-step rows restart from the LVDT): explain
// says so in its evidence, identify --add backlash estimates the play there, and compare's
// kinematic view of the refitted model fits better and is white where the base model's was not.
TEST(Workbench, AddingBacklashRaisesTheKinematicFitAndWhitensIt) {
  const Recording r = hidden({"backlash"}, 2);
  const Explanation x = explain_residual(EmaModel(), {r});
  ASSERT_EQ(x.missing_effect, std::optional<std::string>("backlash")) << x.verdict;
  EXPECT_NE(x.verdict.find("kinematic parity"), std::string::npos) << x.verdict;
  EXPECT_GT(x.candidates.front().delta_bic, 1000.0);
  EmaModel m;
  m.add_effect("backlash");
  IdentificationOptions io;
  io.fixed = {"screw_lead_m",
              "ambient_temperature_K",
              "nut_heat_capacity_J_K",
              "nut_thermal_resistance_K_W",
              "winding_heat_capacity_J_K",
              "winding_resistance_ohm",
              "winding_thermal_resistance_K_W"};
  const IdentificationResult id = identify_parameters(m, {r}, io);
  ASSERT_TRUE(id.converged()) << id.summary.message;
  const double gap = id.model.parameter("backlash_m");
  EXPECT_NEAR(gap, 2e-5, 0.03 * 2e-5);  // the truth's play, 20 um
  for (const ParameterEstimate& e : id.parameters)
    if (e.name == "backlash_m") {
      EXPECT_FALSE(e.fixed);
      EXPECT_GT(e.standard_error, 0.0);
      EXPECT_LT(e.standard_error, 0.02 * gap);
    }
  const Comparison before = compare_model(EmaModel(), {r});
  const Comparison after = compare_model(id.model, {r});
  ASSERT_TRUE(before.kinematic && after.kinematic);
  EXPECT_GT(after.kinematic->fit_percent, before.kinematic->fit_percent);
  EXPECT_LT(after.kinematic->rmse, 0.9 * before.kinematic->rmse);  // 6.2 -> 5.0 um, the noise
  EXPECT_GT(before.kinematic->autocorrelation[1], 0.3);
  EXPECT_LT(std::abs(after.kinematic->autocorrelation[1]), 0.03);
  EXPECT_LT(after.kinematic->outside_fraction, before.kinematic->outside_fraction);
  // the before/after report shows the parity: its row in the fit table and its residual overlaid
  testing::TempDir dir("wb-backlash-report");
  write_workbench_report({"backlash", &after, &before, &x}, dir.file("rep"));
  std::ifstream in(dir.file("rep") + "/report.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<td>kinematic_parity</td>"), std::string::npos);
  EXPECT_NE(html.find("kinematic parity residual"), std::string::npos);
}

// 60 s of nominal sine-spring-low, seed 1. Plain least-squares refits (`--plain-refits`) give
// efficiency asymmetry dBIC +21.5 for removing 0.019 % of the residual variance, a misfit their
// errors-in-variables bias leaves; it used to be named, and the explained-fraction floor is what
// keeps it from being named there. The default, compensated refits, find no such gain (-12.0).
TEST(Explain, ATinyGainOnALongNominalRecordingNamesNothing) {
  const Recording r = simulated("sine-spring-low", {}, 1, {}, 60.0);
  ExplainOptions plain;
  plain.compensated_refits = false;
  const Explanation x = explain_residual(EmaModel(), {r}, plain);
  EXPECT_FALSE(x.missing_effect) << x.verdict;
  ASSERT_FALSE(x.candidates.empty());
  EXPECT_GT(x.candidates.front().delta_bic, 10.0);
  EXPECT_LT(x.candidates.front().explained_fraction, 3e-4);
  EXPECT_NE(x.verdict.find("removes only"), std::string::npos) << x.verdict;
  const Explanation compensated = explain_residual(EmaModel(), {r});
  EXPECT_FALSE(compensated.missing_effect) << compensated.verdict;
  ASSERT_FALSE(compensated.candidates.empty());
  EXPECT_LT(compensated.candidates.front().delta_bic, 10.0);
}

TEST(Explain, AMostlyAbsorbedEffectConfirmedByItsRefitIsNamed) {
  // 30 s with Coulomb friction hidden: over 95 % of its signature is what the efficiency and the
  // viscous term already do, yet its refit (against those refitted from the same start) clears
  // dBIC 10 and beats the look-alikes that would otherwise be named, churning drag and Stribeck
  // friction (measured: +129 against +86 and +77).
  const Explanation x = explain_residual(EmaModel(), {hidden({"coulomb_friction"}, 1, {}, 30.0)});
  ASSERT_TRUE(x.missing_effect.has_value()) << x.verdict;
  EXPECT_EQ(*x.missing_effect, "coulomb_friction") << x.verdict;
  const CandidateEffect& first = x.candidates.at(0);
  EXPECT_EQ(first.effect, "coulomb_friction");
  EXPECT_NE(first.evidence.find("already do"), std::string::npos) << first.evidence;
  for (const char* look_alike : {"churning_drag", "stribeck_friction"}) {
    const auto c = std::find_if(x.candidates.begin(), x.candidates.end(),
                                [&](const CandidateEffect& c) { return c.effect == look_alike; });
    ASSERT_NE(c, x.candidates.end()) << look_alike;
    EXPECT_GT(c->delta_bic, 10.0) << look_alike;
    EXPECT_GT(first.delta_bic, c->delta_bic + 10.0) << look_alike;
  }
}

TEST(Explain, AGainOnlyAtStepsTheSamplesDoNotResolveNamesNothing) {
  // Triangle-constant-high: the constant load flips with the speed at every reversal, within a
  // sample; the one-step rows there miss by tens of sigma, and an effect refitted to them gains
  // a dBIC that is nowhere else in the recording. With Stribeck friction hidden, Coulomb
  // friction's refit gains +45 there and -10 on the other rows: the verdict says where its gain
  // is instead of naming the wrong friction (doc/workbench.md).
  const Recording r = simulated("triangle-constant-high", {"stribeck_friction"});
  ASSERT_EQ(input_resolution_warnings({r}).size(), 1u);
  const Explanation x = explain_residual(EmaModel(), {r});
  EXPECT_FALSE(x.missing_effect) << x.verdict;
  EXPECT_NE(x.verdict.find("coulomb_friction's gain"), std::string::npos) << x.verdict;
  EXPECT_NE(x.verdict.find("jumps within a sample, which the one-step prediction does not "
                           "resolve"),
            std::string::npos)
      << x.verdict;
  const CandidateEffect* coulomb = candidate(x, "coulomb_friction");
  ASSERT_NE(coulomb, nullptr);
  EXPECT_GT(coulomb->delta_bic, 10.0);
  EXPECT_LT(coulomb->delta_bic_resolved, 10.0);
  EXPECT_NE(coulomb->evidence.find("its refit gains only at the steps"), std::string::npos)
      << coulomb->evidence;
  // Coulomb friction is all but absorbed by the efficiency here (on constant-speed ramps under a
  // constant load, tau_c sign(omega) is a constant times the load torque): on the nominal
  // recording the recording cannot show it, and nothing is named
  const Explanation nominal = explain_residual(EmaModel(), {simulated("triangle-constant-high")});
  EXPECT_FALSE(nominal.missing_effect) << nominal.verdict;
  const CandidateEffect* absorbed = candidate(nominal, "coulomb_friction");
  ASSERT_NE(absorbed, nullptr);
  EXPECT_NE(absorbed->evidence.find("this recording cannot show it"), std::string::npos)
      << absorbed->evidence;
  // and on the smooth recordings the gain is not there: a name carries no caution
  const Explanation cog = explain_residual(EmaModel(), {hidden({"cogging_torque"})});
  EXPECT_EQ(cog.missing_effect, std::optional<std::string>("cogging_torque")) << cog.verdict;
  EXPECT_EQ(cog.verdict.find("Caution"), std::string::npos) << cog.verdict;
}

// A named effect whose signature is mostly what the model's own parameters already do is told
// from its look-alike only on a few rows, and the verdict says which and what each needs. 10 s of
// sine-constant-high, seed 2, efficiency asymmetry hidden (which a constant load cannot show):
// Coulomb friction is named, 97 % absorbed, told from Stribeck friction at dBIC +23.5 on the
// resolved rows. (On triangle-constant-high with Stribeck hidden, where plain refits named
// Coulomb with this caution, compensated refits name nothing: the test above.)
TEST(Explain, AnAbsorbedNameSaysWhichLookAlikeItWasToldFrom) {
  const Recording r = simulated("sine-constant-high", {"efficiency_asymmetry"}, 2);
  const Explanation x = explain_residual(EmaModel(), {r});
  ASSERT_EQ(x.missing_effect, std::optional<std::string>("coulomb_friction")) << x.verdict;
  EXPECT_NE(x.verdict.find("this recording tells it from stribeck_friction"), std::string::npos)
      << x.verdict;
  EXPECT_NE(x.verdict.find("stribeck_friction needs speed reversals and a range of speeds"),
            std::string::npos)
      << x.verdict;
}

// A constant load opposes the motion (F = F0 tanh(v / v_eps)): the power never flows back, and a
// hidden back-drive efficiency changes the torque only inside the power flow's switch at the
// reversals. explain says the recording cannot show it (no refit, never named), and the effect
// it names instead carries a caution naming the asymmetry (their screened signatures correlate
// at 0.53 here); on sine-spring-high the same effect is named (the fast subset above).
TEST(Explain, WithoutBackDrivenPowerTheBackDriveEfficiencyCannotBeShown) {
  // seed 2: Coulomb friction named (dBIC +30; the other three of doc/workbench.md's 10 s
  // constant-load cases name nothing)
  const Recording r = simulated("sine-constant-high", {"efficiency_asymmetry"}, 2);
  const Explanation x = explain_residual(EmaModel(), {r});
  const CandidateEffect* asym = candidate(x, "efficiency_asymmetry");
  ASSERT_NE(asym, nullptr);
  EXPECT_FALSE(asym->refitted);
  EXPECT_NE(asym->evidence.find("cannot show it: the load back-drives the screw at 0.00 % of the "
                                "speed samples"),
            std::string::npos)
      << asym->evidence;
  EXPECT_NE(x.missing_effect, std::optional<std::string>("efficiency_asymmetry"));
  ASSERT_TRUE(x.missing_effect.has_value()) << x.verdict;
  EXPECT_NE(x.verdict.find("may be a missing efficiency_asymmetry, which needs both power-flow "
                           "directions"),
            std::string::npos)
      << x.verdict;
}

// A triangle profile's ramps (62 rad/s) reverse within about 2 ms against a spring load: at
// 3 kHz the speed crosses |omega| < 20 rad/s in 2 samples, so the fall of a Stribeck curve with
// speed is never sampled. explain says the recording cannot show it (no refit, never named)
// and lists it with the excitation it needs; on sine-spring-high the same friction is named
// (doc/workbench.md's 10 s table, 4 of 4).
TEST(Explain, AStribeckBandCrossedWithinTwoSamplesCannotBeShown) {
  const Recording r = simulated("triangle-spring-high", {"stribeck_friction"});
  const Explanation x = explain_residual(EmaModel(), {r});
  const CandidateEffect* stribeck = candidate(x, "stribeck_friction");
  ASSERT_NE(stribeck, nullptr);
  EXPECT_FALSE(stribeck->refitted);
  EXPECT_GT(stribeck->score, 100.0);  // the screen sees the reversals' extra friction
  EXPECT_NE(stribeck->evidence.find("cannot show it: the speed passes through |omega| < 20 rad/s "
                                    "(the widest band tried) in a median of 2 samples"),
            std::string::npos)
      << stribeck->evidence;
  EXPECT_NE(x.missing_effect, std::optional<std::string>("stribeck_friction"));
  EXPECT_NE(x.verdict.find("stribeck_friction (needs speed reversals and a range of speeds"),
            std::string::npos)
      << x.verdict;
}

// A constant load (900 lbf) reversing with a triangle's speed jumps from -F0 to +F0 between two
// samples: dry friction is then a change of the efficiency at every sample, and the misfit the
// one-step prediction leaves after each reversal had Coulomb friction named on this nominal
// recording (dBIC +196, all of it on the resolved rows). explain says the recording cannot show
// it, and names nothing; under a sine's reversals (97 samples each) it can be named (the test
// above names it on sine-constant-high; doc/workbench.md's 10 s constant-load table, 4 of 4).
TEST(Explain, DryFrictionUnderALoadThatReversesBetweenTwoSamplesCannotBeShown) {
  const Recording r = simulated("triangle-constant-low");
  const Explanation x = explain_residual(EmaModel(), {r});
  EXPECT_FALSE(x.missing_effect.has_value()) << x.verdict;
  const CandidateEffect* coulomb = candidate(x, "coulomb_friction");
  ASSERT_NE(coulomb, nullptr);
  EXPECT_FALSE(coulomb->refitted);
  EXPECT_NE(coulomb->evidence.find("cannot show it: the load always opposes the motion, so its "
                                   "torque acts here as a change of the efficiency except while "
                                   "the load reverses, in a median of 0 samples"),
            std::string::npos)
      << coulomb->evidence;
}

TEST(Explain, AStepInOneSensorIsASensorFaultNotPhysics) {
  SensorFaultSpec bias;
  bias.kind = SensorFaultKind::kBias;
  bias.channel = "temp_nut";
  bias.onset_s = 5.0;
  bias.amount = 1.0;  // K
  const Explanation x = explain_residual(EmaModel(), {hidden({}, 1, {bias})});
  EXPECT_FALSE(x.missing_effect.has_value()) << x.verdict;
  ASSERT_TRUE(x.sensor_fault_channel.has_value()) << x.verdict;
  EXPECT_EQ(*x.sensor_fault_channel, "temp_nut");
  EXPECT_EQ(x.kind, VerdictKind::sensor_fault);
  // and a ramp: the thermocouple drifting at 0.1 K/s from 3 s; the model is not "fixed" to fit it
  SensorFaultSpec drift = bias;
  drift.kind = SensorFaultKind::kDrift;
  drift.onset_s = 3.0;
  drift.amount = 0.1;  // K/s
  const Explanation y = explain_residual(EmaModel(), {hidden({}, 1, {drift})});
  EXPECT_FALSE(y.missing_effect.has_value()) << y.verdict;
  ASSERT_TRUE(y.sensor_fault_channel.has_value()) << y.verdict;
  EXPECT_EQ(*y.sensor_fault_channel, "temp_nut");
}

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

TEST(Ledger, KeepsEveryVersionFromTheStartingModel) {
  testing::TempDir dir("ledger");
  const Recording r = hidden({"cogging_torque"});
  IdentificationOptions o;
  const EmaModel base;
  for (const Parameter& p : base.parameters().all())
    if (p.name != "inertia_kg_m2" && p.name != "viscous_friction_Nm_s_rad")
      o.fixed.push_back(p.name);
  const IdentificationResult v1 = identify_parameters(base, {r}, o);
  const std::string m1 = dir.file("m1.toml"), m2 = dir.file("m2.toml");
  append_model_version("base", m1, v1, compare_model(v1.model, {r}));
  EmaModel with = v1.model;
  with.add_effect("cogging_torque");
  const IdentificationResult v2 = identify_parameters(with, {r}, o);
  const auto ledger = append_model_version(m1, m2, v2, compare_model(v2.model, {r}));
  ASSERT_EQ(ledger.size(), 2u);
  EXPECT_EQ(ledger[0]["effects"].size(), 0u);
  EXPECT_EQ(ledger[1]["effects"][0], "cogging_torque");
  EXPECT_EQ(ledger[1]["started_from"], m1);
  EXPECT_LT(ledger[1]["cost"].get<double>(), ledger[0]["cost"].get<double>());
  EXPECT_TRUE(std::filesystem::exists(ledger_path(m2)));
}

}  // namespace
}  // namespace emadiag

namespace emadiag {
namespace {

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
