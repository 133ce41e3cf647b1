#include "strux/rooms/room_validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "strux/mapping/segments.hpp"

namespace strux::rooms {

namespace {

// Length of `front`'s observed intervals that overlaps the intervals `back_spans` of `back`,
// measured along `back`.
double OverlapLength(const WallLine2d& front, const WallLine2d& back,
                     const std::vector<Interval>& back_spans) {
  double sum = 0.0;
  for (const Interval& f : front.observed) {
    const double s0 = back.Param(front.At(f.first)), s1 = back.Param(front.At(f.second));
    const double lo = std::min(s0, s1), hi = std::max(s0, s1);
    for (const Interval& b : back_spans) {
      sum += std::max(0.0, std::min(hi, b.second) - std::max(lo, b.first));
    }
  }
  return sum;
}

// `front` stands before `back`, facing the same way, over the part of `back` that is observed
// or closed (`back_spans`: the stretch of the back wall hidden behind the front is not observed),
// and ends lower than the height walls reach (`reference_top_m`: the tallest wall's top; the
// back wall's own top is often not seen, e.g. when it was observed only beside the front).
bool Occludes(const WallLine2d& front, const WallLine2d& back,
              const std::vector<Interval>& back_spans, double reference_top_m,
              const RoomConfig& config) {
  const double cos_par = std::cos(config.parallel_angle_deg * M_PI / 180.0);
  if (front.normal.dot(back.normal) < cos_par) return false;
  const Interval e = front.Extent();
  const double gap = back.Distance(front.At(0.5 * (e.first + e.second)));
  if (gap < config.occluder_min_gap_m || gap > config.occluder_max_gap_m) return false;
  if (front.top_m > reference_top_m - config.occluder_top_margin_m) return false;
  return OverlapLength(front, back, back_spans) >=
         config.occluder_min_overlap * front.ObservedLength();
}

// Whether the camera was between `front` and the wall behind it, within the front's extent
// (the front is then a wall of the space the camera walked in, e.g. of a narrow corridor).
bool CameraBehind(const WallLine2d& front, const WallLine2d& back,
                  const std::vector<Eigen::Vector2d>& path_2d) {
  const Interval e = front.Extent();
  return std::any_of(path_2d.begin(), path_2d.end(), [&](const Eigen::Vector2d& q) {
    const double s = front.Param(q);
    return front.Distance(q) < 0.0 && back.Distance(q) > 0.0 && s >= e.first && s <= e.second;
  });
}

// A short surface perpendicular to `back`, standing on its free side with one end against it,
// that ends lower than the walls reach (`reference_top_m`, as for a front): the side panel of a
// cupboard or a cabinet run against the wall.
bool SidePanel(const WallLine2d& side, const WallLine2d& back, double reference_top_m,
               const RoomConfig& config) {
  const double sin_min = std::sin(config.min_corner_angle_deg * M_PI / 180.0);
  if (std::abs(side.normal.x() * back.normal.y() - side.normal.y() * back.normal.x()) < sin_min)
    return false;
  if (side.top_m > reference_top_m - config.occluder_top_margin_m) return false;
  const Interval e = side.Extent();
  const double d0 = back.Distance(side.At(e.first)), d1 = back.Distance(side.At(e.second));
  const double near = std::min(d0, d1), far = std::max(d0, d1);
  if (near < -config.occluder_min_gap_m || near > config.occluder_min_gap_m ||
      far > config.occluder_max_gap_m) {
    return false;
  }
  // The foot must land on the observed wall.
  const double s = back.Param(side.At(d0 < d1 ? e.first : e.second));
  return std::any_of(back.observed.begin(), back.observed.end(), [&](const Interval& i) {
    return s >= i.first - config.occluder_min_gap_m && s <= i.second + config.occluder_min_gap_m;
  });
}

// Sample points along the observed intervals, one per `step` metres and at both ends.
std::vector<Eigen::Vector2d> ObservedSamples(const WallLine2d& w, double step) {
  std::vector<Eigen::Vector2d> pts;
  for (const Interval& i : w.observed) {
    const int n = std::max(1, static_cast<int>(std::ceil((i.second - i.first) / step)));
    for (int k = 0; k <= n; ++k) pts.push_back(w.At(i.first + (i.second - i.first) * k / n));
  }
  return pts;
}

bool DeepInside(const Polygon2d& outline, const std::vector<Eigen::Vector2d>& pts, double margin) {
  return std::all_of(pts.begin(), pts.end(), [&](const Eigen::Vector2d& p) {
    return PointInPolygon(outline, p) && BoundaryDistance(outline, p) > margin;
  });
}

// Whether `a` passes through `b` inside one of `b_spans` (see CrossingWalls).
bool PassesThrough(const WallLine2d& a, const WallLine2d& b, const std::vector<Interval>& b_spans,
                   const RoomConfig& config) {
  const double sin_par = std::sin(config.parallel_angle_deg * M_PI / 180.0);
  if (std::abs(a.normal.x() * b.normal.y() - a.normal.y() * b.normal.x()) < sin_par) return false;
  double behind = 0.0, in_front = 0.0;
  for (const Interval& i : a.observed) {
    for (const double s : {i.first, i.second}) {
      const double d = b.Distance(a.At(s));
      behind = std::max(behind, -d);
      in_front = std::max(in_front, d);
    }
  }
  // A wall that ends at `b` (a corner or a T, from either side) pokes past its line only by its
  // outline's noise, a small share of its reach on the other side; a plane fitted across two
  // surfaces lies on both sides.
  const double depth = config.crossing_min_depth_m;
  if (std::min(behind, in_front) <
      std::max(depth, config.crossing_min_ratio * std::max(behind, in_front))) {
    return false;
  }
  Eigen::Vector2d x;
  if (!Intersect(a, b, &x)) return false;
  const double s = b.Param(x), margin = config.crossing_end_margin_m;
  return std::any_of(b_spans.begin(), b_spans.end(), [&](const Interval& span) {
    return s >= span.first + margin && s <= span.second - margin;
  });
}

// Height along up of `plane_world` above plan point `q`; NaN for a near-vertical plane.
double PlaneHeightAt(const Plane& plane_world, const PlanFrame& frame, const Eigen::Vector2d& q) {
  const double n_up = plane_world.normal.dot(frame.up);
  if (std::abs(n_up) < 0.5) return std::numeric_limits<double>::quiet_NaN();
  return -(plane_world.d + plane_world.normal.dot(frame.To3d(q, 0.0))) / n_up;
}

double OutlineArea(const FloorPatch2d& f) {
  double sum = 0.0;
  for (const Polygon2d& p : f.outlines) sum += Area(p);
  return sum;
}

// Area-weighted centroid of a floor's outlines (plan), or nullopt without area.
std::optional<Eigen::Vector2d> OutlineCentroid(const FloorPatch2d& f) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double weight = 0.0;
  for (const Polygon2d& p : f.outlines) {
    const double a = Area(p);
    sum += a * mapping::VertexMean(p);
    weight += a;
  }
  if (!(weight > 0.0)) return std::nullopt;
  return sum / weight;
}

}  // namespace

std::vector<int> CrossingWalls(const std::vector<WallLine2d>& walls, const RoomConfig& config) {
  const std::vector<std::vector<Interval>> spans =
      ClosedSpans(walls, std::vector<bool>(walls.size(), true), config);
  std::vector<int> out;
  for (size_t i = 0; i < walls.size(); ++i) {
    for (size_t j = 0; j < walls.size(); ++j) {
      if (i == j ||
          walls[j].ObservedLength() < config.crossing_length_ratio * walls[i].ObservedLength()) {
        continue;
      }
      if (PassesThrough(walls[i], walls[j], spans[j], config)) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

std::vector<int> RaisedFloors(const std::vector<FloorPatch2d>& floors, const PlanFrame& frame,
                              const RoomConfig& config) {
  std::vector<int> out;
  size_t main = floors.size();
  double main_area = 0.0;
  for (size_t k = 0; k < floors.size(); ++k) {
    const double a = OutlineArea(floors[k]);
    if (a > main_area) main = k, main_area = a;
  }
  if (main == floors.size()) return out;
  Polygon2d main_points;
  for (const Polygon2d& p : floors[main].outlines) {
    main_points.insert(main_points.end(), p.begin(), p.end());
  }
  const Polygon2d hull = ConvexHull(main_points);
  for (size_t k = 0; k < floors.size(); ++k) {
    const std::optional<Eigen::Vector2d> c = OutlineCentroid(floors[k]);
    if (k == main || !c || !PointInPolygon(hull, *c)) continue;
    const double rise = PlaneHeightAt(floors[k].plane_world, frame, *c) -
                        PlaneHeightAt(floors[main].plane_world, frame, *c);
    if (rise >= config.raised_floor_min_m && rise <= config.raised_floor_max_m) {
      out.push_back(static_cast<int>(k));
    }
  }
  return out;
}

std::vector<int> OccludingFronts(const std::vector<WallLine2d>& walls,
                                 const std::vector<Eigen::Vector2d>& path_2d,
                                 const RoomConfig& config) {
  std::vector<int> out;
  // Tops are lower bounds (the top of a wall is often not seen): a surface ending below both the
  // wall behind it and the tallest wall cannot be full height.
  double tallest = -std::numeric_limits<double>::infinity();
  for (const WallLine2d& w : walls) tallest = std::max(tallest, w.top_m);
  const std::vector<std::vector<Interval>> spans =
      ClosedSpans(walls, std::vector<bool>(walls.size(), true), config);
  for (size_t i = 0; i < walls.size(); ++i) {
    for (size_t j = 0; j < walls.size(); ++j) {
      if (i == j) continue;
      if ((Occludes(walls[i], walls[j], spans[j], tallest, config) &&
           !CameraBehind(walls[i], walls[j], path_2d)) ||
          SidePanel(walls[i], walls[j], tallest, config)) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

std::vector<int> InteriorWalls(const std::vector<WallLine2d>& walls,
                               const std::vector<bool>& active,
                               const std::vector<Polygon2d>& outlines, const RoomConfig& config) {
  std::vector<int> out;
  for (size_t i = 0; i < walls.size(); ++i) {
    if (!active[i]) continue;
    const std::vector<Eigen::Vector2d> pts = ObservedSamples(walls[i], 0.1);
    for (const Polygon2d& outline : outlines) {
      if (outline.size() >= 3 && DeepInside(outline, pts, config.interior_margin_m)) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

}  // namespace strux::rooms
