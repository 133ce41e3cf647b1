#pragma once
/// \file plan_geometry.hpp
/// The map's walls and floors seen from above: a horizontal 2D frame (the "plan"), each wall as
/// a 2D line with the intervals along it where it was observed, each floor as its 2D outlines.
/// Gap closing and corner extension turn the observed intervals into the closed spans that the
/// floor plan rasterises.

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "strux/geometry/plane.hpp"
#include "strux/geometry/polygon.hpp"
#include "strux/mapping/map_types.hpp"
#include "strux/rooms/room_config.hpp"

namespace strux::rooms {

/// An interval [lo, hi] along a wall line, metres.
using Interval = std::pair<double, double>;

/// Horizontal 2D frame: plan point (x, y) = (e1 . p, e2 . p), height h = up . p, and
/// p = x e1 + y e2 + h up (e1, e2, up orthonormal, e1 x e2 = up, so plan polygons that are
/// counter-clockwise in (x, y) turn counter-clockwise about up).
struct PlanFrame {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< Unit up, world.
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();  ///< Plan x axis, world, horizontal.
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();  ///< Plan y axis, world, horizontal.

  /// Plan coordinates of world point `p`.
  Eigen::Vector2d To2d(const Eigen::Vector3d& p) const { return {e1.dot(p), e2.dot(p)}; }
  /// Height of world point `p` along up, metres.
  double Height(const Eigen::Vector3d& p) const { return up.dot(p); }
  /// World point at plan position `q` and height `h`.
  Eigen::Vector3d To3d(const Eigen::Vector2d& q, double h) const {
    return q.x() * e1 + q.y() * e2 + h * up;
  }
};

/// A wall component seen from above: points q with normal . q + offset = 0.
struct WallLine2d {
  int component_id = -1;                              ///< MapComponent::id.
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();  ///< Unit, toward the free side.
  double offset = 0.0;                                ///< Line offset, metres.
  Eigen::Vector2d dir = Eigen::Vector2d::UnitX();     ///< Unit along the line (normal rotated -90).
  std::vector<Interval> observed;  ///< Sorted, disjoint observed intervals along `dir`, measured
                                   ///< from the foot of the origin (-offset * normal).
  double top_m = 0.0;              ///< Highest observed point, height along up.

  /// Plan point at parameter `s` along the line.
  Eigen::Vector2d At(double s) const { return -offset * normal + s * dir; }
  /// Parameter of the projection of `q` on the line.
  double Param(const Eigen::Vector2d& q) const { return dir.dot(q); }
  /// Signed distance of `q` from the line, > 0 on the free side.
  double Distance(const Eigen::Vector2d& q) const { return normal.dot(q) + offset; }
  /// Observed length, metres.
  double ObservedLength() const;
  /// Hull of the observed intervals (lo of the first, hi of the last).
  Interval Extent() const { return {observed.front().first, observed.back().second}; }
};

/// A floor component seen from above.
struct FloorPatch2d {
  int component_id = -1;            ///< MapComponent::id.
  Plane plane_world;                ///< Its plane, world frame.
  std::vector<Polygon2d> outlines;  ///< Its segments, plan coordinates.
};

/// The plan frame for `up_world` (normalised here). e1 follows the horizontal direction of the
/// wall with the most observed length, so that Manhattan buildings lie along the grid.
PlanFrame MakePlanFrame(const std::vector<mapping::MapComponent>& components,
                        const Eigen::Vector3d& up_world);

/// Valid wall components with a near-horizontal normal and at least one segment, as lines.
std::vector<WallLine2d> ProjectWalls(const std::vector<mapping::MapComponent>& components,
                                     const PlanFrame& frame);

/// Valid floor components with their segments as plan outlines.
std::vector<FloorPatch2d> ProjectFloors(const std::vector<mapping::MapComponent>& components,
                                        const PlanFrame& frame);

/// Sorts and merges overlapping intervals.
std::vector<Interval> MergeIntervals(std::vector<Interval> intervals);

/// The gaps between consecutive intervals of a sorted disjoint list.
std::vector<Interval> Gaps(const std::vector<Interval>& intervals);

/// Closed spans of every wall in `active` (indices into `walls`): observed intervals with gaps up
/// to max_door_gap_m closed and the outer ends extended to a crossing wall's line within
/// corner_reach_m of both walls. One list per wall (empty for inactive walls).
std::vector<std::vector<Interval>> ClosedSpans(const std::vector<WallLine2d>& walls,
                                               const std::vector<bool>& active,
                                               const RoomConfig& config);

/// True when the end of wall `i` (its high end, else its low end, of `spans`) stands at a corner:
/// the line of another active wall crosses within corner_reach_m of it, and that wall's spans
/// reach within corner_reach_m of the crossing.
bool EndAtCorner(const std::vector<WallLine2d>& walls, const std::vector<bool>& active,
                 const std::vector<std::vector<Interval>>& spans, size_t i, bool high_end,
                 const RoomConfig& config);

/// Intersection of the lines of two walls; false when they are near parallel.
bool Intersect(const WallLine2d& a, const WallLine2d& b, Eigen::Vector2d* point);

}  // namespace strux::rooms
