#include "clbench/core/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace clb {
namespace {

std::vector<std::uint64_t> draw(Rng rng, int n) {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < n; ++i) out.push_back(rng());
  return out;
}

TEST(RandomStreams, SameSeedAndNameGiveSameSequence) {
  const RandomStreams a(42), b(42);
  EXPECT_EQ(draw(a.stream("imu"), 100), draw(b.stream("imu"), 100));
}

TEST(RandomStreams, PinnedValuesDoNotDependOnThePlatform) {
  // our own engine: these bits are the same with every compiler and standard library
  Rng rng = RandomStreams(1).stream("imu");
  const std::uint64_t first = rng();
  // golden values: a change here changes every recorded episode
  EXPECT_EQ(first, 14665867594311307488ULL);
  EXPECT_DOUBLE_EQ(rng.gaussian(), 0.31472382187584486);
  EXPECT_EQ(stableHash(""), 0xcbf29ce484222325ULL);   // FNV-1a offset basis
  EXPECT_EQ(stableHash("a"), 0xaf63dc4c8601ec8cULL);  // FNV-1a reference value
}

TEST(RandomStreams, DifferentNamesAndSeedsAreIndependent) {
  const RandomStreams s(42);
  const auto imu = draw(s.stream("imu"), 1000);
  const auto pixels = draw(s.stream("pixels"), 1000);
  const auto other_seed = draw(RandomStreams(43).stream("imu"), 1000);
  int same = 0, same_seed = 0;
  for (int i = 0; i < 1000; ++i) {
    same += imu[static_cast<std::size_t>(i)] == pixels[static_cast<std::size_t>(i)];
    same_seed += imu[static_cast<std::size_t>(i)] == other_seed[static_cast<std::size_t>(i)];
  }
  EXPECT_EQ(same, 0);
  EXPECT_EQ(same_seed, 0);
  // correlation of the uniform streams is near zero
  Rng a = s.stream("imu"), b = s.stream("pixels");
  double sab = 0, sa = 0, sb = 0, saa = 0, sbb = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = a.uniform(), y = b.uniform();
    sab += x * y;
    sa += x;
    sb += y;
    saa += x * x;
    sbb += y * y;
  }
  const double cov = sab / n - (sa / n) * (sb / n);
  const double corr = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  EXPECT_LT(std::abs(corr), 0.03);
}

TEST(Rng, UniformAndGaussianMoments) {
  Rng rng(7);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0, umin = 1, umax = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    const double g = rng.gaussian();
    sum += g;
    sum2 += g * g;
    sum4 += g * g * g * g;
  }
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NEAR(sum4 / n, 3.0, 0.06);  // kurtosis of a normal
  EXPECT_NEAR(Rng(3).gaussian(5.0, 0.0), 5.0, 0.0);
}

TEST(Rng, UniformIndexIsUnbiasedAndInRange) {
  Rng rng(11);
  std::vector<int> counts(6, 0);
  for (int i = 0; i < 60000; ++i) ++counts[rng.uniformIndex(6)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

}  // namespace
}  // namespace clb
