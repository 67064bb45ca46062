// Counter-based random numbers: the value depends only on (seed, stream, counter), never on
// thread order, so runs are bit-identical for any number of OpenMP threads.
#pragma once

#include <cstdint>

namespace derg {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Hash of up to four integers into 64 bits.
constexpr std::uint64_t hash_u64(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0, std::uint64_t d = 0) {
  return splitmix64(splitmix64(splitmix64(splitmix64(a) ^ b) ^ c) ^ d);
}

// Uniform in [0, 1) from a 64-bit hash (53 bits of mantissa).
constexpr double u01(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Standard normal from two hashes (Box-Muller, first output).
double standard_normal(std::uint64_t h1, std::uint64_t h2);

}  // namespace derg
