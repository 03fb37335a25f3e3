#include "pdm/common/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <vector>

namespace {

TEST(Random, IsTheStandardMersenneTwister) {
  // The C++ standard fixes this: the 10000th output of a default-seeded mt19937_64.
  pdm::Rng rng(5489u);
  for (int i = 1; i < 10000; ++i)
    (void)rng.next();
  EXPECT_EQ(rng.next(), 9981545732273789042ULL);
}

TEST(Random, UniformsUseTheTop53BitsOfOneOutput) {
  pdm::Rng a(7), b(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform01();
    EXPECT_EQ(u, static_cast<double>(b.next() >> 11) * 0x1.0p-53);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const double open = a.open_uniform01();
    EXPECT_EQ(open, (static_cast<double>(b.next() >> 11) + 0.5) * 0x1.0p-53);
    EXPECT_GT(open, 0.0);
    EXPECT_LT(open, 1.0);
  }
}

TEST(Random, BelowIsInRangeAndEven) {
  pdm::Rng rng(11);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const auto v = rng.below(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  for (int c : counts)
    EXPECT_NEAR(c, 10000, 400);  // about 4 standard deviations
}

TEST(Random, ShuffleIsASeededPermutation) {
  std::vector<int> v(50), w;
  std::iota(v.begin(), v.end(), 0);
  w = v;
  pdm::Rng a(3), b(3), c(4);
  a.shuffle(v);
  b.shuffle(w);
  EXPECT_EQ(v, w);
  EXPECT_TRUE(std::is_permutation(v.begin(), v.end(), w.begin()));
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(sorted[i], i);
  std::vector<int> x(50);
  std::iota(x.begin(), x.end(), 0);
  c.shuffle(x);
  EXPECT_NE(x, v);
}

TEST(Random, NormalGammaAndBetaHaveTheirMoments) {
  pdm::Rng rng(21);
  const int n = 100000;
  double s = 0, s2 = 0, g = 0, bsum = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    s += z;
    s2 += z * z;
    g += rng.gamma(0.5);
    bsum += rng.beta(2.0, 6.0);
  }
  EXPECT_NEAR(s / n, 0.0, 0.015);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  EXPECT_NEAR(g / n, 0.5, 0.01);       // E[Gamma(k, 1)] = k, sd/sqrt(n) = 0.0022
  EXPECT_NEAR(bsum / n, 0.25, 0.003);  // E[Beta(a, b)] = a / (a + b)
}

TEST(Random, StreamsAreDistinct) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t stream = 0; stream < 4; ++stream)
    for (std::uint64_t index = 0; index < 100; ++index)
      seeds.insert(pdm::stream_seed(1, stream, index));
  for (const char* name : {"pass_through", "corridor", "standing_group", "narrow_exit", ""})
    seeds.insert(pdm::stream_seed(1, name));
  EXPECT_EQ(seeds.size(), 405u);
  EXPECT_NE(pdm::stream_seed(1, "corridor"), pdm::stream_seed(2, "corridor"));
  EXPECT_EQ(pdm::mix64(0), 0xe220a8397b1dcdafULL);  // SplitMix64's first output for state 0
}

}  // namespace
