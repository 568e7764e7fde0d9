// explain on recordings with a hidden effect (a fast subset of doc/workbench.md's confusion
// tables): it names the effect, says nothing is missing when nothing is, says what a recording
// cannot show, and holds an effect's gain to the spans its refit did not see.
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

// The median rule on folds of known gains (1 - with / without): explain's test one step ahead
// (ExplainOptions::min_one_step_held_out_gain, 1 %) on the gains it measured.
TEST(HeldOutPrediction, TheMedianGainOverTheSpansDecides) {
  const auto folds = [](std::vector<double> with) {
    HeldOutPrediction h;
    h.channels = {"velocity"};
    for (double w : with) h.folds.push_back({0, 0, {1.0}, {w}});
    return h;
  };
  // a cogging torque not in the foreign truth: +0.1, -0.1, +0.1, +0.1 %
  const HeldOutPrediction small = folds({0.9988, 1.0009, 0.999, 0.9989});
  EXPECT_NEAR(small.gain(), 0.00105, 1e-9);
  EXPECT_TRUE(small.improves());
  EXPECT_FALSE(small.improves(0.01));
  // a true one with the start from rest in the first span: -61.1, +6.5, +7.1, +6.8 %
  const HeldOutPrediction cogging = folds({1.611, 0.935, 0.929, 0.932});
  EXPECT_NEAR(cogging.gain(), 0.0665, 1e-9);
  EXPECT_TRUE(cogging.improves(0.01));
  EXPECT_FALSE(HeldOutPrediction{}.improves());  // not usable
}

// An effect periodic in the rotor angle is held out one step ahead: over 0.1 s its torque is
// evaluated at a predicted angle, whose error puts it out of phase. On 10 s of
// sine-constant-low, seed 2, a hidden cogging torque's refit gains dBIC +1174, and predicted over
// 0.1 s its refit did 2.7 % worse in the median over the spans held out (+12.4, -38.5, +0.2,
// -5.6 %), so explain refused it; one step ahead each span is predicted 6.8 to 9.4 % better
// (ExplainOptions::min_one_step_held_out_gain asks 1 % in the median).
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

// An effect periodic in the rotor angle cannot show where its period spans too few samples. At 60
// samples a period (as if the recording were sampled 15 times slower) the truth's 36 periods a
// revolution are resolved only below 8.7 rad/s, about 6 % of the moving samples: the screen
// tries only the counts the samples resolve (6 to 24 ...), finds nothing there, and names nothing.
// At 360 samples a period even the fewest explain tries, 6, are unresolved: it cannot show.
TEST(Explain, AnAnglePeriodTheSamplesDoNotResolveCannotBeShown) {
  const Recording r = hidden({"cogging_torque"});
  ExplainOptions options;
  options.min_samples_per_angle_period = 60;
  const Explanation x = explain_residual(EmaModel(), {r}, options);
  EXPECT_NE(x.missing_effect, std::optional<std::string>("cogging_torque")) << x.verdict;
  const CandidateEffect* cog = candidate(x, "cogging_torque");
  ASSERT_NE(cog, nullptr);
  EXPECT_FALSE(cog->refitted);
  EXPECT_LT(cog->score, 10.0) << cog->evidence;  // not the truth's count: nothing there
  options.min_samples_per_angle_period = 360;
  const Explanation y = explain_residual(EmaModel(), {r}, options);
  cog = candidate(y, "cogging_torque");
  ASSERT_NE(cog, nullptr);
  EXPECT_FALSE(cog->refitted);
  EXPECT_NE(cog->evidence.find("its torque repeats 6 times a revolution"), std::string::npos)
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
  // dBIC 10 and beats churning drag, which would otherwise be named (measured: +129 against
  // +86). Stribeck friction, its speed refitted, can fall off slowly enough to be dry friction
  // on this recording (+119, and +114 against Coulomb's +124 on the resolved rows): Coulomb is
  // named first, and the verdict says the two cannot be told apart here.
  const Explanation x = explain_residual(EmaModel(), {hidden({"coulomb_friction"}, 1, {}, 30.0)});
  ASSERT_TRUE(x.missing_effect.has_value()) << x.verdict;
  EXPECT_EQ(*x.missing_effect, "coulomb_friction") << x.verdict;
  const CandidateEffect& first = x.candidates.at(0);
  EXPECT_EQ(first.effect, "coulomb_friction");
  EXPECT_NE(first.evidence.find("already do"), std::string::npos) << first.evidence;
  const auto find = [&](const char* name) {
    const auto c = std::find_if(x.candidates.begin(), x.candidates.end(),
                                [&](const CandidateEffect& c) { return c.effect == name; });
    EXPECT_NE(c, x.candidates.end()) << name;
    return c;
  };
  const auto churning = find("churning_drag");
  ASSERT_NE(churning, x.candidates.end());
  EXPECT_GT(churning->delta_bic, 10.0);
  EXPECT_GT(first.delta_bic, churning->delta_bic + 10.0);
  const auto stribeck = find("stribeck_friction");
  ASSERT_NE(stribeck, x.candidates.end());
  EXPECT_GT(stribeck->delta_bic, 10.0);
  EXPECT_GT(first.delta_bic_resolved, stribeck->delta_bic_resolved);
  EXPECT_EQ(x.look_alikes, std::vector<std::string>{"stribeck_friction"}) << x.verdict;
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

}  // namespace
}  // namespace emadiag
