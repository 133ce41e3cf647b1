#pragma once
/// \file segments.hpp
/// The extent of a map component: its plane basis (a 2D frame on the plane) and its segments
/// (convex polygons in that basis, one per connected piece of observed surface).
///
/// Segments grow by union of observed footprints: a footprint joins every segment it overlaps or
/// comes within `segment_merge_gap_m` of, the result being the convex hull; otherwise it is a new
/// segment. Pieces either side of a door (gap wider than the merge gap) stay apart until a
/// footprint that covers the gap is observed. Hulls are simplified above `max_vertices` and the
/// segment count is capped, so memory per component is bounded however long the sequence is.

#include <Eigen/Core>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/plane.hpp"
#include "strux/geometry/polygon.hpp"
#include "strux/mapping/map_types.hpp"

namespace strux::mapping {

/// Configuration of the segment union (part of ComponentMapConfig).
struct SegmentConfig {
  double segment_merge_gap_m = 0.2;  ///< Footprints / segments closer than this join, metres
                                     ///< (well below a door width, above footprint jitter).
  int max_vertices = 32;             ///< Hulls with more vertices are simplified to this many.
  int max_segments = 16;             ///< Per component; beyond it a new piece joins the nearest.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("SegmentConfig.") + what);
    };
    if (!(segment_merge_gap_m >= 0.0 && segment_merge_gap_m < 10.0))
      fail("segment_merge_gap_m: must be in [0, 10) m");
    if (max_vertices < 4) fail("max_vertices: must be >= 4");
    if (max_segments < 1) fail("max_segments: must be >= 1");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("segment_merge_gap_m", self.segment_merge_gap_m);
    v("max_vertices", self.max_vertices);
    v("max_segments", self.max_segments);
  }
};

/// A basis on `plane` through the projection of `near_world`. Vertical planes (|n . up| < 0.7)
/// get axis_v = up projected on the plane and axis_u = axis_v x n (horizontal); other planes
/// keep `hint_u` projected on the plane (world X when it is unusable) and axis_v = n x axis_u.
/// In both cases (axis_u, axis_v, n) is right-handed. `up` must be unit.
PlaneBasis MakeBasis(const Plane& plane, const Eigen::Vector3d& near_world,
                     const Eigen::Vector3d& up, const Eigen::Vector3d& hint_u);

/// (s, t) of world point `p` in `basis` (its orthogonal projection on the basis plane), metres.
Eigen::Vector2d ToPlane(const PlaneBasis& basis, const Eigen::Vector3d& p);

/// World point of (s, t) in `basis`, metres.
Eigen::Vector3d ToWorld(const PlaneBasis& basis, const Eigen::Vector2d& st);

/// Re-expresses `segments` given in `from` in the basis `to` (world points projected on the
/// new plane): used after a plane refinement and to move segments between components.
void Rebase(std::vector<Segment>& segments, const PlaneBasis& from, const PlaneBasis& to);

/// The convex hull of the world points `outline` projected into `basis`.
Polygon2d ProjectFootprint(const PlaneBasis& basis, const std::vector<Eigen::Vector3d>& outline);

/// Mean of the vertices (inside a convex polygon), metres; zero for an empty polygon.
Eigen::Vector2d VertexMean(const Polygon2d& poly);

/// The point of convex polygon `poly` (any number of vertices >= 1) nearest to `p`.
Eigen::Vector2d NearestPoint(const Polygon2d& poly, const Eigen::Vector2d& p);

/// Distance between two convex polygons (degenerate ones with 1-2 vertices allowed), metres:
/// 0 when they overlap or touch. O(n m).
double ConvexDistance(const Polygon2d& a, const Polygon2d& b);

/// Distance from `poly` to the nearest of `segments` within `limit_m` (+infinity when there is
/// none); the index of that segment (-1: none) in `nearest` when given. Segments whose bounding
/// box is farther than the limit or the best so far are skipped without the O(n m) test.
double DistanceToSegments(const std::vector<Segment>& segments, const Polygon2d& poly,
                          int* nearest = nullptr,
                          double limit_m = std::numeric_limits<double>::infinity());

/// Removes the vertices of convex polygon `poly` whose removal loses the least area until at
/// most `max_vertices` remain (the result lies inside the input).
Polygon2d SimplifyConvex(Polygon2d poly, int max_vertices);

/// Adds a convex polygon observed `observations` times to `segments` (see the file comment).
void InsertSegment(std::vector<Segment>& segments, Polygon2d poly, int observations,
                   const SegmentConfig& config);

}  // namespace strux::mapping
