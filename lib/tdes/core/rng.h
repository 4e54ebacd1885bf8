// Seeded random streams.
//
// Every consumer of randomness (env i, network init, minibatch shuffles, ES candidates) owns its
// own Rng whose seed is derived from (run seed, stage, index) with StreamSeed, so results never
// depend on thread count or scheduling. The generator is xoshiro256** with SplitMix64 seeding;
// the normal sampler is our own (Marsaglia polar), so draws are identical across standard
// libraries.
#pragma once

#include <array>
#include <cstdint>

namespace tdes {

// Stages that own separate streams under one run seed.
enum class Stream : std::uint64_t {
  kEnv = 1,
  kEvalEnv = 2,
  kNetworkInit = 3,
  kPpoShuffle = 4,
  kPpoActions = 5,
  kEsNoise = 6,
  kEsActions = 7,
  kBootstrap = 8,
  kValidationEnv = 9,  // the periodic evaluations of PPO and ES, disjoint from kEvalEnv's tests
};

// One step of SplitMix64: a strong 64-bit mixer, used for seeding and hashing.
std::uint64_t SplitMix64(std::uint64_t& state);

// Mixes (seed, stage, index) into a 64-bit stream seed.
std::uint64_t StreamSeed(std::uint64_t seed, Stream stage, std::uint64_t index);

class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  explicit Rng(std::uint64_t seed = 0);
  Rng(std::uint64_t seed, Stream stage, std::uint64_t index)
      : Rng(StreamSeed(seed, stage, index)) {}

  std::uint64_t NextU64();
  // uniform on [0, 1) with 53 random bits
  double Uniform();
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // standard normal
  double Normal();
  // uniform integer in [0, n)
  std::uint64_t Below(std::uint64_t n);

  // full generator state, including the cached second normal, for checkpoints
  struct Snapshot {
    State s;
    bool has_spare;
    double spare;
  };
  Snapshot Save() const { return {s_, has_spare_, spare_}; }
  void Restore(const Snapshot& snap);

 private:
  State s_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace tdes
