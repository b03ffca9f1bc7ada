// Keyed random streams: the Philox block against its published known answers, the stream layout,
// purity (same name -> same numbers, in any order) and the first moments of the distributions.
#include "lib/random.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace gaitlab {
namespace {

using Block = std::array<std::uint32_t, 4>;

// The three "philox4x32 10" lines of Random123's kat_vectors file: counter, key -> output.
TEST(Random, PhiloxMatchesTheRandom123KnownAnswers) {
  EXPECT_EQ(Philox4x32_10({0, 0, 0, 0}, {0, 0}),
            (Block{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
  EXPECT_EQ(Philox4x32_10({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
                          {0xffffffffu, 0xffffffffu}),
            (Block{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
  EXPECT_EQ(Philox4x32_10({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u},
                          {0xa4093822u, 0x299f31d0u}),
            (Block{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}));
}

TEST(Random, StreamWordsAreThePhiloxBlocksOfItsName) {
  const std::uint64_t seed = 0x0123456789abcdefull;
  RandomStream s(seed, 7, 11, 13);
  const std::array<std::uint32_t, 2> key{0x89abcdefu, 0x01234567u};
  for (std::uint32_t block = 0; block < 3; ++block) {
    const Block expected = Philox4x32_10({block, 7, 11, 13}, key);
    for (int w = 0; w < 4; ++w) EXPECT_EQ(s.NextU32(), expected[w]) << "block " << block;
  }
  EXPECT_EQ(s.blocks_drawn(), 3u);
}

TEST(Random, TheSameNameGivesTheSameNumbers) {
  RandomStream a(42, 1, 5, 3), b(42, 1, 5, 3);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.Normal(), b.Normal()) << "draw " << i;
}

TEST(Random, NumbersDoNotDependOnTheOrderStreamsAreDrawn) {
  // Sequential: stream 0 fully, then stream 1.  Interleaved: one from each in turn.
  std::vector<double> seq0, seq1, int0, int1;
  RandomStream s0(9, 1, 2, 0), s1(9, 1, 2, 1);
  for (int i = 0; i < 100; ++i) seq0.push_back(s0.Normal());
  for (int i = 0; i < 100; ++i) seq1.push_back(s1.Normal());
  RandomStream t0(9, 1, 2, 0), t1(9, 1, 2, 1);
  for (int i = 0; i < 100; ++i) {
    int1.push_back(t1.Normal());
    int0.push_back(t0.Normal());
  }
  EXPECT_EQ(seq0, int0);
  EXPECT_EQ(seq1, int1);
}

TEST(Random, EveryPartOfTheNameChangesTheNumbers) {
  const double base = RandomStream(1, 2, 3, 4).Uniform();
  EXPECT_NE(base, RandomStream(5, 2, 3, 4).Uniform());
  EXPECT_NE(base, RandomStream(1ull << 40, 2, 3, 4).Uniform());  // high seed word counts too
  EXPECT_NE(base, RandomStream(1, 9, 3, 4).Uniform());
  EXPECT_NE(base, RandomStream(1, 2, 9, 4).Uniform());
  EXPECT_NE(base, RandomStream(1, 2, 3, 9).Uniform());
}

TEST(Random, UniformIsInTheUnitIntervalWithTheMomentsOfU01) {
  const int n = 200000;
  RandomStream s(3);
  double sum = 0, sum2 = 0;
  std::vector<int> bins(20, 0);
  for (int i = 0; i < n; ++i) {
    const double u = s.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    ++bins[static_cast<int>(u * 20)];
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12.0 / n));
  // Var((u - 1/2)^2) = 1/80 - 1/144 = 1/180.
  EXPECT_NEAR(var, 1.0 / 12.0, 5 * std::sqrt(1.0 / 180.0 / n));
  // Chi-square over 20 equal bins: 19 degrees of freedom, mean 19, sd sqrt(38).
  double chi2 = 0;
  const double expected = n / 20.0;
  for (int c : bins) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 19 + 5 * std::sqrt(38.0));
}

TEST(Random, UniformOpenIsStrictlyInsideTheUnitInterval) {
  RandomStream s(4);
  for (int i = 0; i < 100000; ++i) {
    const double u = s.UniformOpen();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

TEST(Random, NormalHasZeroMeanUnitVarianceAndGaussianTails) {
  const int n = 200000;
  RandomStream s(5, 1, 0, 0);
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond2 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = s.Normal();
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
    beyond2 += std::abs(z) > 2.0;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum4 / n, 3.0, 5.0 * std::sqrt(96.0 / n));  // Var(z^4) = 105 - 9 = 96
  const double p2 = std::erfc(2.0 / std::sqrt(2.0));      // P(|z| > 2) = 0.0455
  EXPECT_NEAR(static_cast<double>(beyond2) / n, p2, 5.0 * std::sqrt(p2 * (1 - p2) / n));
}

TEST(Random, StreamsOfNeighbouringRolloutsAreUncorrelated) {
  const int n = 50000;
  RandomStream a(6, 1, 0, 0), b(6, 1, 0, 1), c(6, 1, 1, 0);
  double ab = 0, ac = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a.Normal(), y = b.Normal(), z = c.Normal();
    ab += x * y;
    ac += x * z;
  }
  EXPECT_NEAR(ab / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(ac / n, 0.0, 5.0 / std::sqrt(n));
}

TEST(Random, NormalVectorIsTheNextNormals) {
  RandomStream a(8, 2, 3, 4), b(8, 2, 3, 4);
  const Eigen::VectorXd v = a.NormalVector(7);
  ASSERT_EQ(v.size(), 7);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(v[i], b.Normal());
}

}  // namespace
}  // namespace gaitlab
