#pragma once
/// \file room_detection.hpp
/// Rooms, corridors and doors from the layout of the map's walls and floor and the camera path,
/// with room-aware validation of the walls.
///
/// Steps: the walls are projected along up into a horizontal plan; walls standing in front of a
/// same-facing wall are rejected (cabinet fronts, shelves); the rest are rasterised with their
/// door gaps closed and their unobserved corners extended (also a wall end hidden up to a door
/// gap from a corner the other wall nearly reaches); free cells reached from the camera path form
/// regions, and the enclosed ones (or, when one leaks, the part of it on the observed floor that
/// walls mostly enclose: a room with a glass wall) are split by facing wall pairs into
/// corridors; every space gets an outline snapped to its walls. Walls lying inside a space, away
/// from its outline, are rejected; then the spaces are found again without them, optionally
/// (continue_crossed_walls) with the free ends (at no corner) of walls the camera walked through
/// (partitions with a door) continued
/// through a region when that splits it into parts the camera walked in (a partition seen only
/// in part, with the floor seen through its door). Doors are
/// wall gaps joining two spaces and places where the camera path crossed a wall.

#include <Eigen/Core>
#include <vector>

#include "strux/mapping/map_types.hpp"
#include "strux/rooms/room_config.hpp"

namespace strux::rooms {

/// Finds rooms, corridors and doors. `components`: the map's reliable components (walls and
/// floors, world frame; other labels, invalid components and walls without segments are
/// ignored). `camera_path_world`: camera centres of the keyframes in time order, world frame.
/// `up_world`: up direction (unit; normalised here). Returns rooms and corridors with their
/// floor outlines (counter-clockwise about up, at floor height), centres, wall and floor ids,
/// doors at floor height, and the ids of the walls rejected as furniture or partitions. Empty
/// input gives an empty Layout. Throws std::invalid_argument for an invalid config.
mapping::Layout DetectLayout(const std::vector<mapping::MapComponent>& components,
                             const std::vector<Eigen::Vector3d>& camera_path_world,
                             const Eigen::Vector3d& up_world, const RoomConfig& config = {});

}  // namespace strux::rooms
