#include "tdes/es/noise.h"

#include <limits>
#include <type_traits>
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
  // the triangular law (the default) gets a loop without the per-coordinate law switch
  auto run = [&](auto triangular_tag) {
    constexpr bool kTriangular = decltype(triangular_tag)::value;
    const PerturbationLaw& law = law_;
    for (std::size_t j = 0; j < n; ++j) {
      const auto coord = static_cast<std::uint32_t>(begin + j);
      auto draw = [&](int attempt) {
        return ToUniformPair(Philox4x32({coord, static_cast<std::uint32_t>(attempt), p, g}, key));
      };
      if constexpr (kTriangular) {
        const UniformPair u = draw(0);
        sink(j, u.a - u.b);
      } else {
        sink(j, law.Sample(draw));
      }
    }
  };
  if (law_.kind() == LawKind::kTriangular) {
    run(std::true_type{});
  } else {
    run(std::false_type{});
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

double NoiseGenerator::At(std::uint64_t generation, std::uint64_t pair,
                          std::size_t coordinate) const {
  double u = 0.0;
  Fill(generation, pair, coordinate, {&u, 1});
  return u;
}

}  // namespace tdes
