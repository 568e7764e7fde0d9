// The foreign stand as a study's data source: its component faults and fast channels (energy,
// the phase currents' magnitude, a spall's impacts), its chunked runs, the catalog's scenarios on
// it (datasets/foreign_stand_run.h), the hybrid's model identified from it, and the study's stand
// split (doc/study.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "datasets/foreign_stand/family.h"
#include "datasets/foreign_stand_run.h"
#include "datasets/test_stand.h"
#include "lib/error.h"
#include "study/study.h"
#include "study/study_data.h"
#include "tests/test_helpers.h"

namespace foreign_stand {
namespace {

// 2.5 s of the reference under a constant 5 kN (the balls always carry the force), a fault from
// 1 s, with or without the fast channels.
Config faulted(ComponentFault kind, int fast_per_sample = 8) {
  Case k;
  k.load = Load::kConstant;
  k.seconds = 2.5;
  Config c = case_config(k);
  c.fault.kind = kind;
  c.fault.onset_s = 1.0;
  c.fast.per_sample = fast_per_sample;
  return c;
}

// The integral after the onset of |omega| and of |omega| |F| / F_ref (from the nominal run's
// noisy samples, as the plant's own speed and force are those to within their noise).
struct Travel {
  double shaft_rad = 0, loaded = 0;
};
Travel travel_after(const Record& r, double onset_s, double reference_N) {
  Travel t;
  for (std::size_t k = 0; k < r.velocity_rad_s.size(); ++k) {
    if (static_cast<double>(k) / r.sample_rate_hz < onset_s) continue;
    const double w = std::abs(r.velocity_rad_s[k]) / r.sample_rate_hz;
    t.shaft_rad += w;
    t.loaded += w * std::abs(r.load_N[k]) / reference_N;
  }
  return t;
}

TEST(ForeignStandFaults, AJamAndASpallDissipateWhatTheyShouldAndEnergyIsConserved) {
  const Record none = simulate(faulted(ComponentFault::kNone));
  const Record jam = simulate(faulted(ComponentFault::kBallJam));
  const Record spall = simulate(faulted(ComponentFault::kSpall));
  for (const Record* r : {&none, &jam, &spall}) EXPECT_LT(r->energy_imbalance(), 5e-5);
  const Fault f;
  const Travel t = travel_after(none, 1.0, f.spall_reference_N);
  // the jam's dry drag over the shaft's travel (its tanh sign loses little at these speeds); its
  // efficiency factor goes into the screw's loss
  EXPECT_NEAR(jam.friction_J - none.friction_J, f.jam_drag_Nm * t.shaft_rad,
              0.05 * f.jam_drag_Nm * t.shaft_rad);
  EXPECT_GT(jam.screw_loss_J, 1.2 * none.screw_loss_J);
  // a raised-cosine pulse over pulse_share of each crossing's spacing averages half its peak
  // there: 0.5 x 0.3 of the peak, in proportion to the force carried
  const double expected = f.spall_torque_Nm * 0.5 * f.spall_pulse_share * t.loaded;
  EXPECT_NEAR(spall.friction_J - none.friction_J, expected, 0.1 * expected);
}

TEST(ForeignStandFaults, ChunksAreTheWholeRunsSamples) {
  Config c = faulted(ComponentFault::kSpall);
  find_variation("skew_one_sample").apply(c);  // the skewed current comes a sample late
  const Record whole = simulate(c);
  std::vector<Record> parts;
  simulate(c, 0.1, [&](Record&& r) { parts.push_back(std::move(r)); });
  ASSERT_EQ(parts.size(), 25u);
  std::vector<double> current, accel_z;
  for (const Record& p : parts) {
    EXPECT_EQ(p.first_sample, static_cast<long>(current.size()));
    current.insert(current.end(), p.current_A.begin(), p.current_A.end());
    accel_z.insert(accel_z.end(), p.accel_z.begin(), p.accel_z.end());
  }
  EXPECT_EQ(current, whole.current_A);
  EXPECT_EQ(accel_z, whole.accel_z);
  EXPECT_EQ(whole.accel_z.size(), 8 * whole.current_A.size());
  EXPECT_EQ(parts.back().electrical_J, whole.electrical_J);  // the ledger comes with the last
}

TEST(ForeignStandFaults, TheFastChannelsLeaveTheSlowOnesAsTheyWere) {
  const Record slow = simulate(faulted(ComponentFault::kBallJam, 0));
  const Record both = simulate(faulted(ComponentFault::kBallJam, 8));
  EXPECT_TRUE(slow.accel_x.empty());
  EXPECT_EQ(slow.velocity_rad_s, both.velocity_rad_s);
  EXPECT_EQ(slow.current_A, both.current_A);
  EXPECT_EQ(slow.temp_nut_K, both.temp_nut_K);
  EXPECT_EQ(both.fast_rate_hz, 24000.0);
}

TEST(ForeignStandFaults, ThePhaseCurrentsMagnitudeIsTheTorqueCurrent) {
  Config c = faulted(ComponentFault::kNone);
  c.sensors.current_noise_A = 0;
  c.fast.phase_noise_A = 0;
  const Record r = simulate(c);
  double worst = 0;
  for (std::size_t k = 0; k < r.current_A.size(); ++k) {
    const std::size_t j = 8 * k;  // the fast sample at the slow sample's step
    const double m = std::sqrt(
        2.0 / 3.0 *
        (r.phase_a[j] * r.phase_a[j] + r.phase_b[j] * r.phase_b[j] + r.phase_c[j] * r.phase_c[j]));
    worst = std::max(worst, std::abs(m - std::abs(r.current_A[k])));
  }
  EXPECT_LT(worst, 1e-9);
}

// The standard deviation of accel_z over [from, to) s.
double accel_sd(const Record& r, double from, double to) {
  const auto a = static_cast<std::size_t>(from * r.fast_rate_hz),
             b = static_cast<std::size_t>(to * r.fast_rate_hz);
  const double n = static_cast<double>(b - a);
  const double mean = std::accumulate(r.accel_z.begin() + a, r.accel_z.begin() + b, 0.0) / n;
  double s2 = 0;
  for (std::size_t j = a; j < b; ++j) s2 += std::pow(r.accel_z[j] - mean, 2);
  return std::sqrt(s2 / n);
}

TEST(ForeignStandFaults, ASpallShakesTheStructureFromItsOnset) {
  const Record none = simulate(faulted(ComponentFault::kNone));
  const Record spall = simulate(faulted(ComponentFault::kSpall));
  // the same motion before and after 1 s (a sine's half periods): the nominal level holds
  EXPECT_NEAR(accel_sd(none, 1.25, 2.5) / accel_sd(none, 0.0, 1.25), 1.0, 0.25);
  EXPECT_GT(accel_sd(spall, 1.25, 2.5), 2.0 * accel_sd(none, 1.25, 2.5));
  EXPECT_NEAR(accel_sd(spall, 0.2, 0.9), accel_sd(none, 0.2, 0.9), 1e-12);  // before the onset
}

}  // namespace
}  // namespace foreign_stand

namespace emadiag {
namespace {

using testing::TempDir;

TEST(ForeignScenario, StreamsTheTestStandsChannelsWithItsSensorFault) {
  const TestCondition cond = parse_scenario("sine-constant-low-nominal").condition;
  const Recording nominal = foreign_scenario_recording("reference", {cond, "nominal", 4.0, 2.0}, 7);
  const Recording biased = foreign_scenario_recording("reference", {cond, "tc_bias", 4.0, 2.0}, 7);
  const std::vector<RateGroupLayout> layouts = test_stand_layouts(TestStandConfig{});
  ASSERT_EQ(nominal.groups.size(), 2u);
  for (std::size_t g = 0; g < 2; ++g) {
    EXPECT_EQ(nominal.groups[g].sample_rate_hz(), layouts[g].sample_rate_hz);
    ASSERT_EQ(nominal.groups[g].channels().size(), layouts[g].names.size());
    for (std::size_t k = 0; k < layouts[g].names.size(); ++k)
      EXPECT_EQ(nominal.groups[g].channels()[k].name, layouts[g].names[k]);
  }
  EXPECT_EQ(nominal.groups[0].size(), 12000u);
  ASSERT_NE(nominal.metadata.find("variation"), nullptr);
  EXPECT_EQ(*nominal.metadata.find("variation"), "reference");
  // the same run; the bias (the papers' 100 % of the pre-onset peak-to-peak, with its own
  // noise) only on temp_nut and only from the onset
  const auto& a = nominal.channel("temp_nut").samples;
  const auto& b = biased.channel("temp_nut").samples;
  const auto [lo, hi] = std::minmax_element(a.begin(), a.begin() + 6000);
  double offset = 0;
  for (std::size_t k = 0; k < 12000; ++k)
    if (k < 6000)
      EXPECT_EQ(a[k], b[k]) << k;
    else
      offset += (b[k] - a[k]) / 6000.0;
  EXPECT_NEAR(offset, *hi - *lo, 0.05 * (*hi - *lo));
  EXPECT_EQ(nominal.channel("current").samples, biased.channel("current").samples);
}

TEST(ForeignScenario, AnUnknownVariationIsAnInputErrorNamingTheKnown) {
  const TestCondition cond = parse_scenario("sine-constant-low-nominal").condition;
  try {
    foreign_scenario_recording("warp_drive", {cond, "nominal", 2.0, 1.0}, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("housing_node"), std::string::npos) << e.what();
  }
}

StudyConfig small_foreign_study() {
  StudyConfig c = StudyConfig::quick();
  c.stand = "foreign/reference";
  return c;
}

// The hybrid's model from the foreign stand's nominal runs, as a user of that rig identifies
// it: the datasheet's lead and thermal values, the mechanics free. Known: K_t 0.36 N m/A, the
// shaft's 3.1e-4 kg m^2 plus the rod's 3 kg at (4 mm / 2 pi)^2, efficiency 0.85, 2e-3 N m s/rad.
TEST(ForeignStudy, TheHybridsModelIsIdentifiedFromTheForeignStandsOwnRuns) {
  std::string summary;
  const EmaModel m = identify_study_model(small_foreign_study(), &summary);
  const ParameterSet& p = m.parameters();
  EXPECT_EQ(p.value("screw_lead_m"), 0.004);  // from its datasheet, held
  EXPECT_NEAR(p.value("torque_constant_Nm_A"), 0.36, 0.01 * 0.36);
  EXPECT_NEAR(p.value("inertia_kg_m2"), 3.1e-4 + 3.0 * std::pow(0.004 / (2 * M_PI), 2), 3e-6);
  EXPECT_NEAR(p.value("efficiency"), 0.85, 0.01);
  EXPECT_NEAR(p.value("viscous_friction_Nm_s_rad"), 2e-3, 0.2e-3);
  EXPECT_NE(summary.find("of foreign/reference"), std::string::npos) << summary;
}

// The error validate() gives the configuration, "" for none.
std::string validation_error(const StudyConfig& c) {
  try {
    c.validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string stand_error(const std::string& stand, const std::vector<std::string>& tests,
                        const std::vector<std::string>& splits) {
  StudyConfig c = StudyConfig::defaults();
  c.stand = stand, c.test_stands = tests, c.splits = splits;
  return validation_error(c);
}

TEST(ForeignStudy, StandNamesAndTheStandSplitAreChecked) {
  EXPECT_NE(stand_error("foreign/warp", {}, {"load"}).find("'data.stand': 'foreign/warp'"),
            std::string::npos);
  EXPECT_NE(stand_error("rig", {}, {"load"}).find("stiction"), std::string::npos);
  EXPECT_NE(stand_error(kTestStand, {}, {"stand"}).find("data.test_stands, which is empty"),
            std::string::npos);
  EXPECT_NE(stand_error(kTestStand, {"foreign/reference"}, {"load"})
                .find("add \"stand\" to splits.names"),
            std::string::npos);
  EXPECT_NE(stand_error(kTestStand, {kTestStand}, {"stand"}).find("is the study's stand"),
            std::string::npos);
  EXPECT_EQ(stand_error("foreign/housing_node", {kTestStand}, {"stand", "load"}), "");
  // the default study's caches stay valid: its data key names no stand
  EXPECT_EQ(StudyConfig::defaults().data_key(),
            "v1 seed=1 duration=180 onset=90 identification=10");
  EXPECT_NE(small_foreign_study().data_key().find("stand=foreign/reference"), std::string::npos);
}

TEST(ForeignStudy, TheStandSplitTrainsOnOneStandAndTestsOnTheOthers) {
  StudyConfig c = small_foreign_study();
  c.conditions = {parse_scenario("sine-constant-low-nominal").condition};
  c.test_stands = {kTestStand};
  c.splits = {"stand", "time_blocks"};
  c.duration_s = 24, c.onset_s = 12, c.identification_s = 4;
  c.networks = 2, c.epochs = 20, c.sweeps.clear();
  TempDir dir("foreign-study");
  const StudyResult r = run_study(c, dir.path().string());
  ASSERT_EQ(r.splits.size(), 2u);
  EXPECT_EQ(r.splits[0].split, "stand:test_stand");
  const PipelineResult& stand = r.splits[0].hybrid;
  ASSERT_EQ(stand.per_condition.size(), 1u);
  EXPECT_EQ(stand.per_condition[0].condition, "sine-constant-low");  // the test stand's windows
  // time_blocks: the foreign stand's own windows, half each way
  ASSERT_EQ(r.splits[1].hybrid.per_condition.size(), 1u);
  EXPECT_EQ(r.splits[1].hybrid.per_condition[0].condition, "foreign/reference:sine-constant-low");
  // every labelled window of the foreign stand trains the stand split: 7 branches of the 24 s
  // grid's 47 windows, less the straddling one of each fault branch (6)
  EXPECT_EQ(stand.train_windows, 7u * 47u - 6u);
  EXPECT_EQ(stand.test_windows, stand.train_windows);
  EXPECT_TRUE(
      std::filesystem::exists(dir.file("cache/foreign_reference-sine-constant-low.windows.csv")));
}

std::string model_error(const std::string& stand, const std::vector<std::string>& effects,
                        const std::vector<std::string>& models) {
  StudyConfig c = StudyConfig::defaults();
  c.stand = stand, c.effects = effects, c.models = models;
  return validation_error(c);
}

TEST(StudyModels, KindsAndEffectsAreChecked) {
  const std::string foreign = "foreign/reference";
  EXPECT_NE(model_error(kTestStand, {}, {"oracle"}).find("'hybrid.models': 'oracle' is not"),
            std::string::npos);
  EXPECT_NE(model_error(foreign, {}, {"true"}).find("no true model"), std::string::npos);
  EXPECT_NE(model_error(kTestStand, {}, {"identified_with_effects"}).find("data.effects"),
            std::string::npos);
  EXPECT_NE(model_error(kTestStand, {}, {}).find("no models"), std::string::npos);
  EXPECT_NE(model_error(kTestStand, {}, {"datasheet", "datasheet"}).find("listed twice"),
            std::string::npos);
  EXPECT_NE(model_error(kTestStand, {"spall"}, {"identified"}).find("a component fault"),
            std::string::npos);
  EXPECT_NE(model_error(kTestStand, {"warp"}, {"identified"}).find("'data.effects'"),
            std::string::npos);
  EXPECT_NE(model_error(foreign, {"power_flow_switch"}, {"identified"})
                .find("the foreign stand cannot hide 'power_flow_switch'"),
            std::string::npos);
  EXPECT_EQ(model_error(kTestStand, {"power_flow_switch"}, {"true", "identified"}), "");
  EXPECT_EQ(model_error(foreign, {"coulomb_friction"},
                        {"identified", "identified_with_effects", "datasheet"}),
            "");
}

// 0.08 N m of Coulomb friction hidden in the foreign stand: the held-out fit ranks the models as
// their quality, and the effect identified comes out near the stand's.
TEST(StudyModels, TheHeldOutFitRanksTheModelsByTheirQuality) {
  StudyConfig c = small_foreign_study();
  c.effects = {"coulomb_friction"};
  c.duration_s = 30, c.onset_s = 20;
  std::map<std::string, double> fit;
  EmaModel with;
  for (const char* kind : {"identified", "identified_with_effects", "datasheet"}) {
    std::string summary;
    const EmaModel m = study_model_of_kind(c, kind, &summary);
    fit[kind] = study_model_fit_percent(c, m, c.stand);
    if (std::string(kind) == "identified_with_effects") with = m;
  }
  // measured: 99.0, 96.9 and -208 %
  EXPECT_GT(fit["identified_with_effects"], fit["identified"] + 1.0);
  EXPECT_GT(fit["identified"], 90.0);
  EXPECT_LT(fit["datasheet"], 0.0);  // K_t 0.5 for 0.36: worse than the run's mean speed
  // the stand's tanh(omega / 0.3 rad/s) is not the model's switch: within 30 %
  EXPECT_NEAR(with.parameters().value("coulomb_friction_Nm"), 0.08, 0.3 * 0.08);
}

TEST(StudyModels, TheTestStandsTrueModelIsItsTruth) {
  StudyConfig c = StudyConfig::quick();
  c.effects = {"coulomb_friction"};
  std::string summary;
  const EmaModel m = study_model_of_kind(c, "true", &summary);
  const EmaModel truth({"coulomb_friction"});
  EXPECT_EQ(m.parameters().values(), truth.parameters().values());
  EXPECT_TRUE(m.has_effect("coulomb_friction"));
  EXPECT_GT(study_model_fit_percent(c, m, kTestStand), 99.0);
}

}  // namespace
}  // namespace emadiag
