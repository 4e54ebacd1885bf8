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

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// kLanes blocks at once, block l with counter {first + l, c1, c2, c3}; x[w][l] is word w of
// block l. Equal to Philox4x32 lane by lane; the word-major layout lets the compiler run the
// rounds of several blocks in vector registers.
template <int kLanes>
inline void Philox4x32Batch(std::uint32_t first, std::uint32_t c1, std::uint32_t c2,
                            std::uint32_t c3, PhiloxKey k, std::uint32_t (&x)[4][kLanes]) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
#if defined(__SSE2__)
  if constexpr (kLanes % 4 == 0) {
    // four blocks per register; SSE2's 32x32->64 multiply takes lanes 0 and 2, so each word
    // needs two multiplies (even and odd lanes) and a shuffle of the halves
    constexpr int kGroups = kLanes / 4;
    const __m128i m0 = _mm_set1_epi32(static_cast<int>(kM0));
    const __m128i m1 = _mm_set1_epi32(static_cast<int>(kM1));
    const __m128i lo_mask = _mm_set_epi32(0, -1, 0, -1);
    auto mul = [&](__m128i a, __m128i m, __m128i& lo, __m128i& hi) {
      const __m128i even = _mm_mul_epu32(a, m);
      const __m128i odd = _mm_mul_epu32(_mm_srli_epi64(a, 32), m);
      lo = _mm_or_si128(_mm_and_si128(even, lo_mask), _mm_slli_epi64(odd, 32));
      hi = _mm_or_si128(_mm_srli_epi64(even, 32), _mm_andnot_si128(lo_mask, odd));
    };
    __m128i v[4][kGroups];
    for (int q = 0; q < kGroups; ++q) {
      const auto f = static_cast<int>(first + 4u * static_cast<std::uint32_t>(q));
      v[0][q] = _mm_add_epi32(_mm_set1_epi32(f), _mm_set_epi32(3, 2, 1, 0));
      v[1][q] = _mm_set1_epi32(static_cast<int>(c1));
      v[2][q] = _mm_set1_epi32(static_cast<int>(c2));
      v[3][q] = _mm_set1_epi32(static_cast<int>(c3));
    }
    for (int round = 0; round < 10; ++round) {
      if (round > 0) {
        k[0] += kW0;
        k[1] += kW1;
      }
      const __m128i k0 = _mm_set1_epi32(static_cast<int>(k[0]));
      const __m128i k1 = _mm_set1_epi32(static_cast<int>(k[1]));
      for (int q = 0; q < kGroups; ++q) {
        __m128i lo0, hi0, lo1, hi1;
        mul(v[0][q], m0, lo0, hi0);
        mul(v[2][q], m1, lo1, hi1);
        v[0][q] = _mm_xor_si128(_mm_xor_si128(hi1, v[1][q]), k0);
        v[1][q] = lo1;
        v[2][q] = _mm_xor_si128(_mm_xor_si128(hi0, v[3][q]), k1);
        v[3][q] = lo0;
      }
    }
    for (int w = 0; w < 4; ++w) {
      for (int q = 0; q < kGroups; ++q) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(&x[w][4 * q]), v[w][q]);
      }
    }
    return;
  }
#endif
  for (int l = 0; l < kLanes; ++l) {
    x[0][l] = first + static_cast<std::uint32_t>(l);
    x[1][l] = c1;
    x[2][l] = c2;
    x[3][l] = c3;
  }
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += kW0;
      k[1] += kW1;
    }
    for (int l = 0; l < kLanes; ++l) {
      const std::uint64_t p0 = static_cast<std::uint64_t>(kM0) * x[0][l];
      const std::uint64_t p1 = static_cast<std::uint64_t>(kM1) * x[2][l];
      const std::uint32_t n0 = static_cast<std::uint32_t>(p1 >> 32) ^ x[1][l] ^ k[0];
      const std::uint32_t n2 = static_cast<std::uint32_t>(p0 >> 32) ^ x[3][l] ^ k[1];
      x[1][l] = static_cast<std::uint32_t>(p1);
      x[3][l] = static_cast<std::uint32_t>(p0);
      x[0][l] = n0;
      x[2][l] = n2;
    }
  }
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
