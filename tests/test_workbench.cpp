// The workbench's comparison of the model with a recording: compare shows where a hidden effect
// acts (regimes, horizon), a parameter change against a healthy recording, adding an effect
// raises the fit, and the ledger keeps the versions.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "datasets/scenarios.h"
#include "datasets/sensor_faults.h"
#include "estimation/kinematic_parity.h"
#include "lib/io/recording_csv.h"
#include "lib/io/recording_sink.h"
#include "lib/split_text.h"
#include "test_helpers.h"
#include "workbench/explain.h"
#include "workbench/model_ledger.h"
#include "workbench/parameter_change.h"
#include "workbench/predictions_csv.h"
#include "workbench/workbench_report.h"
#include "workbench_recordings.h"

namespace emadiag {
namespace {

using testing::candidate;
using testing::hidden;
using testing::simulated;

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

// compare --predictions: one CSV row per residual row, the values exact (shortest round trip),
// and the fit % recomputed from the file's velocity rows is compare's.
TEST(Compare, ThePredictionsCsvHoldsEveryRowOfTheFitExactly) {
  const Comparison c = compare_model(EmaModel(), {hidden({})});
  std::istringstream in(predictions_csv(c.fit));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "recording,channel,time_s,unit,measured,predicted");
  std::size_t rows = 0;
  std::vector<double> y, yhat;
  std::vector<std::string_view> f;
  while (std::getline(in, line)) {
    split_text(line, ',', f);
    ASSERT_EQ(f.size(), 6u) << line;
    const ResidualRow& row = c.fit.rows.at(rows++);
    EXPECT_EQ(f[0], "1");
    EXPECT_EQ(f[1], row.channel);
    EXPECT_EQ(std::stod(std::string(f[2])), row.time_s);
    if (f[1] == "velocity") {
      EXPECT_EQ(f[3], "rad_s");
      y.push_back(std::stod(std::string(f[4]))), yhat.push_back(std::stod(std::string(f[5])));
    }
  }
  EXPECT_EQ(rows, c.fit.rows.size());
  const auto& [measured, modelled] = c.fit.channels.at("velocity");
  EXPECT_EQ(y, measured);
  EXPECT_EQ(yhat, modelled);
  for (const ChannelComparison& ch : c.channels)
    if (ch.channel == "velocity") {
      EXPECT_NEAR(fit_percent(y, yhat), ch.fit_percent, 1e-12);
    }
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
  EXPECT_NE(html.find("residual [\u00b5m]"), std::string::npos);  // the axis has its unit
  EXPECT_NE(html.find("speed residual mean by regime"), std::string::npos);
  // each channel whose fit % is below 0 gets its sentence: the nut thermometer on this warm stand
  // (-77 % for 0.011 K RMS), and no other
  int notes = 0;
  for (const ChannelComparison& ch : after.channels) {
    const bool noted = html.find("<p>" + ch.channel + ": a fit below 0 %") != std::string::npos;
    EXPECT_EQ(noted, ch.fit_percent < 0) << ch.channel << " " << ch.fit_percent;
    notes += noted;
  }
  EXPECT_EQ(notes, 1);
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
