#include "tdes/es/noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tdes/es/philox.h"

namespace tdes {
namespace {

// known-answer vectors published with Random123 for philox4x32-10
TEST(Philox, KnownAnswers) {
  EXPECT_EQ(Philox4x32({0, 0, 0, 0}, {0, 0}),
            (PhiloxCounter{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
  EXPECT_EQ(
      Philox4x32({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}, {0xffffffffu, 0xffffffffu}),
      (PhiloxCounter{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
  EXPECT_EQ(
      Philox4x32({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}, {0xa4093822u, 0x299f31d0u}),
      (PhiloxCounter{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}));
}

TEST(Philox, BatchMatchesOneBlockAtATime) {
  std::uint32_t x[4][8];
  const PhiloxKey key{0xa4093822u, 0x299f31d0u};
  Philox4x32Batch<8>(0xfffffffcu, 7, 9, 11, key, x);  // the first word wraps within the batch
  for (std::uint32_t l = 0; l < 8; ++l) {
    const PhiloxCounter one = Philox4x32({0xfffffffcu + l, 7, 9, 11}, key);
    for (int w = 0; w < 4; ++w) EXPECT_EQ(x[w][l], one[w]) << l;
  }
}

TEST(NoiseGenerator, OddOffsetsAndPairsMatchWholeFills) {
  for (const auto& name : PerturbationLaw::Names()) {
    const NoiseGenerator noise(5, PerturbationLaw::FromName(name));
    std::vector<double> whole(101), center(101), plus(101), minus(101), a(101), b(101);
    noise.Fill(2, 3, 0, whole);
    for (std::size_t begin : {1, 15, 16, 17, 33}) {
      for (std::size_t len : {0, 1, 2, 3, 17, 50}) {
        std::vector<double> part(len);
        noise.Fill(2, 3, begin, part);
        for (std::size_t j = 0; j < len; ++j) EXPECT_EQ(part[j], whole[begin + j]) << name;
      }
    }
    for (int j = 0; j < 101; ++j) center[j] = 0.1 * j;
    noise.Pair(2, 3, 0.3, center, plus, minus);
    noise.Candidate(2, 3, 1.0, 0.3, center, a);
    noise.Candidate(2, 3, -1.0, 0.3, center, b);
    EXPECT_EQ(plus, a) << name;
    EXPECT_EQ(minus, b) << name;
  }
}

TEST(NoiseGenerator, RandomAccessMatchesBlockFills) {
  for (const auto& name : PerturbationLaw::Names()) {
    const NoiseGenerator noise(11, PerturbationLaw::FromName(name));
    std::vector<double> whole(300), part(100);
    noise.Fill(4, 9, 0, whole);
    noise.Fill(4, 9, 150, part);
    for (int j = 0; j < 100; ++j) EXPECT_EQ(part[j], whole[150 + j]) << name;
    EXPECT_EQ(noise.At(4, 9, 77), whole[77]) << name;
  }
}

TEST(NoiseGenerator, KeyedBySeedGenerationPairAndCoordinate) {
  const PerturbationLaw law(LawKind::kTriangular);
  const NoiseGenerator a(1, law), b(1, law), c(2, law);
  EXPECT_EQ(a.At(0, 0, 0), b.At(0, 0, 0));
  EXPECT_NE(a.At(0, 0, 0), c.At(0, 0, 0));
  EXPECT_NE(a.At(0, 0, 0), a.At(1, 0, 0));
  EXPECT_NE(a.At(0, 0, 0), a.At(0, 1, 0));
  EXPECT_NE(a.At(0, 0, 0), a.At(0, 0, 1));
  // neighbouring pairs are uncorrelated
  const int n = 100000;
  std::vector<double> u(n), v(n);
  a.Fill(0, 0, 0, u);
  a.Fill(0, 1, 0, v);
  double uv = 0.0;
  for (int j = 0; j < n; ++j) uv += u[j] * v[j];
  EXPECT_LT(std::fabs(uv / n) / (1.0 / 6.0), 5.0 / std::sqrt(n));
}

TEST(NoiseGenerator, CandidatesStayWithinTheHardRadius) {
  const NoiseGenerator noise(3, PerturbationLaw(LawKind::kTriangular));
  std::vector<double> center(1000), plus(1000), minus(1000), u(1000);
  for (int j = 0; j < 1000; ++j) center[j] = 0.01 * j - 3.0;
  const double sigma = 0.05;
  noise.Candidate(2, 6, 1.0, sigma, center, plus);
  noise.Candidate(2, 6, -1.0, sigma, center, minus);
  noise.Fill(2, 6, 0, u);
  for (int j = 0; j < 1000; ++j) {
    EXPECT_EQ(plus[j], center[j] + sigma * u[j]);
    EXPECT_EQ(minus[j], center[j] - sigma * u[j]);
    EXPECT_LE(std::fabs(plus[j] - center[j]), sigma * (1 + 1e-12));
  }
}

}  // namespace
}  // namespace tdes
