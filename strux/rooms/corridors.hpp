#pragma once
/// \file corridors.hpp
/// Corridors: facing pairs of parallel walls with the camera path between them give corridor
/// strips, which split a closed region into corridors (a ring of corridors around an inner block
/// is one region, and it must become one corridor per side); any other space is a corridor when
/// it is elongated.

#include <Eigen/Core>
#include <vector>

#include "strux/geometry/polygon.hpp"
#include "strux/rooms/floor_plan.hpp"
#include "strux/rooms/plan_geometry.hpp"
#include "strux/rooms/room_config.hpp"

namespace strux::rooms {

/// The floor between two facing walls.
struct CorridorStrip {
  int wall_a = -1;   ///< Index into the walls; the strip's axis is this wall's direction.
  int wall_b = -1;   ///< Index of the facing wall.
  double lo = 0.0;   ///< Extent along wall_a's parameter, metres.
  double hi = 0.0;   ///< ...
  double gap = 0.0;  ///< Distance between the two lines, metres.
};

/// Facing pairs among the walls with spans: parallel, normals facing each other, gap in
/// [corridor_min_width_m, corridor_max_width_m], overlap >= corridor_min_overlap_ratio x gap,
/// and a camera position between them within the overlap. Not yet extended.
std::vector<CorridorStrip> FacingPairs(const std::vector<WallLine2d>& walls,
                                       const std::vector<std::vector<Interval>>& spans,
                                       const std::vector<Eigen::Vector2d>& path_2d,
                                       const RoomConfig& config);

/// The cells of one space and whether a corridor strip made it.
struct SpaceCells {
  std::vector<int> cells;  ///< Grid indices.
  bool corridor = false;   ///< Claimed by a corridor strip.
};

/// Splits the closed region `cells` by the strips lying in it: each strip (extended along its
/// axis while the region continues, by at most strip_max_extension_ratio x gap) claims its cells,
/// longer strips first; leftover parts of at least min_space_area_m2 are spaces of their own,
/// smaller ones join the space they touch most. Without strips the region is one space.
std::vector<SpaceCells> SplitRegion(const Grid& grid, const std::vector<int>& cells,
                                    const std::vector<WallLine2d>& walls,
                                    const std::vector<CorridorStrip>& strips,
                                    const RoomConfig& config);

/// Side lengths (long, short) of the minimum-area rectangle around the polygon, metres.
Eigen::Vector2d MinAreaRectangle(const Polygon2d& poly);

/// True when the outline is a corridor by its shape: long side / short side >=
/// corridor_min_aspect and short side <= corridor_max_width_m.
bool IsElongated(const Polygon2d& poly, const RoomConfig& config);

}  // namespace strux::rooms
