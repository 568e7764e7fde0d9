// Identification on the data a user brings: other units and rates, long and quantized recordings,
// inputs that jump within a sample, and the errors for stuck sensors, missing channels and corrupt
// values.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "datasets/scenarios.h"
#include "estimation/ema_identification.h"
#include "estimation/fit_usability.h"
#include "estimation/model_fit.h"
#include "identification_stands.h"
#include "lib/io/recording_csv.h"
#include "lib/numerics/noise_sigma.h"
#include "lib/random.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

using namespace testing;  // the stands (identification_stands.h) and TempDir

// 10 s of sine-spring-high written as CSV (slow group decimated from 24 kHz, SI or the papers'
// units) and read back, its mechanics identified.
IdentificationResult identify_from_csv(int slow_decimation, bool paper_units,
                                       const std::string& tag) {
  TestStandConfig c = stand("sine-spring-high-nominal", 10.0);
  c.slow_decimation = slow_decimation;
  testing::TempDir dir(tag);
  CsvRecordingSink sink(dir.file(""), tag, test_stand_csv_formats(paper_units));
  simulate_test_stand(c, sink);
  const std::string text = testing::read_text(sink.paths()[0]);
  EXPECT_NE(text.find(paper_units ? "load_lbf" : "load_N"), std::string::npos);
  EXPECT_NE(text.find(paper_units ? "temp_nut_F" : "temp_nut_K"), std::string::npos);
  const Recording r = read_recording_csv({sink.paths()[0]});
  EXPECT_EQ(r.groups[0].sample_rate_hz(), 24000.0 / slow_decimation);
  const EmaModel start;
  IdentificationResult res = identify_parameters(start, {r}, fitting_only(start, kMechanics));
  EXPECT_TRUE(res.converged()) << res.summary.message;
  return res;
}

TEST(Identification, PaperUnitsIdentifyTheSameParametersAsSi) {
  // The same run written in SI and in degF / lbf / in: only the unit conversion (and the written
  // decimals) differ, so must the estimates hardly at all.
  const IdentificationResult si = identify_from_csv(8, false, "si");
  const IdentificationResult paper = identify_from_csv(8, true, "paper");
  for (const std::string& n : kMechanics) {
    const double a = si.model.parameter(n), b = paper.model.parameter(n),
                 t = EmaModel().parameter(n);
    std::printf("%-28s SI %.7g, paper units %.7g (truth %.6g)\n", n.c_str(), a, b, t);
    EXPECT_NEAR(b, a, 1e-3 * std::abs(a)) << n;
    EXPECT_NEAR(a, t, 0.02 * t) << n;
  }
}

// The flags that say an estimate is less certain than its standard error (not the ones that say
// two parameters cannot be told apart).
bool flagged_as_unreliable(const ParameterEstimate& e) {
  return std::any_of(e.flags.begin(), e.flags.end(), [](const std::string& f) {
    return f.find("rests on a few instants") != std::string::npos ||
           f.find("depends on which outlying rows are left out") != std::string::npos ||
           f.find("rests on the input-noise model") != std::string::npos;
  });
}

TEST(Identification, OtherRatesIdentifyTheMechanicsOrFlagTheInertiaOnSineSpring) {
  // 1, 2, 4, 6 (paper units) and 8 kHz; 3 kHz is the case above. The defaults (input-noise
  // compensation, outlying rows left out) hold the lead, torque constant, efficiency and viscous
  // friction to 2 % at every rate, and the inertia at 2 to 8 kHz. On a sine with a spring load
  // the acceleration is proportional to the load, so the inertia's information is in the start
  // from rest and the power-flow switches, the steps the samples resolve worst: at 1 kHz it comes
  // out +8.7 % and is flagged (as resting on the input-noise model; the 8-seed test below).
  for (const int decimation : {24, 12, 6, 4, 3}) {
    const double rate = 24000.0 / decimation;
    const IdentificationResult r =
        identify_from_csv(decimation, decimation == 4, fmt::format("rate{}", decimation));
    for (const ParameterEstimate& e : r.parameters) {
      if (e.fixed) continue;
      const double t = EmaModel().parameter(e.name);
      const bool flagged = flagged_as_unreliable(e);
      std::printf("%5.0f Hz  %-28s %.7g (truth %.6g, %+.2f %%)%s%s\n", rate, e.name.c_str(),
                  e.value, t, 100 * (e.value / t - 1), flagged ? "  flagged: " : "",
                  flagged ? e.flags.back().c_str() : "");
      if (e.name == "inertia_kg_m2") {
        EXPECT_TRUE(flagged || std::abs(e.value - t) <= 0.02 * t) << rate << " Hz";
      } else if (std::find(kMechanics.begin(), kMechanics.end(), e.name) != kMechanics.end()) {
        EXPECT_NEAR(e.value, t, 0.02 * t) << e.name << " at " << rate << " Hz";
        // at 1 kHz the torque constant's information rests 24 % on the input-noise model since
        // the lead comes from the kinematics (with the lead in the one-step fit it was not
        // flagged), over the flag's 20 %: flagged, and still within 2 %
        if (!(rate == 1000.0 && e.name == "torque_constant_Nm_A")) {
          EXPECT_FALSE(flagged) << e.name << " at " << rate << " Hz";
        }
      }
    }
  }
}

// Sine-spring at 1 and 2 kHz over 8 seeds: the inertia scatters (+4 to +50 % on some seeds, 3-12
// standard errors) where the input-noise compensation cancels much of its information; every
// estimate is within 2 % of the truth or flagged, and the other four parameters within 2 %.
TEST(Identification, AtOneAndTwoKilohertzTheInertiaOnSineSpringIsRightOrFlagged) {
  const EmaModel start;
  int flagged = 0, within = 0;
  for (const int decimation : {24, 12}) {
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      TestStandConfig c = stand("sine-spring-high-nominal", 10.0, {}, seed);
      c.slow_decimation = decimation;
      const IdentificationResult r =
          identify_parameters(start, {slow_group_of(c)}, fitting_only(start, kMechanics));
      ASSERT_TRUE(r.converged()) << r.summary.message;
      for (const ParameterEstimate& e : r.parameters) {
        if (e.fixed) continue;
        const double t = start.parameter(e.name);
        const bool right = std::abs(e.value - t) <= 0.02 * t;
        if (e.name != "inertia_kg_m2") {
          EXPECT_TRUE(right) << e.name << " seed " << seed << " at " << 24000 / decimation;
          continue;
        }
        std::printf("%5d Hz seed %d: inertia %+6.2f %% (%4.1f standard errors)%s\n",
                    24000 / decimation, static_cast<int>(seed), 100 * (e.value / t - 1),
                    (e.value - t) / e.standard_error, flagged_as_unreliable(e) ? "  flagged" : "");
        EXPECT_TRUE(right || flagged_as_unreliable(e))
            << "seed " << seed << " at " << 24000 / decimation << " Hz";
        flagged += flagged_as_unreliable(e);
        within += right;
      }
    }
  }
  std::printf("inertia: %d of 16 within 2 %%, %d of 16 flagged\n", within, flagged);
  EXPECT_GE(within, 4);  // some seeds do pin it down at these rates
}

// On sine-constant-high (the load a square wave, the acceleration a sine: the inertia is in the
// bulk of the rows) every mechanical parameter comes within 2 % at 1, 4 and 10 kHz with the
// defaults, and the inertia unflagged (the lead and the torque constant are flagged as
// correlated at 4 and 10 kHz: only their ratio is sharp). Plain least squares (no compensation,
// every row kept) at 4 kHz puts the inertia 4.4 % high, the current's and load's noise (errors in
// variables): what the compensation removes.
TEST(Identification, OtherRatesIdentifyTheSameMechanicsOnSineConstant) {
  const auto identify = [](double fast_hz, int decimation, bool remedies) {
    TestStandConfig c = stand("sine-constant-high-nominal", 10.0);
    c.fast_rate_hz = fast_hz;
    c.slow_decimation = decimation;
    const Recording r = slow_group_of(c);
    const EmaModel start;
    IdentificationOptions o = fitting_only(start, kMechanics);
    if (!remedies) o.compensate_input_noise = false, o.outlier_sigma = 0.0;
    return identify_parameters(start, {r}, o);
  };
  for (const auto& [fast, decimation] :
       std::vector<std::pair<double, int>>{{24000.0, 24}, {24000.0, 6}, {20000.0, 2}}) {
    const IdentificationResult res = identify(fast, decimation, true);
    ASSERT_TRUE(res.converged()) << res.summary.message;
    for (const ParameterEstimate& e : res.parameters) {
      if (e.fixed) continue;
      const double t = EmaModel().parameter(e.name);
      std::printf("%5.0f Hz  %-28s %+.2f %%  (%d of %d rows left out)\n", fast / decimation,
                  e.name.c_str(), 100 * (e.value / t - 1), res.left_out_rows, res.rows);
      EXPECT_NEAR(e.value, t, 0.02 * t) << e.name << " at " << fast / decimation << " Hz";
      if (e.name == "inertia_kg_m2") {
        EXPECT_TRUE(e.flags.empty()) << e.flags.front();
      }
    }
  }
  const IdentificationResult plain = identify(24000.0, 6, false);
  const double J = plain.model.parameter("inertia_kg_m2"),
               t = EmaModel().parameter("inertia_kg_m2");
  std::printf("plain least squares at 4 kHz: inertia %+.2f %%\n", 100 * (J / t - 1));
  EXPECT_GT(J, 1.03 * t);
}

TEST(Identification, ALongSteadyRecordingDoesNotDriftTheInertia) {
  // 30 s of steady sine-spring motion after the start (seed 1, the mechanics): plain least
  // squares let the inputs' noise into the inertia, +7.0 % (and +17.5 % over 60 s); with the
  // defaults' compensation it stays within 2 % (+0.6 %).
  const Recording r = simulate("sine-spring-high-nominal", 30.0, {}, true, 1);
  const EmaModel start;
  IdentificationOptions o = fitting_only(start, kMechanics);
  const double t = start.parameter("inertia_kg_m2");
  const IdentificationResult defaults = identify_parameters(start, {r}, o);
  ASSERT_TRUE(defaults.converged()) << defaults.summary.message;
  o.compensate_input_noise = false;
  o.outlier_sigma = 0.0;
  const IdentificationResult plain = identify_parameters(start, {r}, o);
  const double J = defaults.model.parameter("inertia_kg_m2"),
               J_plain = plain.model.parameter("inertia_kg_m2");
  std::printf("inertia over 30 s: defaults %+.2f %%, plain least squares %+.2f %%\n",
              100 * (J / t - 1), 100 * (J_plain / t - 1));
  EXPECT_NEAR(J, t, 0.02 * t);
  EXPECT_GT(J_plain, 1.05 * t);
}

TEST(Identification, WarnsWhereTheInputsJumpWithinASample) {
  // A constant load flips with a triangle's speed at every reversal (1 s apart), faster than the
  // samples; a spring load on a sine does not, and the start from rest is one step only.
  const auto warned = [](const std::string& scenario) {
    IdentificationOptions o;
    o.solver.max_iterations = 1;  // the warning comes from the data, before the solver
    const IdentificationResult r =
        identify_parameters(EmaModel(), {simulate(scenario, 4.0, {}, false)}, o);
    return std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
      return w.find("jumps within one sample") != std::string::npos;
    });
  };
  EXPECT_TRUE(warned("triangle-constant-high-nominal"));
  EXPECT_FALSE(warned("sine-spring-high-nominal"));
  EXPECT_FALSE(warned("sine-constant-high-nominal"));
}

TEST(NoiseSigma, WhiteNoiseAndTheQuantizationFloor) {
  Rng rng(3);
  std::vector<double> white(20000), quantized(20000);
  for (std::size_t k = 0; k < white.size(); ++k) {
    white[k] = 0.1 * rng.normal() + std::sin(1e-3 * static_cast<double>(k));
    // a slow ramp logged in steps of 0.5: most samples equal the last, median |d2| = 0
    quantized[k] = 0.5 * std::round((1e-4 * static_cast<double>(k) + 0.01 * rng.normal()) / 0.5);
  }
  EXPECT_NEAR(noise_sigma(white), 0.1, 0.005);  // the robust estimate, untouched by the floor
  EXPECT_DOUBLE_EQ(noise_sigma(quantized), 0.5 / std::sqrt(12.0));
  EXPECT_EQ(noise_sigma(std::vector<double>(100, 300.0)), 1e-12);  // never changes: the floor
}

TEST(NoiseSigma, AMotionSampledSlowlyIsNotTakenForNoise) {
  // White noise of 0.01 on a sine whose curvature per sample, A (omega h)^2 = 1 * 0.3^2 = 0.09,
  // dominates the second differences: they estimate about 0.09 / sqrt(6) * 0.6745 * 1.48 ~ 0.03,
  // three times the noise; the third differences, where the motion shrinks by omega h = 0.3,
  // give the noise within 40 %.
  Rng rng(4);
  std::vector<double> slow(20000), white(20000);
  for (std::size_t k = 0; k < slow.size(); ++k) {
    slow[k] = std::sin(0.3 * static_cast<double>(k)) + 0.01 * rng.normal();
    white[k] = 0.1 * rng.normal() + std::sin(1e-3 * static_cast<double>(k));
  }
  const NoiseEstimate s = sensor_noise(slow);
  EXPECT_TRUE(s.motion_dominated);
  EXPECT_GT(s.from_second, 2.0 * s.from_third);
  EXPECT_DOUBLE_EQ(s.sigma, s.from_third);
  EXPECT_NEAR(s.sigma, 0.01, 0.004);
  const NoiseEstimate w = sensor_noise(white);
  EXPECT_FALSE(w.motion_dominated);
  EXPECT_NEAR(w.from_third / w.from_second, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(w.sigma, noise_sigma(white));
}

TEST(Identification, AQuantizedThermometerDoesNotOutweighTheMechanics) {
  // Both temperatures logged in whole degF (0.556 K steps), as a slow data logger writes them:
  // their second differences are mostly 0, and a noise estimate from them alone (1e-12 K) gave
  // the thermal rows 10^22 times their weight; the inertia came out 11 % off, "not determined".
  Recording r = simulate("sine-spring-high-nominal", 12.0);
  const double q = 5.0 / 9.0;
  for (const char* c : {"temp_motor", "temp_nut"})
    for (double& t : r.groups[0].channel(c).samples) t = q * std::round(t / q);
  IdentificationOptions o = fitting_only(EmaModel(), kMechanics);
  o.fixed.push_back("screw_lead_m");
  const IdentificationResult fit = identify_parameters(EmaModel(), {r}, o);
  EXPECT_TRUE(fit.summary.converged()) << fit.summary.message;
  EXPECT_NEAR(fit.model.parameter("inertia_kg_m2"), 2e-4, 0.02 * 2e-4);
  EXPECT_NEAR(fit.model.parameter("efficiency"), 0.9, 0.002);
}

TEST(Identification, AStuckSensorIsAnErrorNamingIt) {
  // A thermocouple reading 300 K throughout has no estimable noise (sigma 1e-12): its rows would
  // outweigh the rest by 10^20; identification names it instead of fitting to it.
  Recording r = simulate("sine-spring-high-nominal", 2.0);
  for (double& t : r.groups[0].channel("temp_nut").samples) t = 300.0;
  const std::string message = testing::error_of([&] { identify_parameters(EmaModel(), {r}); });
  EXPECT_NE(message.find("recording 1: temp_nut reads 300 at every sample"), std::string::npos)
      << message;
}

TEST(Identification, MissingChannelIsNamed) {
  Recording r = simulate("sine-spring-high-nominal", 1.0);
  RateGroup g(r.groups[0].sample_rate_hz(), 0.0);
  for (const Channel& c : r.groups[0].channels())
    if (c.name != "load") g.add(c);
  r.groups[0] = g;
  const std::string message = testing::error_of([&] { identify_parameters(EmaModel(), {r}); });
  EXPECT_NE(message.find("'load'"), std::string::npos) << message;
}

// The 2 s recording with one sample of `channel` set to `value`: identify (whose solver's start
// fails) and a fit of it must both end in an error that mentions every one of `expected`.
void expect_corrupt_sample_named(const std::string& channel, double value,
                                 const std::vector<std::string>& expected) {
  Recording r = simulate("sine-spring-high-nominal", 2.0);
  r.groups[0].channel(channel).samples[1500] = value;
  for (const auto& run : std::vector<std::function<void()>>{
           [&] { identify_parameters(EmaModel(), {r}); },
           [&] { evaluate_model_fit(EmaModel(), {r}, {}, IdentificationOptions{}); }}) {
    const std::string message = testing::error_of(run);
    for (const std::string& e : expected)
      EXPECT_NE(message.find(e), std::string::npos) << channel << ": " << message;
  }
}

TEST(Identification, ACorruptInputIsAnErrorNamingWhereItIs) {
  // One current sample with a stray exponent overflows the torque balance: the error says where
  // the inputs are largest.
  expect_corrupt_sample_named("current", 1e308, {"not finite", "|current [A]| 1e+308 at 0.5000 s"});
  // A measured position of 1e213 m leaves the model finite, but its residual's square overflows
  // the cost: the error names the channel and the time instead of printing a fit of -inf %.
  expect_corrupt_sample_named("position", -1e213,
                              {"recording 1, position near 0.50", "a corrupt value?"});
}

}  // namespace
}  // namespace emadiag
