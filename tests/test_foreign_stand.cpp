// The foreign stand (datasets/foreign_stand): its own physics checked (energy conservation, the
// sensors' quantization and skew, determinism), then the workbench's loop on it as a user runs it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include <optional>
#include <ostream>

#include "datasets/foreign_stand/family.h"
#include "estimation/ema_identification.h"
#include "lib/io/recording_csv.h"
#include "tests/test_helpers.h"
#include "workbench/compare.h"
#include "workbench/explain.h"

namespace foreign_stand {
namespace {

Config short_case(const std::string& variation, const std::string& hidden,
                  Load load = Load::kSpring) {
  Case k;
  k.variation = variation;
  k.hidden = hidden;
  k.load = load;
  k.seconds = 2.5;  // a full sine period and a reversal at 1.25 s
  return case_config(k);
}

TEST(ForeignStand, ConservesEnergyAcrossItsStructures) {
  struct C {
    const char* variation;
    const char* hidden;
    Load load;
  };
  for (const C& c :
       {C{"reference", "none", Load::kSpring}, C{"reference", "cogging_torque", Load::kConstant},
        C{"sharp_power_flow", "efficiency_asymmetry", Load::kSpring},
        C{"stiction", "stribeck_friction", Load::kSpring},
        C{"staircase_current", "coulomb_friction", Load::kConstant},
        C{"reference", "backlash", Load::kSpring}, C{"reference", "churning_drag", Load::kSpring},
        C{"reference", "torque_ripple", Load::kSpring},
        C{"reference", "stroke_friction", Load::kConstant}}) {
    SCOPED_TRACE(std::string(c.variation) + "/" + c.hidden);
    const Record r = simulate(short_case(c.variation, c.hidden, c.load));
    EXPECT_GT(r.electrical_J, 100.0);
    EXPECT_LT(r.energy_imbalance(), 5e-5);  // measured: 1e-8, 1e-5 with the sharp switch
    EXPECT_GE(r.screw_loss_J, 0.0);         // the screw never gives energy back beyond the load's
    EXPECT_GE(r.friction_J, 0.0);
  }
}

TEST(ForeignStand, TheHiddenEffectsDissipateWhatTheyShould) {
  const Record none = simulate(short_case("reference", "none"));
  const Record dry = simulate(short_case("reference", "coulomb_friction"));
  // 0.08 N m against the shaft's travel: the integral of |omega| over the run
  double travel = 0;
  for (double w : none.velocity_rad_s) travel += std::abs(w) / none.sample_rate_hz;
  EXPECT_NEAR(dry.friction_J - none.friction_J, 0.08 * travel, 0.03 * 0.08 * travel);
  // a conservative cogging torque stores nothing over whole revolutions: what it took is back
  const Record cog = simulate(short_case("reference", "cogging_torque"));
  EXPECT_LT(std::abs(cog.cogging_J), 0.01);
}

TEST(ForeignStand, TracksItsCommandUnderBothLoads) {
  for (Load load : {Load::kSpring, Load::kConstant}) {
    const Record r = simulate(short_case("reference", "none", load));
    double e2 = 0;
    for (std::size_t k = 0; k < r.position_m.size(); ++k)
      e2 += std::pow(r.position_m[k] - r.position_cmd_m[k], 2);
    EXPECT_LT(std::sqrt(e2 / r.position_m.size()), 1e-3);  // within 1 mm of +-20 mm
  }
}

TEST(ForeignStand, QuantizedChannelsSitOnTheirConvertersSteps) {
  const Record r = simulate(short_case("quantized", "none"));
  for (double i : r.current_A) EXPECT_NEAR(i / 0.02, std::round(i / 0.02), 1e-6);
  for (double f : r.load_N) EXPECT_NEAR(f / 10.0, std::round(f / 10.0), 1e-6);
}

TEST(ForeignStand, ASkewOfOneSampleShiftsTheCurrentByOneSample) {
  Config straight = short_case("reference", "none"), skewed = straight;
  for (Config* c : {&straight, &skewed}) c->sensors = Sensors{0, 0, 0, 0, 0, 0};
  skewed.sensors.current_skew_samples = 1.0;
  const Record a = simulate(straight), b = simulate(skewed);
  for (std::size_t k = 0; k + 1 < a.current_A.size(); k += 97)
    EXPECT_DOUBLE_EQ(b.current_A[k], a.current_A[k + 1]) << k;
  EXPECT_EQ(a.velocity_rad_s, b.velocity_rad_s);
}

TEST(ForeignStand, AntiAliasFilterPassesTheMotionAndDelaysIt) {
  Config plain = short_case("reference", "none"), filtered = plain;
  for (Config* c : {&plain, &filtered}) c->sensors = Sensors{0, 0, 0, 0, 0, 0};
  filtered.sensors.anti_alias_hz = 800;
  const Record a = simulate(plain), b = simulate(filtered);
  // the 2nd-order Butterworth's low-frequency delay is sqrt(2) / (2 pi 800 Hz) = 0.28 ms: the
  // filtered speed is the plain one 0.84 samples late, to a small fraction of its swing
  const double lag = std::sqrt(2.0) / (2 * M_PI * 800) * a.sample_rate_hz;
  double e2 = 0, s2 = 0;
  for (std::size_t k = 1000; k < a.velocity_rad_s.size(); ++k) {
    const double late = a.velocity_rad_s[k] - lag * (a.velocity_rad_s[k] - a.velocity_rad_s[k - 1]);
    e2 += std::pow(b.velocity_rad_s[k] - late, 2), s2 += std::pow(a.velocity_rad_s[k], 2);
  }
  EXPECT_LT(std::sqrt(e2 / s2), 5e-3);
}

TEST(ForeignStand, SameSeedSameRecordAnotherSeedAnotherNoise) {
  const Record a = simulate(short_case("reference", "none"));
  const Record b = simulate(short_case("reference", "none"));
  Config other = short_case("reference", "none");
  other.run.seed = 2;
  const Record c = simulate(other);
  EXPECT_EQ(a.velocity_rad_s, b.velocity_rad_s);
  EXPECT_NE(a.velocity_rad_s, c.velocity_rad_s);
}

TEST(ForeignStand, UnknownNamesAreRefusedWithTheKnownOnes) {
  try {
    find_variation("warp_drive");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("staircase_current"), std::string::npos) << e.what();
  }
  EXPECT_THROW(find_hidden("gremlins"), std::invalid_argument);
}

// The workbench's loop (doc/workbench.md) on the foreign family, as a user runs it: the recording
// through the CSV reader, the base model identified on it, then explain.
namespace emadiag_on_foreign {

struct Verdict {
  emadiag::Recording recording;
  emadiag::EmaModel model;  ///< identified on the recording
  emadiag::Explanation explanation;
  bool identified = false;
  std::optional<std::string> missing_effect, sensor_fault_channel;
  std::string text, stribeck_evidence;
};

Verdict user_loop(const Case& k, const std::string& dir,
                  const std::vector<std::string>& first_effects = {}) {
  const std::string path = dir + "/" + k.variation + "." + k.hidden + ".csv";
  write_csv(simulate(case_config(k)), path, case_metadata(k));
  std::vector<std::string> notices;
  const emadiag::Recording r = emadiag::read_recording_csv({path}, &notices);
  const emadiag::IdentificationResult m1 =
      emadiag::identify_parameters(emadiag::EmaModel(first_effects), {r});
  Verdict v;
  v.recording = r;
  v.model = m1.model;
  v.identified = m1.summary.converged();
  const emadiag::Explanation x = emadiag::explain_residual(m1.model, {r});
  v.explanation = x;
  v.missing_effect = x.missing_effect;
  v.sensor_fault_channel = x.sensor_fault_channel;
  v.text = x.verdict;
  for (const emadiag::CandidateEffect& c : x.candidates)
    if (c.effect == "stribeck_friction") v.stribeck_evidence = c.evidence;
  return v;
}

// The speed's fit over compare's 0.1 s horizon [%].
double speed_fit(const emadiag::EmaModel& m, const emadiag::Recording& r) {
  for (const emadiag::ChannelComparison& c : emadiag::compare_model(m, {r}).channels)
    if (c.channel == "velocity") return c.horizon_fit_percent;
  return std::nan("");
}

// On every variation and both loads, a nominal recording (nothing hidden, 20 s) identified with
// the power flow's switch fitted (doc/workbench.md's first step on a rig of one's own) and
// explained names no effect and no sensor fault: explain must not invent physics for structure
// the base model lacks (a current loop, skew, filters, quantization, another thermal path).
struct NominalCase {
  std::string variation;
  Load load;
};
void PrintTo(const NominalCase& c, std::ostream* os) {
  *os << c.variation << (c.load == Load::kSpring ? " spring" : " constant");
}
class NominalForeignRecording : public ::testing::TestWithParam<NominalCase> {};

TEST_P(NominalForeignRecording, IsExplainedByNothing) {
  emadiag::testing::TempDir dir("foreign-nominal-" + GetParam().variation);
  Case k;
  k.variation = GetParam().variation;
  k.load = GetParam().load;
  k.seconds = 20;
  const Verdict v = user_loop(k, dir.path().string(), {"power_flow_switch"});
  EXPECT_TRUE(v.identified);
  EXPECT_FALSE(v.missing_effect) << v.text;
  EXPECT_FALSE(v.sensor_fault_channel) << v.text;
}

std::vector<NominalCase> nominal_cases() {
  std::vector<NominalCase> out;
  for (const Variation& v : variations())
    for (Load load : {Load::kSpring, Load::kConstant}) out.push_back({std::string(v.name), load});
  return out;
}
INSTANTIATE_TEST_SUITE_P(EveryVariation, NominalForeignRecording,
                         ::testing::ValuesIn(nominal_cases()), [](const auto& info) {
                           return info.param.variation +
                                  (info.param.load == Load::kSpring ? "_spring" : "_constant");
                         });

// A sharper power-flow switch than the base model's, nothing hidden: its misfit near the
// reversals is taken by a refit of Stribeck friction (+942 dBIC), but the residual there is not
// friction-like in every quadrant of speed and power, so Stribeck friction is not named.
TEST(ForeignSharpSwitch, ItsMisfitNearTheReversalsIsNotCalledStribeckFriction) {
  emadiag::testing::TempDir dir("foreign-sharp");
  Case k;
  k.variation = "sharp_power_flow";
  const Verdict v = user_loop(k, dir.path().string());
  ASSERT_TRUE(v.identified);
  EXPECT_NE(v.missing_effect.value_or("none"), "stribeck_friction") << v.text;
  EXPECT_NE(v.stribeck_evidence.find("its signature does not hold"), std::string::npos)
      << v.stribeck_evidence;
}

// Dry friction on a band of the stroke, an effect the catalog lacks, under a spring-load sine
// (20 s), the switch fitted: a back-driven efficiency's refit gains over the whole recording
// (dBIC +700), 95 % of it on the half of the stroke above the median rod position, where an
// effect of the actuator acts alike on both; so it is not named, and the verdict says where the
// model misfits: something at fixed rod positions, dry friction on a band of the stroke.
TEST(ForeignOutOfCatalog, StrokeFrictionIsNotNamedAsACatalogEffect) {
  emadiag::testing::TempDir dir("foreign-stroke");
  Case k;
  k.hidden = "stroke_friction";
  const Verdict v = user_loop(k, dir.path().string(), {"power_flow_switch"});
  ASSERT_TRUE(v.identified);
  EXPECT_FALSE(v.missing_effect) << v.text;
  EXPECT_FALSE(v.sensor_fault_channel) << v.text;
  EXPECT_EQ(v.explanation.kind, emadiag::VerdictKind::misfit_unexplained);
  ASSERT_FALSE(v.explanation.refused.empty());
  EXPECT_EQ(v.explanation.refused.front().effect, "efficiency_asymmetry");
  EXPECT_NE(v.explanation.refused.front().reason.find("of its refit's gain is on the half of the "
                                                      "stroke above"),
            std::string::npos)
      << v.explanation.refused.front().reason;
  EXPECT_NE(v.text.find("something acts at fixed rod positions"), std::string::npos) << v.text;
  EXPECT_NE(v.text.find("dry friction on a band of the stroke"), std::string::npos) << v.text;
  for (const emadiag::CandidateEffect& c : v.explanation.candidates)
    if (c.effect == "efficiency_asymmetry") {
      EXPECT_GT(c.delta_bic, 100.0);
    }
}

// doc/adding-an-effect.md's example on the foreign stand: c omega |omega| (2.3e-5 N m s^2) hidden
// under the spring-load sine (20 s), the switch fitted. explain names churning_drag (it named
// coulomb_friction before the catalog had it), and its refit predicts every held-out span better
// (measured: +62 % to +93 %). identify --add churning_drag then estimates the drag (measured
// 2.71e-5 +- 0.20e-5: with the viscous friction at rho = -0.99, the nearest this recording can
// separate the two) and raises the speed's 0.1 s fit (measured 99.00 % -> 99.67 %: its error
// falls by two thirds).
TEST(ForeignChurningDrag, IsNamedAndItsRefitPredictsTheSpeedBetter) {
  emadiag::testing::TempDir dir("foreign-churning");
  Case k;
  k.hidden = "churning_drag";
  const Verdict v = user_loop(k, dir.path().string(), {"power_flow_switch"});
  ASSERT_TRUE(v.identified);
  ASSERT_EQ(v.missing_effect.value_or("none"), "churning_drag") << v.text;
  EXPECT_TRUE(v.explanation.look_alikes.empty()) << v.text;  // Stribeck friction does not absorb it
  for (double gain : v.explanation.candidates.front().held_out_gains) EXPECT_GT(gain, 0.5);
  emadiag::EmaModel with = v.model;
  with.add_effect("churning_drag");
  const emadiag::IdentificationResult m2 = emadiag::identify_parameters(with, {v.recording});
  ASSERT_TRUE(m2.summary.converged());
  EXPECT_NEAR(m2.model.parameter("churning_drag_Nm_s2_rad2"), 2.3e-5, 0.6e-5);
  const double before = speed_fit(v.model, v.recording), after = speed_fit(m2.model, v.recording);
  EXPECT_GT(after, before);
  EXPECT_LT(100.0 - after, 0.5 * (100.0 - before)) << before << " -> " << after;
}

// Stribeck friction (an exponential fall-off over 4 rad/s) hidden under the spring-load sine
// (20 s), the switch fitted. The sine reverses at the same rotor angles every cycle, so a spall's
// pulses placed there take the low-speed excess: its refit gains over the whole recording and on
// every held-out span, and explain once named a spall. A spall drags at every speed; outside the
// slowest quarter of the speed rows its refit gains nothing, so it is not named. Stribeck
// friction, its exponent tried at 1 and 2 and its speed refitted from the grid, is named
// (measured dBIC +82.6, held-out spans +31 to +84 %).
TEST(ForeignStribeckFriction, IsNamedAndNotCalledASpall) {
  emadiag::testing::TempDir dir("foreign-stribeck");
  Case k;
  k.hidden = "stribeck_friction";
  const Verdict all = user_loop(k, dir.path().string(), {"power_flow_switch"});
  ASSERT_TRUE(all.identified);
  EXPECT_EQ(all.missing_effect.value_or("none"), "stribeck_friction") << all.text;
  emadiag::ExplainOptions o;
  o.candidates = {"spall"};
  const emadiag::Explanation x = emadiag::explain_residual(all.model, {all.recording}, o);
  EXPECT_FALSE(x.missing_effect) << x.verdict;
  EXPECT_FALSE(x.sensor_fault_channel) << x.verdict;
  EXPECT_EQ(x.kind, emadiag::VerdictKind::misfit_unexplained) << x.verdict;
  ASSERT_EQ(x.candidates.size(), 1u);
  const emadiag::CandidateEffect& spall = x.candidates.front();
  ASSERT_TRUE(spall.refitted);
  EXPECT_GT(spall.delta_bic, 20.0) << spall.evidence;
  EXPECT_NE(spall.evidence.find("(all but the slowest quarter) its refit gains"), std::string::npos)
      << spall.evidence;
}

// Cogging of 24 periods a revolution at a phase of 0.7 rad (the foreign motor's), under the
// constant load (20 s, the switch fitted). The lead comes from the rod's travel (measured
// 0.0039999978 for 0.004; the one-step rows had put it 0.6 % low, which turned the ripple's phase
// by radians over the stroke), the screen tries the common period counts as a sine and a cosine:
// named at 24 (measured chi2 1006, dBIC +947, every held-out span +3.2 to +3.8 %). identify --add
// with that count held, as explain's next: line says, fits the amplitude and the phase (measured
// 0.0435 +- 0.0011 N m at 0.725 +- 0.023 rad) and raises the speed's 0.1 s fit.
TEST(ForeignCogging, ItsPeriodCountAndPhaseAreFoundAndNamed) {
  emadiag::testing::TempDir dir("foreign-cogging");
  Case k;
  k.hidden = "cogging_torque";
  k.load = Load::kConstant;
  const Verdict v = user_loop(k, dir.path().string(), {"power_flow_switch"});
  ASSERT_TRUE(v.identified);
  EXPECT_NEAR(v.model.parameter("screw_lead_m"), 0.004, 1e-5 * 0.004);
  ASSERT_EQ(v.missing_effect.value_or("none"), "cogging_torque") << v.text;
  const emadiag::CandidateEffect& c = v.explanation.candidates.front();
  ASSERT_EQ(c.chosen_shape.count("cogging_periods_per_rev"), 1u);
  EXPECT_EQ(c.chosen_shape.at("cogging_periods_per_rev"), 24.0);
  EXPECT_NE(v.text.find("refitted at 24 cogging_periods_per_rev"), std::string::npos) << v.text;
  for (double gain : c.held_out_gains) EXPECT_GT(gain, 0.01);
  emadiag::EmaModel with = v.model;
  with.add_effect("cogging_torque");
  emadiag::IdentificationOptions o;
  o.fixed = {"cogging_periods_per_rev"};
  with.parameters().set_value("cogging_periods_per_rev", 24.0);
  const emadiag::IdentificationResult m2 = emadiag::identify_parameters(with, {v.recording}, o);
  ASSERT_TRUE(m2.summary.converged());
  EXPECT_NEAR(m2.model.parameter("cogging_torque_Nm"), 0.04, 0.006);
  EXPECT_NEAR(m2.model.parameter("cogging_phase_rad"), 0.7, 0.1);
  EXPECT_GT(speed_fit(m2.model, v.recording), speed_fit(v.model, v.recording));
}

// 60 um of play the spring load holds the rod against one flank of: the rod crosses the gap
// mid-stroke, where the force changes sign, not at the reversals (20 s, the switch fitted). The
// play operator finds nothing (measured 0.0 um: it crosses at the reversals); the load's relay
// finds the play (measured 57.8 +- 0.1 um, 80 % of the parity's residual), explain names it, and
// identify --add backlash keeps that flank.
TEST(ForeignBacklash, APlayTheSpringHoldsIsNamedOnTheLoadsFlank) {
  emadiag::testing::TempDir dir("foreign-backlash");
  Case k;
  k.hidden = "backlash";
  const Verdict v = user_loop(k, dir.path().string(), {"power_flow_switch"});
  ASSERT_TRUE(v.identified);
  ASSERT_EQ(v.missing_effect.value_or("none"), "backlash") << v.text;
  EXPECT_NE(v.text.find("the rod crosses the gap where the force changes sign"), std::string::npos)
      << v.text;
  emadiag::EmaModel with = v.model;
  with.add_effect("backlash");
  const emadiag::IdentificationResult m2 = emadiag::identify_parameters(with, {v.recording});
  ASSERT_TRUE(m2.summary.converged());
  EXPECT_EQ(m2.model.parameter("backlash_flank"), 1.0);
  EXPECT_NEAR(m2.model.parameter("backlash_m"), 6e-5, 6e-6);
}

// The sharp switch under a spring load, nothing hidden, its width and centre fitted in the first
// identify (doc/model.md, power_flow_switch): nothing is named.
TEST(ForeignSharpSwitch, WithTheSwitchFittedNothingIsNamed) {
  emadiag::testing::TempDir dir("foreign-sharp-fitted");
  Case k;
  k.variation = "sharp_power_flow";
  const Verdict v = user_loop(k, dir.path().string(), {"power_flow_switch"});
  ASSERT_TRUE(v.identified);
  EXPECT_FALSE(v.missing_effect) << v.text;
  EXPECT_FALSE(v.sensor_fault_channel) << v.text;
}

// A recording without its load channel (no load cell), as a user's rig gives it.
emadiag::Recording without_load(emadiag::Recording r) {
  for (emadiag::RateGroup& g : r.groups)
    std::erase_if(g.channels(), [](const emadiag::Channel& c) { return c.name == "load"; });
  return r;
}

double estimate(const emadiag::IdentificationResult& r, const std::string& name) {
  for (const emadiag::ParameterEstimate& e : r.parameters)
    if (e.name == name) return e.value;
  ADD_FAILURE() << "no parameter " << name;
  return NAN;
}

// The foreign stand's spring load (6000 N at 20 mm: 3e5 N/m), its load channel removed: with
// unmeasured_load the model estimates the load as F0 + k x with the actuator. The torque balance
// alone holds for any common scale of K_t, J, friction and load, so the torque constant is held
// (with the note) unless the datasheet gives it; given it, the spring and the mechanics come out
// as the fit with the measured load finds them. The triangle's constant-speed ramps separate the
// spring from the inertia (a sine's single frequency makes them nearly collinear).
TEST(ForeignUnmeasuredLoad, TheSpringIsEstimatedWithTheActuator) {
  emadiag::testing::TempDir dir("foreign-unmeasured-load");
  Case k;
  k.profile = Profile::kTriangle;
  k.seconds = 10;
  const std::string path = dir.path().string() + "/triangle_spring.csv";
  write_csv(simulate(case_config(k)), path, case_metadata(k));
  const emadiag::Recording measured = emadiag::read_recording_csv({path});
  const emadiag::Recording unmeasured = without_load(measured);

  const emadiag::IdentificationResult with_cell =
      emadiag::identify_parameters(emadiag::EmaModel(), {measured});
  EXPECT_THROW(emadiag::identify_parameters(emadiag::EmaModel(), {unmeasured}),
               emadiag::InputError);

  const emadiag::EmaModel start({"unmeasured_load"});
  const emadiag::IdentificationResult scaled = emadiag::identify_parameters(start, {unmeasured});
  ASSERT_TRUE(scaled.converged());
  EXPECT_NE(std::find(scaled.held_undetermined.begin(), scaled.held_undetermined.end(),
                      "torque_constant_Nm_A"),
            scaled.held_undetermined.end());

  emadiag::IdentificationOptions datasheet;
  datasheet.fixed = {"torque_constant_Nm_A"};
  emadiag::EmaModel fixed = start;
  fixed.parameters().set_value("torque_constant_Nm_A", Plant{}.torque_constant_Nm_A);
  const emadiag::IdentificationResult r =
      emadiag::identify_parameters(fixed, {unmeasured}, datasheet);
  ASSERT_TRUE(r.converged());
  const double spring = foreign_stand::Run{}.peak_load_N / foreign_stand::Run{}.amplitude_m;
  EXPECT_NEAR(estimate(r, "unmeasured_load_stiffness_N_per_m"), spring, 0.01 * spring);
  EXPECT_NEAR(estimate(r, "unmeasured_load_N"), 0.0, 5.0);  // N; measured -1.2 +- 1.0 on 20 s
  for (const char* name : {"inertia_kg_m2", "efficiency", "viscous_friction_Nm_s_rad"})
    EXPECT_NEAR(estimate(r, name), estimate(with_cell, name), 0.01 * estimate(with_cell, name))
        << name;
  // the held scale: the same spring per unit torque constant
  EXPECT_NEAR(estimate(scaled, "unmeasured_load_stiffness_N_per_m") /
                  estimate(scaled, "torque_constant_Nm_A"),
              estimate(r, "unmeasured_load_stiffness_N_per_m") / Plant{}.torque_constant_Nm_A,
              0.01 * spring / Plant{}.torque_constant_Nm_A);
  const bool stated = std::any_of(r.cautions.begin(), r.cautions.end(), [](const std::string& c) {
    return c.find("has no load channel: the load is estimated as F = F0 + k x") !=
           std::string::npos;
  });
  EXPECT_TRUE(stated);

  // explain against the estimated load: nothing named on this nominal recording (as with the
  // load measured), the estimate among its cautions, and an effect through the screw's
  // efficiency (a scale of the load torque) cannot show.
  emadiag::ExplainOptions eo;
  eo.identification.fixed = {"torque_constant_Nm_A"};
  const emadiag::Explanation x = emadiag::explain_residual(r.model, {unmeasured}, eo);
  EXPECT_FALSE(x.missing_effect) << x.verdict;
  EXPECT_FALSE(x.sensor_fault_channel) << x.verdict;
  for (const emadiag::CandidateEffect& c : x.candidates) {
    if (c.effect != "efficiency_asymmetry" && c.effect != "ball_jam") continue;
    EXPECT_NE(c.evidence.find("a scale of the load torque"), std::string::npos)
        << c.effect << ": " << c.evidence;
  }
  const bool cautioned = std::any_of(x.cautions.begin(), x.cautions.end(), [](const auto& c) {
    return c.find("estimated by the model's unmeasured_load") != std::string::npos;
  });
  EXPECT_TRUE(cautioned);
}

// The base model's power-flow switch (1 W wide, centred where the screw's loss changes sign) is
// not this stand's (a tanh over 5 W centred at zero power: as the model's logistic, 2.5 W wide
// and centred -2.5 ln(1 / eta) W = -0.41 W at eta = 0.85). With power_flow_switch the fit finds
// both, and the torque constant and inertia, which the base model's switch drove 27 % off (the
// inertia), come out within 1 % and 3 % of the plant's. A constant load that opposes the motion
// crosses the switch at every reversal, from full driving down to zero power and back: the width
// is fitted there too (the centre, which trades with the efficiency there, is held); on a
// triangle, whose reversals take a few samples, the switch is not exercised and is held, with the
// note.
TEST(ForeignPowerFlowSwitch, ItsWidthAndCentreAreFittedWhereTheLoadCrossesIt) {
  emadiag::testing::TempDir dir("foreign-switch");
  Case k;
  k.seconds = 10;
  const auto identify = [&](const Case& c, const std::string& name) {
    const std::string path = dir.path().string() + "/" + name + ".csv";
    write_csv(simulate(case_config(c)), path, case_metadata(c));
    return emadiag::identify_parameters(emadiag::EmaModel({"power_flow_switch"}),
                                        {emadiag::read_recording_csv({path})});
  };
  const emadiag::IdentificationResult r = identify(k, "sine_spring");
  ASSERT_TRUE(r.converged());
  const Plant plant;
  const Structure structure;
  const double width = structure.power_flow_width_W / 2;
  EXPECT_NEAR(estimate(r, "power_flow_width_W"), width, 0.1 * width);
  const double centre = -estimate(r, "power_flow_width_W") * std::log(1 / plant.efficiency);
  EXPECT_NEAR(estimate(r, "power_flow_centre_W"), centre, 0.1);  // W; measured -0.43 on 20 s
  EXPECT_NEAR(estimate(r, "torque_constant_Nm_A"), plant.torque_constant_Nm_A,
              0.01 * plant.torque_constant_Nm_A);
  const double rod = plant.rod_mass_kg * std::pow(plant.lead_m / (2 * M_PI), 2);
  EXPECT_NEAR(estimate(r, "inertia_kg_m2"), plant.inertia_kg_m2 + rod,
              0.03 * (plant.inertia_kg_m2 + rod));
  EXPECT_NEAR(estimate(r, "efficiency"), plant.efficiency, 0.005);

  const auto held = [](const emadiag::IdentificationResult& f, const char* name) {
    return std::find(f.held_undetermined.begin(), f.held_undetermined.end(), name) !=
           f.held_undetermined.end();
  };
  k.load = Load::kConstant;
  const emadiag::IdentificationResult c = identify(k, "sine_constant");
  ASSERT_TRUE(c.converged());
  EXPECT_FALSE(held(c, "power_flow_width_W"));
  EXPECT_NEAR(estimate(c, "power_flow_width_W"), width, 0.15 * width);  // measured 2.30 W
  EXPECT_TRUE(held(c, "power_flow_centre_W"));

  k.profile = Profile::kTriangle;
  const emadiag::IdentificationResult t = identify(k, "triangle_constant");
  for (const char* name : {"power_flow_width_W", "power_flow_centre_W"})
    EXPECT_TRUE(held(t, name)) << name;
  const bool noted = std::any_of(t.warnings.begin(), t.warnings.end(), [](const std::string& w) {
    return w.find("so power_flow_switch is not exercised") != std::string::npos;
  });
  EXPECT_TRUE(noted);
}

}  // namespace emadiag_on_foreign

}  // namespace
}  // namespace foreign_stand
