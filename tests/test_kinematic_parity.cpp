// The kinematic parity (estimation/kinematic_parity.h): an axial play recovered from the LVDT
// against the integrated resolver speed, on a hand-made recording with an exactly known play and
// on the simulator's backlash; nothing found where there is no play.
#include <gtest/gtest.h>

#include <cmath>

#include "datasets/scenarios.h"
#include "estimation/ema_identification.h"
#include "estimation/kinematic_parity.h"
#include "lib/error.h"
#include "lib/random.h"

namespace emadiag {
namespace {

constexpr double kLead = 0.00508;  // m/rev, the catalog's default
constexpr double kRpr = kLead / (2.0 * M_PI);

// 10 s at 3 kHz of omega = W cos(2 pi 0.5 t); the rod follows the nut through a play `gap` (the
// play operator, started centred) with white LVDT noise `sigma`.
Recording sine_through_play(double gap, double sigma, std::uint64_t seed) {
  const double rate = 3000, W = 100;
  RateGroup g(rate, 0.0);
  Rng rng(seed);
  std::vector<double> x, w;
  double theta = 0, o = 0;
  for (int k = 0; k < 30000; ++k) {
    const double t = k / rate;
    const double omega = W * std::cos(M_PI * t);
    if (k > 0) {
      const double d = kRpr * 0.5 * (omega + w.back()) / rate;
      theta += d / kRpr;
      o = std::clamp(o + d, -0.5 * gap, 0.5 * gap);
    }
    w.push_back(omega);
    x.push_back(kRpr * theta - o + sigma * rng.normal());
  }
  g.add(Channel{"position", "m", x, 0, 0});
  g.add(Channel{"velocity", "rad_s", w, 0, 0});
  Recording r;
  r.groups.push_back(std::move(g));
  return r;
}

// The same sine under a spring load F = k x (k = 1e6 N/m, 20 N of load-cell noise) that holds the
// rod against one flank: rod = nut - (gap / 2) sign(F), so it crosses the gap mid-stroke.
Recording sine_against_a_spring(double gap, double sigma, std::uint64_t seed) {
  const double rate = 3000, W = 100, k_spring = 1e6, sigma_F = 20;
  RateGroup g(rate, 0.0);
  Rng rng(seed);
  std::vector<double> x, w, F;
  double theta = 0;  // theta = (W / pi) sin(pi t): the stroke's middle is 0
  for (int k = 0; k < 30000; ++k) {
    const double t = k / rate;
    const double omega = W * std::cos(M_PI * t);
    if (k > 0) theta += 0.5 * (omega + w.back()) / rate;
    w.push_back(omega);
    const double force = k_spring * kRpr * theta;
    x.push_back(kRpr * theta - 0.5 * gap * (force >= 0 ? 1.0 : -1.0) + sigma * rng.normal());
    F.push_back(force + sigma_F * rng.normal());
  }
  g.add(Channel{"position", "m", x, 0, 0});
  g.add(Channel{"velocity", "rad_s", w, 0, 0});
  g.add(Channel{"load", "N", F, 0, 0});
  Recording r;
  r.groups.push_back(std::move(g));
  return r;
}

TEST(KinematicParity, TheLeadFromTheRodsTravelIsTheTruthWhateverTheStart) {
  const Recording r = sine_through_play(0.0, 5e-6, 6);
  const KinematicLead a = kinematic_lead({r}, 1.03 * kLead), b = kinematic_lead({r}, 0.7 * kLead);
  EXPECT_NEAR(a.lead_m, kLead, 3.0 * a.stderr_m);
  EXPECT_LT(a.stderr_m, 1e-5 * kLead);  // 10 ppm from 10 s
  EXPECT_GT(a.stderr_m, 0.0);
  // linear in the start's lead but for the filter's gains (its walk scales with the lead)
  EXPECT_NEAR(b.lead_m, a.lead_m, 0.01 * a.stderr_m);
  EXPECT_NEAR(b.stderr_m, a.stderr_m, 0.01 * a.stderr_m);
}

TEST(KinematicParity, APlayTheLoadHoldsIsFoundOnTheLoadsFlank) {
  const Recording r = sine_against_a_spring(6e-5, 5e-6, 7);
  const KinematicParity best = kinematic_parity({r}, kLead, {}, {.flank = std::nullopt});
  EXPECT_EQ(best.flank, PlayFlank::load_force);
  EXPECT_NEAR(best.gap_m, 6e-5, 3.0 * best.gap_stderr_m);
  EXPECT_LT(best.gap_stderr_m, 1e-6);
  EXPECT_LT(std::abs(best.lag1_with), 0.05);  // white once the play is in
  // the play operator crosses at the reversals, not mid-stroke: it leaves most of the misfit
  const KinematicParity motion = kinematic_parity({r}, kLead, {}, {.flank = PlayFlank::motion});
  EXPECT_GT(motion.cost_with, 2.0 * best.cost_with);
  // where the play follows the motion, the motion's flank is kept
  Recording m = sine_through_play(2e-5, 5e-6, 8);
  m.groups[0].add(Channel{"load", "N", std::vector<double>(30000, 500.0), 0, 0});
  EXPECT_EQ(kinematic_parity({m}, kLead, {}, {.flank = std::nullopt}).flank, PlayFlank::motion);
}

TEST(KinematicParity, TheLoadsFlankWithoutALoadChannelIsAnInputError) {
  EXPECT_THROW(kinematic_parity({sine_through_play(2e-5, 5e-6, 9)}, kLead, {},
                                {.flank = PlayFlank::load_force}),
               InputError);
}

TEST(KinematicParity, RecoversAKnownPlayToItsStandardError) {
  const KinematicParity p = kinematic_parity({sine_through_play(2e-5, 5e-6, 3)}, kLead, {});
  EXPECT_NEAR(p.gap_m, 2e-5, 3.0 * p.gap_stderr_m);
  EXPECT_LT(p.gap_stderr_m, 2e-7);
  EXPECT_NEAR(p.sigma_m, 5e-6, 2e-7);
  EXPECT_LT(std::abs(p.lag1_with), 0.03);  // white once the play is in
  // before: a step at every reversal (the timing term takes the part of it that looks like omega)
  EXPECT_GT(p.lag1_without, 0.3);
  EXPECT_LT(p.cost_with, 0.52 * 30000);  // 1/2 chi2 on 30000 samples
}

TEST(KinematicParity, FindsNoPlayWhereThereIsNone) {
  const KinematicParity p = kinematic_parity({sine_through_play(0.0, 5e-6, 4)}, kLead, {});
  EXPECT_LT(p.gap_m, 2e-6);
  // the best play's gain is noise: under 10 on the chi-square scale with one parameter
  EXPECT_LT(2.0 * (p.cost_without - p.cost_with), 10.0);
}

TEST(KinematicParity, RecoversTheSimulatorsBacklash) {
  const Scenario s = parse_scenario("sine-spring-high-nominal");
  for (std::uint64_t seed : {1, 2}) {
    TestStandConfig c = scenario_config({s.condition, "nominal", 10.0, 5.0}, seed, {"backlash"});
    const KinematicParity p = kinematic_parity({simulate_recording(c)}, kLead, {});
    EXPECT_NEAR(p.gap_m, 2e-5, 0.02 * 2e-5) << seed;  // the catalog's default play
    EXPECT_LT(p.lag1_with, 0.05) << seed;
    EXPECT_LT(p.cost_with / p.cost_without, 0.7) << seed;
  }
}

TEST(KinematicParity, AGivenPlayIsUsedAsGiven) {
  const KinematicParity p = kinematic_parity({sine_through_play(2e-5, 5e-6, 5)}, kLead, 1e-5);
  EXPECT_DOUBLE_EQ(p.gap_m, 1e-5);
  EXPECT_GT(p.cost_with, p.cost_without * 0.2);
  EXPECT_EQ(p.gap_stderr_m, 0.0);
}

TEST(KinematicParity, WithoutPositionIdentifyHoldsThePlayAndSaysWhy) {
  const Scenario s = parse_scenario("sine-spring-high-nominal");
  Recording r =
      simulate_recording(scenario_config({s.condition, "nominal", 3.0, 5.0}, 1, {"backlash"}));
  for (RateGroup& g : r.groups) {
    auto& ch = g.channels();
    ch.erase(
        std::remove_if(ch.begin(), ch.end(), [](const Channel& c) { return c.name == "position"; }),
        ch.end());
  }
  EmaModel m;
  m.add_effect("backlash");
  IdentificationOptions o;
  o.fixed = {"ambient_temperature_K",      "nut_heat_capacity_J_K",
             "nut_thermal_resistance_K_W", "winding_heat_capacity_J_K",
             "winding_resistance_ohm",     "winding_thermal_resistance_K_W"};
  const IdentificationResult id = identify_parameters(m, {r}, o);
  EXPECT_DOUBLE_EQ(id.model.parameter("backlash_m"), 2e-5);  // the catalog default, held
  bool said = false;
  for (const std::string& w : id.warnings)
    said = said || w.find("backlash_m held fixed: the kinematic parity") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(KinematicParity, ARecordingWithoutPositionIsAnInputError) {
  Recording r;
  RateGroup g(3000, 0.0);
  g.add(Channel{"velocity", "rad_s", std::vector<double>(100, 1.0), 0, 0});
  r.groups.push_back(std::move(g));
  EXPECT_FALSE(has_kinematic_parity({r}));
  EXPECT_THROW(kinematic_parity({r}, kLead, {}), InputError);
}

}  // namespace
}  // namespace emadiag
