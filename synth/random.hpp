#pragma once
/// \file random.hpp
/// The simulator draws from strux's one seeded generator (strux/geometry/random.hpp).

#include "strux/geometry/random.hpp"

namespace strux::synth {
using strux::Hash64;
using strux::Rng;
}  // namespace strux::synth
