#pragma once
/// \file polygon.hpp
/// Simple 2D polygons (vertices in order, either winding, not closed by a repeated vertex):
/// area, containment, boundary distance and the convex hull. Used by the map (segments in a
/// plane), the room finder (floor outlines) and the simulator (room floors).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace strux {

/// A simple 2D polygon, metres.
using Polygon2d = std::vector<Eigen::Vector2d>;

/// Signed area (shoelace), m^2: > 0 for counter-clockwise vertices.
inline double SignedArea(const Polygon2d& poly) {
  double a = 0.0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    a += poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
  }
  return poly.size() < 3 ? 0.0 : 0.5 * a;
}

/// Unsigned area, m^2.
inline double Area(const Polygon2d& poly) { return std::abs(SignedArea(poly)); }

/// True when `p` lies inside the polygon (even-odd rule; boundary points either way).
inline bool PointInPolygon(const Polygon2d& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

/// Distance from `p` to the segment [a, b], metres.
inline double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

/// Distance from `p` to the polygon's boundary, metres (+infinity for an empty polygon).
inline double BoundaryDistance(const Polygon2d& poly, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poly.size(); ++i) {
    best = std::min(best, SegmentDistance(p, poly[i], poly[(i + 1) % poly.size()]));
  }
  return best;
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points. Fewer
/// than three distinct non-collinear points give the degenerate hull of those points.
inline Polygon2d ConvexHull(Polygon2d pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  Polygon2d hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace strux
