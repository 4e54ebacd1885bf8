// Counter-based ES noise: coordinate j of pair i's base sample u in generation t is a pure
// function of (seed, t, i, j), so every rank and thread regenerates any perturbation on demand
// and nothing is stored or sent (the scheme of Salimans et al. 2017, without a shared table).
//
// Layout: Philox4x32-10 keyed by StreamSeed(seed, kEsNoise, 0).
//   triangular (the default, on the hot path): block {b, 0, pair, generation} gives
//     coordinates 2b and 2b + 1 as (w0 - w1) 2^-32 and (w2 - w3) 2^-32 of its four 32-bit words,
//     i.e. U - V of two 32-bit uniforms; blocks are generated eight at a time.
//   other laws: block {coordinate, attempt, pair, generation} is one coordinate: its first
//     attempt gives two 53-bit uniforms, and rejection samplers (beta, raised_cosine) move on
//     to attempt 1, 2, ... of the same coordinate.
// Coordinates, pairs and generations must each fit in 32 bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "tdes/es/perturbation.h"
#include "tdes/es/philox.h"

namespace tdes {

class NoiseGenerator {
 public:
  NoiseGenerator(std::uint64_t seed, PerturbationLaw law);

  const PerturbationLaw& law() const { return law_; }
  std::uint64_t seed() const { return seed_; }

  // u[begin, begin + out.size()) of (generation, pair), written into out
  void Fill(std::uint64_t generation, std::uint64_t pair, std::size_t begin,
            std::span<double> out) const;
  // out = center + sign * sigma * u(generation, pair) over the whole vector (sign = +1 or -1)
  void Candidate(std::uint64_t generation, std::uint64_t pair, double sign, double sigma,
                 std::span<const double> center, std::span<double> out) const;
  // both candidates of a pair from one pass over u: plus = center + sigma u, minus = center -
  // sigma u (bit-identical to two Candidate calls)
  void Pair(std::uint64_t generation, std::uint64_t pair, double sigma,
            std::span<const double> center, std::span<double> plus, std::span<double> minus) const;
  // one coordinate
  double At(std::uint64_t generation, std::uint64_t pair, std::size_t coordinate) const;

 private:
  template <class Sink>
  void Generate(std::uint64_t generation, std::uint64_t pair, std::size_t begin, std::size_t n,
                Sink&& sink) const;

  std::uint64_t seed_;
  PerturbationLaw law_;
  PhiloxKey key_;
};

}  // namespace tdes
