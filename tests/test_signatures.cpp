// explain's physical signature test (workbench/friction_signature.h) and its misfit shapes on
// residual rows built by hand: friction-like excess in every quadrant, one that follows the power
// flow instead, and torque shapes of the operating point recovered with their amplitudes.
#include <gtest/gtest.h>

#include <cmath>

#include "lib/random.h"
#include "workbench/friction_signature.h"
#include "workbench/misfit_shapes.h"

namespace emadiag {
namespace {

// 4000 velocity rows at speeds in (-2, 2) rad/s and loads of +-1 kN, residual = excess(speed,
// load) + unit noise (seeded), and 1000 position rows that the tests must pass over.
ModelFit rows_with(double (*excess)(double speed, double load)) {
  ModelFit f;
  Rng rng(7);
  const int n = 4000;
  f.r.resize(n + 1000);
  for (int k = 0; k < n + 1000; ++k) {
    ResidualRow row;
    row.channel = k < n ? "velocity" : "position";
    row.speed = -2.0 + 4.0 * (k % 400 + 0.5) / 400.0;
    row.load = (k / 400) % 2 ? 1000.0 : -1000.0;
    f.rows.push_back(row);
    f.r[k] = (k < n ? excess(row.speed, row.load) : -5.0) + rng.normal();
  }
  return f;
}

TEST(FrictionSignature, HoldsForExcessFrictionWithTheSignOfTheSpeed) {
  const ModelFit f = rows_with([](double w, double) { return 0.3 * (w > 0 ? 1.0 : -1.0); });
  const FrictionSignature s = low_speed_friction_signature(f, 1.0, 1.0);
  EXPECT_TRUE(s.holds());
  for (const FrictionQuadrant& q : s.quadrants) {
    EXPECT_EQ(q.rows, 500u);  // |omega| < 1 of (-2, 2): half the rows, a quarter each
    EXPECT_NEAR(q.mean_excess, 0.3, 4.0 / std::sqrt(500.0));
  }
  // z of a mean 0.3 over unit noise on 2000 rows: 0.3 sqrt(2000) = 13.4
  EXPECT_NEAR(s.z_all, 13.4, 4.0);
  // a smaller effective fraction widens the error: z scales with sqrt(f)
  EXPECT_NEAR(low_speed_friction_signature(f, 1.0, 0.25).z_all, 0.5 * s.z_all, 1e-9);
}

TEST(FrictionSignature, FailsForAnExcessThatFollowsThePowerFlow) {
  // friction-like while the motor drives the load, the opposite while the load back-drives it
  const ModelFit f = rows_with(
      [](double w, double F) { return 0.3 * (w * F > 0 ? 1.0 : -1.0) * (w > 0 ? 1.0 : -1.0); });
  const FrictionSignature s = low_speed_friction_signature(f, 1.0, 1.0);
  EXPECT_FALSE(s.holds());
  EXPECT_EQ(s.most_contrary().power_sign, -1);
  EXPECT_LT(s.most_contrary().z, -3.0);
  // a quadrant the recording barely visits does not count: the back-driven rows kept only while
  // |omega| < 0.05 (a constant load's reversal), there anti-friction
  ModelFit rare = rows_with([](double w, double F) {
    return w * F > 0 ? 0.3 * (w > 0 ? 1.0 : -1.0) : -3.0 * (w > 0 ? 1.0 : -1.0);
  });
  for (std::size_t k = 0; k < rare.rows.size(); ++k)
    if (rare.rows[k].speed * rare.rows[k].load < 0 && std::abs(rare.rows[k].speed) > 0.05)
      rare.rows[k].channel = "position";
  const FrictionSignature r = low_speed_friction_signature(rare, 1.0, 1.0);
  EXPECT_LT(std::min(r.quadrants[1].z, r.quadrants[3].z), -3.0);  // there, and contrary
  EXPECT_LT(r.quadrants[1].rows + r.quadrants[3].rows, 100u);
  EXPECT_TRUE(r.holds());
  // and no excess at all is no signature either
  EXPECT_FALSE(low_speed_friction_signature(rows_with([](double, double) { return 0.0; }), 1.0, 1.0)
                   .holds());
}

}  // namespace
}  // namespace emadiag

namespace emadiag {
namespace {

// Speed rows of a 1 Hz sine of 50 rad/s amplitude sampled at 3 kHz for 4 s, the model's own
// column a viscous-like omega, and a residual made of a known torque through the one-step
// sensitivity h / (J sigma) plus Gaussian noise of the given scale.
ModelFit sine_rows(double (*torque)(double speed, double position), double noise) {
  constexpr double kJ = 2e-4, kSigma = 0.1, kH = 1.0 / 3000;
  const int n = 12000;
  ModelFit f;
  f.sigma["velocity"] = kSigma;
  f.r.resize(n);
  f.J.resize(n, 1);
  Rng rng(3);
  for (int k = 0; k < n; ++k) {
    ResidualRow row;
    row.channel = "velocity";
    const double t = k * kH;
    row.speed = 50 * std::sin(2 * M_PI * t);
    row.acceleration = 50 * 2 * M_PI * std::cos(2 * M_PI * t);
    row.position = -0.02 * std::cos(2 * M_PI * t);
    f.rows.push_back(row);
    f.J(k, 0) = row.speed;
    f.r[k] = torque(row.speed, row.position) * kH / (kJ * kSigma) + noise * rng.normal();
  }
  return f;
}

TEST(MisfitShapes, NamesAMissingSquareLawDragAndItsAmplitude) {
  const ModelFit f = sine_rows([](double w, double) { return 1e-5 * w * std::abs(w); }, 0.1);
  const std::vector<MisfitShape> m = screen_misfit_shapes(f, 1.0, 2e-4, 1.0 / 3000);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m[0].shape, "speed_squared");
  EXPECT_EQ(m[0].catalog_effect, "churning_drag");  // the effect that declares that shape
  // omega |omega| keeps about a fifth of its norm against omega on a sine: with noise 0.1 the
  // amplitude's standard error is 1.6e-7 N m s^2 (1.6 %)
  EXPECT_NEAR(m[0].amplitude_Nm, 1e-5, 0.05e-5);
}

TEST(MisfitShapes, NamesDryFrictionOnABandOfTheStrokeWithTheBand) {
  // 0.05 N m of dry friction where the rod is beyond 12 mm: the fifth band of -20..20 mm
  const ModelFit f = sine_rows(
      [](double w, double x) { return x >= 0.012 ? 0.05 * std::tanh(w / 0.5) : 0.0; }, 0.1);
  const std::vector<MisfitShape> m = screen_misfit_shapes(f, 1.0, 2e-4, 1.0 / 3000);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m[0].shape, "stroke_band_5");
  EXPECT_NE(m[0].words.find("12.0 to 20.0 mm"), std::string::npos) << m[0].words;
  EXPECT_NEAR(m[0].amplitude_Nm, 0.05, 0.005);
}

TEST(MisfitShapes, NothingMissingLeavesEveryShapeInsignificantMostly) {
  const ModelFit f = sine_rows([](double, double) { return 0.0; }, 1.0);
  const std::vector<MisfitShape> m = screen_misfit_shapes(f, 1.0, 2e-4, 1.0 / 3000);
  ASSERT_FALSE(m.empty());
  EXPECT_GT(m[0].p_value, 1e-3);  // the best of 11 chi2(1) draws: p ~ 0.05-1, below 1e-3 rarely
}

}  // namespace
}  // namespace emadiag
