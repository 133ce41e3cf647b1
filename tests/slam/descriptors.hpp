#pragma once
// Descriptor fixtures shared by the SLAM matching and tracking tests.
#include "strux/geometry/random.hpp"
#include "strux/slam/features.hpp"

namespace strux::slam::testing {

/// A uniformly random 256-bit descriptor.
inline Descriptor RandomDescriptor(Rng& rng) {
  return {rng.Next(), rng.Next(), rng.Next(), rng.Next()};
}

/// `d` with `bits` of its low bits flipped.
inline Descriptor Flip(Descriptor d, int bits) {
  for (int b = 0; b < bits; ++b) d[b / 64] ^= 1ull << (b % 64);
  return d;
}

}  // namespace strux::slam::testing
