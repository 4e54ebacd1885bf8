#include "tdes/es/noise.h"

#include <limits>
#include <string>

#include "tdes/core/error.h"
#include "tdes/core/rng.h"

namespace tdes {
namespace {

void CheckIndex(std::uint64_t value, const char* what) {
  if (value > std::numeric_limits<std::uint32_t>::max()) {
    throw UsageError(std::string("ES noise: ") + what + " " + std::to_string(value) +
                     " does not fit the 32-bit counter word");
  }
}

// blocks per batch of the triangular path: eight 4-word blocks fill the vector registers
constexpr std::size_t kLanes = 8;

// a 32-bit word minus 2^31 as a double: the signed reinterpretation converts in one vector
// instruction (no unsigned or 64-bit conversion on baseline x86-64)
inline double Centered(std::uint32_t w) {
  return static_cast<double>(static_cast<std::int32_t>(w ^ 0x80000000u));
}

}  // namespace

NoiseGenerator::NoiseGenerator(std::uint64_t seed, PerturbationLaw law) : seed_(seed), law_(law) {
  const std::uint64_t k = StreamSeed(seed, Stream::kEsNoise, 0);
  key_ = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32)};
}

template <class Sink>
void NoiseGenerator::Generate(std::uint64_t generation, std::uint64_t pair, std::size_t begin,
                              std::size_t n, Sink&& sink) const {
  CheckIndex(generation, "generation");
  CheckIndex(pair, "pair");
  CheckIndex(begin + n, "coordinate");
  const auto g = static_cast<std::uint32_t>(generation);
  const auto p = static_cast<std::uint32_t>(pair);
  const PhiloxKey key = key_;
  if (law_.kind() == LawKind::kTriangular) {
    // block b carries coordinates 2b and 2b + 1, each the difference of two 32-bit uniforms
    const std::size_t end = begin + n;
    for (std::size_t b = begin / 2; 2 * b < end; b += kLanes) {
      std::uint32_t x[4][kLanes];
      Philox4x32Batch<kLanes>(static_cast<std::uint32_t>(b), 0, p, g, key, x);
      double u[2 * kLanes];
      for (std::size_t l = 0; l < kLanes; ++l) {
        u[2 * l] = (Centered(x[0][l]) - Centered(x[1][l])) * 0x1.0p-32;
        u[2 * l + 1] = (Centered(x[2][l]) - Centered(x[3][l])) * 0x1.0p-32;
      }
      const std::size_t lo = 2 * b;
      if (lo >= begin && lo + 2 * kLanes <= end) {
        for (std::size_t l = 0; l < 2 * kLanes; ++l) sink(lo - begin + l, u[l]);
      } else {
        for (std::size_t l = 0; l < 2 * kLanes; ++l) {
          if (lo + l >= begin && lo + l < end) sink(lo + l - begin, u[l]);
        }
      }
    }
    return;
  }
  const PerturbationLaw& law = law_;
  for (std::size_t j = 0; j < n; ++j) {
    const auto coord = static_cast<std::uint32_t>(begin + j);
    auto draw = [&](int attempt) {
      return ToUniformPair(Philox4x32({coord, static_cast<std::uint32_t>(attempt), p, g}, key));
    };
    sink(j, law.Sample(draw));
  }
}

void NoiseGenerator::Fill(std::uint64_t generation, std::uint64_t pair, std::size_t begin,
                          std::span<double> out) const {
  double* dst = out.data();
  Generate(generation, pair, begin, out.size(), [dst](std::size_t j, double u) { dst[j] = u; });
}

void NoiseGenerator::Candidate(std::uint64_t generation, std::uint64_t pair, double sign,
                               double sigma, std::span<const double> center,
                               std::span<double> out) const {
  if (out.size() != center.size()) throw UsageError("ES noise: candidate size mismatch");
  const double* c = center.data();
  double* dst = out.data();
  const double step = sign * sigma;
  Generate(generation, pair, 0, out.size(),
           [c, dst, step](std::size_t j, double u) { dst[j] = c[j] + step * u; });
}

void NoiseGenerator::Pair(std::uint64_t generation, std::uint64_t pair, double sigma,
                          std::span<const double> center, std::span<double> plus,
                          std::span<double> minus) const {
  if (plus.size() != center.size() || minus.size() != center.size()) {
    throw UsageError("ES noise: candidate size mismatch");
  }
  const double* c = center.data();
  double* pp = plus.data();
  double* mm = minus.data();
  Generate(generation, pair, 0, center.size(), [c, pp, mm, sigma](std::size_t j, double u) {
    pp[j] = c[j] + sigma * u;
    mm[j] = c[j] - sigma * u;
  });
}

double NoiseGenerator::At(std::uint64_t generation, std::uint64_t pair,
                          std::size_t coordinate) const {
  double u = 0.0;
  Fill(generation, pair, coordinate, {&u, 1});
  return u;
}

}  // namespace tdes
