#pragma once
/// \file presets.hpp
/// Named procedural scene presets. Each returns a plain SceneDescription (what a user could write
/// as YAML), with dimensions, colours and furniture placement varied by the seed.

#include <cstdint>
#include <string>
#include <vector>

#include "synth/scene.hpp"

namespace strux::synth {

/// Names of the presets: room, apartment, l_room, corridors, curved, glass, doors, furnished,
/// kitchen, long_corridor, loop, low_texture.
std::vector<std::string> PresetNames();

/// The description of preset `name` for `seed`. Throws std::invalid_argument for an unknown name
/// (listing the valid ones).
///  - room: one ~5 x 4 m room with a table, a tall cupboard, a bed and a closed door.
///  - apartment: three rooms joined by a corridor through door gaps.
///  - l_room: an L-shaped room (six walls).
///  - corridors: a rectangular loop of long corridors (camera waypoints loop around it).
///  - curved: a room with one corner replaced by a curved wall (24 flat facets).
///  - glass: a room whose long wall is glass (no depth; label 0).
///  - doors: a hall with a door (0.85-1 m, at least 0.7 m of wall either side) into each of two
///    or three side rooms and into an end room, some side rooms joined by doors too: one wall
///    plane split in two by a door opening, both parts in the same view.
///  - furnished: a living room and a study (joined by a door) with rows of chairs (with
///    backrests), potted plants, back-less bookcases and wall shelves in front of every wall,
///    and a table with chairs in the middle.
///  - kitchen: lower cabinets (fronts 0.59 m from the wall on a recessed plinth, class cabinet)
///    under a counter top at 0.88-0.92 m (class counter) along the back wall, and by seed an L
///    (second run down a side wall, a dining set), a U (runs down both side walls) or a galley
///    (second run along the opposite wall, under a window); upper cabinets over the back run
///    (65 %, sometimes with a hood gap), else often a window over the counter; a tall unit.
///  - long_corridor: a corridor 25-40 m long and 1.8-2.4 m wide with two to four side rooms
///    (0.9 m doors or 1.4-1.8 m open side openings), posters and radiators along its walls; the
///    waypoints go down one lane, turn before the far end and come back on the other (a loop,
///    so the walk revisits the corridor; SLAM test material for drift along the corridor).
///  - loop: a ring of four (2 x 2) or six (3 x 2) rooms, each 3.4-5 m, joined by one door
///    between ring neighbours only; the waypoints pass through every room and its doors and
///    close at the start (a loop closure opportunity). Posters, bookcases, desks by the walls.
///  - low_texture: two or three 4.4-6 m rooms in a row joined by doors, every wall plain paint
///    (material plain: only faint noise) in one colour with a skirting board, door frames and a
///    few sockets and switches; texture only on the floor, a desk with a chair, sometimes a
///    bookcase or a rug. The walk is the random door tour.
///  Furniture is always a box of a non-building class: the ground truth never calls it wall or
///  floor, and the wall behind it stays one wall component.
SceneDescription MakePreset(const std::string& name, uint64_t seed);

}  // namespace strux::synth
