#include "strux/mapping/segments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strux::mapping {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// True when the closed segments [a0, a1] and [b0, b1] cross (proper crossings only: touching
/// and collinear overlaps are caught by the endpoint distances, which are then ~0).
bool Crosses(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0,
             const Eigen::Vector2d& b1) {
  const double d1 = Cross(a0, a1, b0), d2 = Cross(a0, a1, b1);
  const double d3 = Cross(b0, b1, a0), d4 = Cross(b0, b1, a1);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0)) && d1 != 0.0 && d2 != 0.0 &&
         d3 != 0.0 && d4 != 0.0;
}

double SegmentSegmentDistance(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1,
                              const Eigen::Vector2d& b0, const Eigen::Vector2d& b1) {
  if (Crosses(a0, a1, b0, b1)) return 0.0;
  return std::min({SegmentDistance(a0, b0, b1), SegmentDistance(a1, b0, b1),
                   SegmentDistance(b0, a0, a1), SegmentDistance(b1, a0, a1)});
}

/// True when some vertex of `pts` lies inside the (non-degenerate) polygon `poly`.
bool AnyVertexInside(const Polygon2d& poly, const Polygon2d& pts) {
  if (poly.size() < 3) return false;
  return std::any_of(pts.begin(), pts.end(),
                     [&](const Eigen::Vector2d& p) { return PointInPolygon(poly, p); });
}

/// Axis-aligned bounding box of a polygon.
struct Box {
  Eigen::Vector2d lo, hi;
};

Box BoundingBox(const Polygon2d& poly) {
  Box b{Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()),
        Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity())};
  for (const Eigen::Vector2d& p : poly) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  return b;
}

/// Distance between two boxes (0 when they overlap); +infinity when either is empty.
double BoxDistance(const Box& a, const Box& b) {
  if (!(a.lo.x() <= a.hi.x()) || !(b.lo.x() <= b.hi.x()))
    return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d gap = (a.lo - b.hi).cwiseMax(b.lo - a.hi).cwiseMax(0.0);
  return gap.norm();
}

}  // namespace

PlaneBasis MakeBasis(const Plane& plane, const Eigen::Vector3d& near_world,
                     const Eigen::Vector3d& up, const Eigen::Vector3d& hint_u) {
  const Eigen::Vector3d& n = plane.normal;
  PlaneBasis b;
  b.origin_world = near_world - plane.SignedDistance(near_world) * n;
  auto in_plane = [&](const Eigen::Vector3d& a) { return Eigen::Vector3d(a - a.dot(n) * n); };
  if (std::abs(n.dot(up)) < 0.7) {
    b.axis_v = in_plane(up).normalized();
    b.axis_u = b.axis_v.cross(n).normalized();
    return b;
  }
  // Horizontal-ish planes: keep the caller's axis (stable across refinements) when usable.
  Eigen::Vector3d u = in_plane(hint_u);
  if (u.norm() < 1e-6) u = in_plane(Eigen::Vector3d::UnitX());
  if (u.norm() < 1e-6) u = in_plane(Eigen::Vector3d::UnitY());
  b.axis_u = u.normalized();
  b.axis_v = n.cross(b.axis_u).normalized();
  return b;
}

Eigen::Vector2d ToPlane(const PlaneBasis& basis, const Eigen::Vector3d& p) {
  const Eigen::Vector3d r = p - basis.origin_world;
  return {r.dot(basis.axis_u), r.dot(basis.axis_v)};
}

Eigen::Vector3d ToWorld(const PlaneBasis& basis, const Eigen::Vector2d& st) {
  return basis.origin_world + st.x() * basis.axis_u + st.y() * basis.axis_v;
}

void Rebase(std::vector<Segment>& segments, const PlaneBasis& from, const PlaneBasis& to) {
  // The change of basis is affine: st' = A st + b (A = 2x2 of axis dot products).
  Eigen::Matrix2d A;
  A << to.axis_u.dot(from.axis_u), to.axis_u.dot(from.axis_v), to.axis_v.dot(from.axis_u),
      to.axis_v.dot(from.axis_v);
  const Eigen::Vector2d b = ToPlane(to, from.origin_world);
  for (Segment& s : segments) {
    for (Eigen::Vector2d& q : s.polygon_plane) q = A * q + b;
  }
}

Polygon2d ProjectFootprint(const PlaneBasis& basis, const std::vector<Eigen::Vector3d>& outline) {
  Polygon2d pts;
  pts.reserve(outline.size());
  for (const Eigen::Vector3d& p : outline) pts.push_back(ToPlane(basis, p));
  return ConvexHull(std::move(pts));
}

Eigen::Vector2d VertexMean(const Polygon2d& poly) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : poly) m += p;
  return poly.empty() ? m : Eigen::Vector2d(m / static_cast<double>(poly.size()));
}

Eigen::Vector2d NearestPoint(const Polygon2d& poly, const Eigen::Vector2d& p) {
  if (poly.size() >= 3 && PointInPolygon(poly, p)) return p;
  Eigen::Vector2d best = poly.empty() ? p : poly.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d ab = poly[(i + 1) % poly.size()] - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * ab;
    const double d = (p - q).squaredNorm();
    if (d < best_d) best_d = d, best = q;
  }
  return best;
}

double ConvexDistance(const Polygon2d& a, const Polygon2d& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  if (AnyVertexInside(a, b) || AnyVertexInside(b, a)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector2d& a0 = a[i];
    const Eigen::Vector2d& a1 = a[(i + 1) % a.size()];
    for (size_t j = 0; j < b.size(); ++j) {
      best = std::min(best, SegmentSegmentDistance(a0, a1, b[j], b[(j + 1) % b.size()]));
      if (best == 0.0) return 0.0;
    }
  }
  return best;
}

double DistanceToSegments(const std::vector<Segment>& segments, const Polygon2d& poly, int* nearest,
                          double limit_m) {
  double best = std::numeric_limits<double>::infinity();
  int best_i = -1;
  const Box box = BoundingBox(poly);
  for (size_t i = 0; i < segments.size(); ++i) {
    // The boxes' distance is a lower bound of the polygons' distance.
    const double bound = BoxDistance(box, BoundingBox(segments[i].polygon_plane));
    if (bound > limit_m || bound >= best) continue;
    const double d = ConvexDistance(segments[i].polygon_plane, poly);
    if (d <= limit_m && d < best) best = d, best_i = static_cast<int>(i);
  }
  if (nearest) *nearest = best_i;
  return best;
}

Polygon2d SimplifyConvex(Polygon2d poly, int max_vertices) {
  const size_t max_n = static_cast<size_t>(std::max(max_vertices, 3));
  while (poly.size() > max_n) {
    const size_t n = poly.size();
    size_t drop = 0;
    double least = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < n; ++i) {
      const double area = std::abs(Cross(poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]));
      if (area < least) least = area, drop = i;
    }
    poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  return poly;
}

void InsertSegment(std::vector<Segment>& segments, Polygon2d poly, int observations,
                   const SegmentConfig& config) {
  poly = SimplifyConvex(ConvexHull(std::move(poly)), config.max_vertices);
  if (poly.empty()) return;
  // Absorb the nearest segment while it is within the merge gap (the grown hull may reach
  // further ones), or while the component is at its segment cap.
  for (;;) {
    const bool at_cap = static_cast<int>(segments.size()) >= config.max_segments;
    int nearest = -1;
    DistanceToSegments(
        segments, poly, &nearest,
        at_cap ? std::numeric_limits<double>::infinity() : config.segment_merge_gap_m);
    if (nearest < 0) break;
    Segment& s = segments[static_cast<size_t>(nearest)];
    poly.insert(poly.end(), s.polygon_plane.begin(), s.polygon_plane.end());
    poly = SimplifyConvex(ConvexHull(std::move(poly)), config.max_vertices);
    observations += s.observations;
    segments.erase(segments.begin() + nearest);
  }
  segments.push_back({std::move(poly), observations});
}

}  // namespace strux::mapping
