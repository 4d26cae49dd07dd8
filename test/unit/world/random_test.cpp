// floe::core::Rng: the engine is the standard's mt19937_64, the uniforms and
// normals are floe's own (platform-independent) transforms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "floe/core/angles.hpp"
#include "floe/core/random.hpp"

using floe::core::Rng;

TEST(Rng, EngineIsTheStandardMt19937_64) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  Rng rng(5489u);
  std::uint64_t v = 0;
  for (int i = 0; i < 10000; ++i) v = rng.next();
  EXPECT_EQ(v, 9981545732273789042ULL);
}

TEST(Rng, UniformAndBoxMullerFromTheEngineBits) {
  std::mt19937_64 engine(7);
  Rng rng(7);
  const double u1 = 1.0 - static_cast<double>(engine() >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  EXPECT_EQ(rng.normal(), r * std::cos(2.0 * floe::core::kPi * u2));
  EXPECT_EQ(rng.normal(), r * std::sin(2.0 * floe::core::kPi * u2));
  const double u3 = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  EXPECT_EQ(rng.uniform(), u3);
}

TEST(Rng, NormalMoments) {
  Rng rng(11);
  const int n = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  // Standard errors: mean 1/sqrt(n) = 0.0022, variance sqrt(2/n) = 0.0032, E x^4 = 3 (se ~0.02).
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(var, 1.0, 0.015);
  EXPECT_NEAR(s4 / n, 3.0, 0.1);
}

TEST(Rng, DerivedSeedsAreDistinctAndStable) {
  using floe::core::derive_seed;
  EXPECT_EQ(derive_seed(1, "chla"), derive_seed(1, "chla"));
  EXPECT_NE(derive_seed(1, "chla"), derive_seed(1, "dvl"));
  EXPECT_NE(derive_seed(1, "chla"), derive_seed(2, "chla"));
}
