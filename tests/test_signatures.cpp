// explain's physical signature tests (workbench/friction_signature.h, back_driven_signature.h) on
// residual rows built by hand: friction-like excess in every quadrant, one that follows the power
// flow instead, and a back-driven residual that does or does not follow the load torque.
#include <gtest/gtest.h>

#include <cmath>

#include "lib/random.h"
#include "workbench/back_driven_signature.h"
#include "workbench/friction_signature.h"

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
  // and no excess at all is no signature either
  EXPECT_FALSE(low_speed_friction_signature(rows_with([](double, double) { return 0.0; }), 1.0, 1.0)
                   .holds());
}

TEST(BackDrivenSignature, FollowsTheLoadTorqueWhereTheLoadBackDrives) {
  // back-driven rows (load x speed < 0) beyond 0.5 W at a lead of 1 mm / rad: |omega| > 0.5 rad/s
  const ModelFit f =
      rows_with([](double w, double F) { return w * F < 0 ? 0.2 * (F > 0 ? 1.0 : -1.0) : 0.0; });
  const BackDrivenSignature s = back_driven_signature(f, 1e-3, 0.5, 1.0);
  EXPECT_EQ(s.rows, 1500u);  // half of the velocity rows back-driven, 3/4 of those beyond 0.5 W
  EXPECT_TRUE(s.holds());
  EXPECT_NEAR(s.z, 0.2 * std::sqrt(1500.0), 4.0);
  const BackDrivenSignature none =
      back_driven_signature(rows_with([](double, double) { return 0.0; }), 1e-3, 0.5, 1.0);
  EXPECT_FALSE(none.holds());
}

}  // namespace
}  // namespace emadiag
