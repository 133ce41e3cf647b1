#pragma once
/// \file room_validation.hpp
/// Room-aware validation of map walls (beyond the paper): from geometry alone, a vertical plane
/// labelled wall cannot bound a room when
///  - it stands in front of another wall that faces the same way, a short distance before it and
///    overlapping it, the camera never behind it, and it ends lower than the walls reach: the near
///    surface is a cabinet front, a shelf or a low partition, not a floor-to-ceiling wall;
///  - it is a short surface standing out from a wall, perpendicular to it, that ends lower than
///    the walls reach: the side of a cupboard or a cabinet run;
///  - it lies inside a room's floor outline, away from the outline: furniture or a partition;
///  - it passes through a longer wall where that wall is observed: a camera sees no surface behind
///    a wall's face, and a real wall meets another only at its end (a corner or a T), so the plane
///    is a per-frame fit across two surfaces (a wall and a door leaf, a shelf, a cabinet side).
/// And a horizontal plane labelled floor is not a floor when it lies above the main floor of the
/// map, inside its extent, lower than a storey: a shelf base, a platform or a table top.

#include <vector>

#include "strux/geometry/polygon.hpp"
#include "strux/rooms/plan_geometry.hpp"
#include "strux/rooms/room_config.hpp"

namespace strux::rooms {

/// Indices of the walls that stand in front of a same-facing wall (see the file comment):
/// parallel within parallel_angle_deg, at [occluder_min_gap_m, occluder_max_gap_m] on its free
/// side, at least occluder_min_overlap of the front's observed length overlapping the far wall's
/// closed spans (ClosedSpans of all walls: the stretch hidden behind the front counts), the
/// front's top at least occluder_top_margin_m below the tallest wall's top (observed tops are
/// lower bounds: the far wall's top is often not seen), and no camera position of `path_2d`
/// between the two; or perpendicular to a wall (min_corner_angle_deg), one end within
/// occluder_min_gap_m of its observed part, the other at most occluder_max_gap_m out, and its top
/// as low as for a front.
std::vector<int> OccludingFronts(const std::vector<WallLine2d>& walls,
                                 const std::vector<Eigen::Vector2d>& path_2d,
                                 const RoomConfig& config);

/// Indices of the `active` walls whose whole observed extent lies inside one of `outlines`
/// (plan polygons of the spaces) further than interior_margin_m from its boundary.
std::vector<int> InteriorWalls(const std::vector<WallLine2d>& walls,
                               const std::vector<bool>& active,
                               const std::vector<Polygon2d>& outlines, const RoomConfig& config);

/// Indices of the walls that pass through a wall with crossing_length_ratio times their observed
/// length: not parallel to it (parallel_angle_deg), their observed extent reaching at least
/// crossing_min_depth_m to both sides of its line, the shorter reach at least crossing_min_ratio
/// of the longer, and the crossing at least crossing_end_margin_m inside one of its closed spans
/// (ClosedSpans of all walls). A wall that ends at another (a corner or a T, from either side)
/// pokes past its line only by the noise of its outline, and the other's end pokes past the corner
/// the same way.
std::vector<int> CrossingWalls(const std::vector<WallLine2d>& walls, const RoomConfig& config);

/// Indices of the `floors` whose plane lies raised_floor_min_m .. raised_floor_max_m above the
/// main floor's (the floor with the largest outline area) at their outline centroid, measured
/// along `frame.up`, with that centroid inside the convex hull of the main floor's outlines.
std::vector<int> RaisedFloors(const std::vector<FloorPatch2d>& floors, const PlanFrame& frame,
                              const RoomConfig& config);

}  // namespace strux::rooms
