#pragma once
/// \file doors.hpp
/// Doors: gaps between the observed segments of a wall that join two spaces (probes either
/// side of the gap centre land in two different spaces), and places where the camera path
/// crossed a wall (a door even when the map's segments cover it, e.g. joined over the lintel).

#include <Eigen/Core>
#include <vector>

#include "strux/rooms/floor_plan.hpp"
#include "strux/rooms/plan_geometry.hpp"
#include "strux/rooms/room_config.hpp"

namespace strux::rooms {

/// A door in plan coordinates.
struct PlanDoor {
  int wall = -1;                                     ///< Index into the walls.
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< Centre of the opening, plan.
  double width_m = 0.0;     ///< Width of the observed gap; 0 when the camera crossed a wall with
                            ///< no observed gap there (width unknown).
  std::vector<int> spaces;  ///< Spaces it joins (one or two), sorted.
};

/// Doors of the `active` walls. `space_of` gives the space index of every grid cell (-1: none),
/// `spans` the walls' closed spans, `path_2d` the camera path in order. Doors whose centres lie
/// within door_dedupe_m (the two faces of one partition) are merged.
std::vector<PlanDoor> FindDoors(const std::vector<WallLine2d>& walls,
                                const std::vector<bool>& active,
                                const std::vector<std::vector<Interval>>& spans, const Grid& grid,
                                const std::vector<int>& space_of,
                                const std::vector<Eigen::Vector2d>& path_2d,
                                const RoomConfig& config);

}  // namespace strux::rooms
