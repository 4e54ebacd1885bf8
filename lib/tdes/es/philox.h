// Philox4x32-10, the counter-based generator of Salmon et al. (SC'11, "Parallel random numbers:
// as easy as 1, 2, 3"), written from the paper's description.
//
// A counter-based generator is a keyed bijection of a 128-bit counter: the i-th draw is a pure
// function of (key, i), so any process can regenerate any draw without state or storage. ES uses
// this to rebuild every perturbation coordinate from (seed, generation, pair, coordinate) on any
// rank and any thread (see noise.h).
#pragma once

#include <array>
#include <cstdint>

namespace tdes {

using PhiloxCounter = std::array<std::uint32_t, 4>;
using PhiloxKey = std::array<std::uint32_t, 2>;

// Ten Philox rounds of counter under key: 128 random bits.
inline PhiloxCounter Philox4x32(PhiloxCounter c, PhiloxKey k) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += kW0;
      k[1] += kW1;
    }
    const std::uint64_t p0 = static_cast<std::uint64_t>(kM0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(kM1) * c[2];
    const std::uint32_t hi0 = static_cast<std::uint32_t>(p0 >> 32);
    const std::uint32_t lo0 = static_cast<std::uint32_t>(p0);
    const std::uint32_t hi1 = static_cast<std::uint32_t>(p1 >> 32);
    const std::uint32_t lo1 = static_cast<std::uint32_t>(p1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
  }
  return c;
}

// The two 53-bit uniforms on [0, 1) carried by one Philox block.
struct UniformPair {
  double a, b;
};

inline UniformPair ToUniformPair(const PhiloxCounter& x) {
  const std::uint64_t w0 = (static_cast<std::uint64_t>(x[1]) << 32) | x[0];
  const std::uint64_t w1 = (static_cast<std::uint64_t>(x[3]) << 32) | x[2];
  return {static_cast<double>(w0 >> 11) * 0x1.0p-53, static_cast<double>(w1 >> 11) * 0x1.0p-53};
}

}  // namespace tdes
