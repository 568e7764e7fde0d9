#include <gtest/gtest.h>

#include <cmath>

#include "lib/random.h"

namespace emadiag {
namespace {

TEST(Rng, ZigguratNormalHasTheMomentsAndTailsOfTheStandardNormal) {
  Rng rng(2026);
  const int n = 4000000;
  double m1 = 0, m2 = 0, m4 = 0;
  int beyond_r = 0, beyond_1 = 0;
  for (int k = 0; k < n; ++k) {
    const double x = rng.normal();
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
    beyond_r += std::abs(x) > 3.442619855899;
    beyond_1 += std::abs(x) > 1.0;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  EXPECT_NEAR(m1, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(m2, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m4, 3.0, 5.0 * std::sqrt(96.0 / n));
  // Tail (past the ziggurat's base) and body probabilities against erfc.
  const double p_r = std::erfc(3.442619855899 / std::sqrt(2.0)),
               p_1 = std::erfc(1.0 / std::sqrt(2.0));
  EXPECT_NEAR(beyond_r / double(n), p_r, 5.0 * std::sqrt(p_r / n));
  EXPECT_NEAR(beyond_1 / double(n), p_1, 5.0 * std::sqrt(p_1 * (1 - p_1) / n));
}

TEST(Rng, SameSeedSameStreamDerivedStreamsDiffer) {
  Rng a(7), b(7);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(a.normal(), b.normal());
  EXPECT_NE(Rng(7).next(), Rng(8).next());
  EXPECT_EQ(Rng::derive(1, "sensor").next(), Rng::derive(1, "sensor").next());
  EXPECT_NE(Rng::derive(1, "sensor").next(), Rng::derive(1, "vibration").next());
}

TEST(Rng, GoldenStream) {
  // The generator is part of the simulator's determinism across platforms and versions: these
  // are xoshiro256++ (splitmix64-seeded with 1) and the ziggurat's first draw after it.
  Rng rng(1);
  EXPECT_EQ(rng.next(), 14971601782005023387ull);
  EXPECT_EQ(rng.normal(), -1.8628716329834898);
}

TEST(Rng, UniformIntCoversItsRangeEvenly) {
  Rng rng(3);
  int counts[9] = {};
  for (int k = 0; k < 90000; ++k) {
    const long v = rng.uniform_int(2, 10);
    ASSERT_GE(v, 2);
    ASSERT_LE(v, 10);
    ++counts[v - 2];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace emadiag
