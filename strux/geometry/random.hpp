#pragma once
/// \file random.hpp
/// The one seeded random number generator of strux (SplitMix64) and stateless hashing. Every
/// draw is computed here, never through std::*_distribution (whose output is
/// implementation-defined), so a seed gives the same RANSAC hypotheses, simulator noise and test
/// fixtures on every platform and standard library.

#include <cmath>
#include <cstdint>

namespace strux {

/// Stateless 64-bit mix (SplitMix64 finalizer) of `x`.
inline uint64_t Hash64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Hash of two values.
inline uint64_t Hash64(uint64_t a, uint64_t b) { return Hash64(a ^ Hash64(b + 0x1234567ull)); }

/// Seeded generator: raw, uniform, integer and normal variates, deterministic for a seed.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(Hash64(seed)) {}
  /// Next raw 64-bit value.
  uint64_t Next() { return Hash64(state_ += 0x9E3779B97F4A7C15ull); }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform in [a, b).
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  /// Uniform integer in [0, n) for n > 0 (multiply-shift on the top 32 bits: no modulo bias
  /// beyond 2^-32, no division).
  uint32_t Below(uint32_t n) {
    return static_cast<uint32_t>(((Next() >> 32) * static_cast<uint64_t>(n)) >> 32);
  }
  /// Uniform integer in [0, n) for n > 0.
  int Index(int n) { return static_cast<int>(Uniform() * n); }
  /// Standard normal variate (Box-Muller).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t state_;
};

}  // namespace strux
