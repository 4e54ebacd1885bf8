// FNV-1a 64-bit: the checkpoint checksum and FileHash, and the keys of the stats bootstrap's
// streams (stable across platforms, compilers and runs, which std::hash is not).
#pragma once

#include <cstdint>
#include <string_view>

namespace tdes {

constexpr std::uint64_t Fnv1a(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace tdes
