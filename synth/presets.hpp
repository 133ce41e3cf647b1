#pragma once
/// \file presets.hpp
/// Named procedural scene presets. Each returns a plain SceneDescription (what a user could write
/// as YAML), with dimensions, colours and furniture placement varied by the seed.

#include <cstdint>
#include <string>
#include <vector>

#include "synth/scene.hpp"

namespace strux::synth {

/// Names of the presets: room, apartment, l_room, corridors, curved, glass.
std::vector<std::string> PresetNames();

/// The description of preset `name` for `seed`. Throws std::invalid_argument for an unknown name
/// (listing the valid ones).
///  - room: one ~5 x 4 m room with a table, a tall cupboard, a bed and a closed door.
///  - apartment: three rooms joined by a corridor through door gaps.
///  - l_room: an L-shaped room (six walls).
///  - corridors: a rectangular loop of long corridors (camera waypoints loop around it).
///  - curved: a room with one corner replaced by a curved wall (24 flat facets).
///  - glass: a room whose long wall is glass (no depth; label 0).
SceneDescription MakePreset(const std::string& name, uint64_t seed);

}  // namespace strux::synth
