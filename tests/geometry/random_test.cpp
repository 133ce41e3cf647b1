#include "strux/geometry/random.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace strux {
namespace {

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.Next(), b.Next()) << i;
}

TEST(Rng, DifferentSeedsDiffer) {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += a.Next() == b.Next();
  EXPECT_EQ(equal, 0);
  // Neighbouring seeds give unrelated first draws (the seed is hashed).
  EXPECT_NE(Rng(7).Below(1000), Rng(8).Below(1000));
}

/// The first values of seed 1, computed independently from the SplitMix64 definition: a change
/// of algorithm (or of seeding) changes every RANSAC hypothesis and every test fixture.
TEST(Rng, PinnedValuesForSeedOne) {
  Rng rng(1);
  EXPECT_EQ(rng.Next(), 0xf18d6ce93d6cf1eeull);
  EXPECT_EQ(rng.Next(), 0x0b95f66d327e8d78ull);
  EXPECT_EQ(rng.Next(), 0xc7061b1b93322ba9ull);
  Rng below(1);
  const std::array<uint32_t, 5> want{94, 4, 77, 21, 77};
  for (const uint32_t w : want) EXPECT_EQ(below.Below(100), w);
  EXPECT_DOUBLE_EQ(Rng(1).Uniform(), 0.9435642308648544);
}

TEST(Rng, BelowStaysInRange) {
  Rng rng(3);
  for (const uint32_t n : {1u, 2u, 3u, 7u, 1000u, 65537u, 4000000000u}) {
    for (int i = 0; i < 2000; ++i) ASSERT_LT(rng.Below(n), n) << n;
  }
  for (int i = 0; i < 100; ++i) EXPECT_EQ(rng.Below(1), 0u);
}

/// Chi-square statistic of `draw()` (values in [0, 10)) over 100000 draws against uniform.
template <class Draw>
double ChiSquare10(Draw&& draw) {
  constexpr int kBins = 10, kDraws = 100000;
  std::array<int, kBins> counts{};
  for (int i = 0; i < kDraws; ++i) ++counts[draw() % kBins];
  const double expected = static_cast<double>(kDraws) / kBins;
  double chi2 = 0.0;
  for (const int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  return chi2;
}

/// 9 degrees of freedom: 27.88 is the 99.9 % quantile. Generators with a 3 % bias on one value
/// or an unused value exceed it by far.
TEST(Rng, BelowIsRoughlyUniform) {
  constexpr double kBound = 27.88;
  for (const uint64_t seed : {1ull, 2ull, 12345ull}) {
    Rng rng(seed);
    EXPECT_LT(ChiSquare10([&] { return rng.Below(10); }), kBound) << "seed " << seed;
  }
  // The same bound rejects broken generators: value 0 drawn 3 % too often, value 9 never.
  Rng rng(1);
  EXPECT_GT(ChiSquare10([&] { return rng.Uniform() < 0.03 ? 0u : rng.Below(10); }), kBound);
  EXPECT_GT(ChiSquare10([&] { return rng.Below(9); }), kBound);
}

TEST(Rng, UniformAndIndexRanges) {
  Rng rng(5);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    const double ab = rng.Uniform(-2.0, 3.0);
    ASSERT_GE(ab, -2.0);
    ASSERT_LT(ab, 3.0);
    const int k = rng.Index(13);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, 13);
  }
  EXPECT_NEAR(sum / 10000.0, 0.5, 0.01);  // std of the mean 0.0029
}

/// Mean 0, variance 1, and the Gaussian kurtosis 3 (a scaled uniform has 1.8).
TEST(Rng, NormalHasUnitMoments) {
  Rng rng(9);
  constexpr int kDraws = 200000;
  double m1 = 0.0, m2 = 0.0, m4 = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.Normal();
    ASSERT_TRUE(std::isfinite(x));
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
  }
  m1 /= kDraws;
  m2 /= kDraws;
  m4 /= kDraws;
  EXPECT_NEAR(m1, 0.0, 0.01);   // std of the mean 0.0022
  EXPECT_NEAR(m2, 1.0, 0.015);  // std of the variance 0.0032
  EXPECT_NEAR(m4 / (m2 * m2), 3.0, 0.1);
}

TEST(Hash64, MixesNeighbouringInputs) {
  EXPECT_NE(Hash64(0), Hash64(1));
  EXPECT_NE(Hash64(1, 2), Hash64(2, 1));
  // About half of the 64 bits change between neighbouring inputs.
  const int changed = __builtin_popcountll(Hash64(1000) ^ Hash64(1001));
  EXPECT_GT(changed, 16);
  EXPECT_LT(changed, 48);
}

}  // namespace
}  // namespace strux
