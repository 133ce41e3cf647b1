#pragma once
/// \file room_validation.hpp
/// Room-aware validation of map walls (beyond the paper): from geometry alone, a vertical plane
/// labelled wall cannot bound a room when
///  - it stands in front of another wall that faces the same way, a short distance before it and
///    overlapping it, the camera never behind it, and it ends lower than the walls reach: the near
///    surface is a cabinet front, a shelf or a low partition, not a floor-to-ceiling wall;
///  - it is a short surface standing out from a wall, perpendicular to it, that ends lower than
///    the walls reach: the side of a cupboard or a cabinet run;
///  - it lies inside a room's floor outline, away from the outline: furniture or a partition.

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

}  // namespace strux::rooms
