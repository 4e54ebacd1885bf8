#include "tdes/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tdes {
namespace {

TEST(Rng, SameSeedSameStreamDifferentSeedDifferent) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    EXPECT_NE(x, c.NextU64());
  }
}

TEST(Rng, StreamSeedsDifferAcrossStagesAndIndices) {
  EXPECT_NE(StreamSeed(0, Stream::kEnv, 0), StreamSeed(0, Stream::kEnv, 1));
  EXPECT_NE(StreamSeed(0, Stream::kEnv, 0), StreamSeed(0, Stream::kEvalEnv, 0));
  EXPECT_NE(StreamSeed(0, Stream::kEnv, 1), StreamSeed(1, Stream::kEnv, 0));
}

TEST(Rng, UniformAndNormalMoments) {
  Rng rng(1);
  const int n = 200000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0, sn4 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    su2 += u * u;
    const double z = rng.Normal();
    sn += z;
    sn2 += z * z;
    sn4 += z * z * z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(su2 / n - 0.25, 1.0 / 12.0, 0.002);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.016);  // 5 sigma
  EXPECT_NEAR(sn4 / n, 3.0, 0.11);
}

TEST(Rng, BelowIsUnbiasedAndInRange) {
  Rng rng(9);
  int counts[7] = {0};
  for (int i = 0; i < 70000; ++i) {
    const auto k = rng.Below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(Rng, SnapshotRestoresExactly) {
  Rng rng(3);
  rng.Normal();  // leaves a cached spare
  const auto snap = rng.Save();
  const double x = rng.Normal(), y = rng.Normal();
  rng.Restore(snap);
  EXPECT_EQ(rng.Normal(), x);
  EXPECT_EQ(rng.Normal(), y);
}

}  // namespace
}  // namespace tdes
