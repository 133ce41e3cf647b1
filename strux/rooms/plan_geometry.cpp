#include "strux/rooms/plan_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strux::rooms {

namespace {

using mapping::MapComponent;
using semantics::SemanticClass;

// A wall normal this close to up (|n . up| above it) is no vertical surface.
constexpr double kMaxWallNormalUp = 0.5;

Eigen::Vector3d WorldPoint(const mapping::PlaneBasis& b, const Eigen::Vector2d& st) {
  return b.origin_world + st.x() * b.axis_u + st.y() * b.axis_v;
}

bool IsUsableWall(const MapComponent& c, const Eigen::Vector3d& up) {
  return c.valid && c.label == SemanticClass::kWall && !c.segments.empty() &&
         std::abs(c.plane_world.normal.dot(up)) < kMaxWallNormalUp;
}

// Any unit vector perpendicular to `up`.
Eigen::Vector3d AnyHorizontal(const Eigen::Vector3d& up) {
  const Eigen::Vector3d seed =
      std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (seed - seed.dot(up) * up).normalized();
}

}  // namespace

double WallLine2d::ObservedLength() const {
  double sum = 0.0;
  for (const Interval& i : observed) sum += i.second - i.first;
  return sum;
}

PlanFrame MakePlanFrame(const std::vector<MapComponent>& components,
                        const Eigen::Vector3d& up_world) {
  PlanFrame f;
  f.up = up_world.norm() > 0.0 ? up_world.normalized() : Eigen::Vector3d::UnitZ();
  f.e1 = AnyHorizontal(f.up);
  f.e2 = f.up.cross(f.e1);
  // Align e1 with the longest wall: its horizontal direction is normal x up.
  const std::vector<WallLine2d> walls = ProjectWalls(components, f);
  const WallLine2d* best = nullptr;
  for (const WallLine2d& w : walls) {
    if (!best || w.ObservedLength() > best->ObservedLength()) best = &w;
  }
  if (best) {
    const Eigen::Vector3d dir = best->dir.x() * f.e1 + best->dir.y() * f.e2;
    f.e1 = dir.normalized();
    f.e2 = f.up.cross(f.e1);
  }
  return f;
}

std::vector<WallLine2d> ProjectWalls(const std::vector<MapComponent>& components,
                                     const PlanFrame& frame) {
  std::vector<WallLine2d> out;
  for (const MapComponent& c : components) {
    if (!IsUsableWall(c, frame.up)) continue;
    WallLine2d w;
    w.component_id = c.id;
    const Eigen::Vector3d& n = c.plane_world.normal;
    w.normal = Eigen::Vector2d(frame.e1.dot(n), frame.e2.dot(n)).normalized();
    w.dir = Eigen::Vector2d(w.normal.y(), -w.normal.x());
    // Offset of the vertical line through a plane point (the foot of the origin on the plane).
    const Eigen::Vector3d on_plane = -c.plane_world.d * n;
    w.offset = -w.normal.dot(frame.To2d(on_plane));
    w.top_m = -std::numeric_limits<double>::infinity();
    std::vector<Interval> pieces;
    for (const mapping::Segment& seg : c.segments) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Eigen::Vector2d& st : seg.polygon_plane) {
        const Eigen::Vector3d p = WorldPoint(c.basis, st);
        const double s = w.Param(frame.To2d(p));
        lo = std::min(lo, s);
        hi = std::max(hi, s);
        w.top_m = std::max(w.top_m, frame.Height(p));
      }
      if (hi > lo) pieces.emplace_back(lo, hi);
    }
    w.observed = MergeIntervals(std::move(pieces));
    if (!w.observed.empty()) out.push_back(std::move(w));
  }
  return out;
}

std::vector<FloorPatch2d> ProjectFloors(const std::vector<MapComponent>& components,
                                        const PlanFrame& frame) {
  std::vector<FloorPatch2d> out;
  for (const MapComponent& c : components) {
    if (!c.valid || c.label != SemanticClass::kFloor) continue;
    FloorPatch2d f;
    f.component_id = c.id;
    f.plane_world = c.plane_world;
    for (const mapping::Segment& seg : c.segments) {
      Polygon2d poly;
      for (const Eigen::Vector2d& st : seg.polygon_plane) {
        poly.push_back(frame.To2d(WorldPoint(c.basis, st)));
      }
      if (poly.size() >= 3) f.outlines.push_back(std::move(poly));
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<Interval> MergeIntervals(std::vector<Interval> intervals) {
  std::sort(intervals.begin(), intervals.end());
  std::vector<Interval> out;
  for (const Interval& i : intervals) {
    if (!out.empty() && i.first <= out.back().second) {
      out.back().second = std::max(out.back().second, i.second);
    } else {
      out.push_back(i);
    }
  }
  return out;
}

std::vector<Interval> Gaps(const std::vector<Interval>& intervals) {
  std::vector<Interval> out;
  for (size_t i = 1; i < intervals.size(); ++i) {
    out.emplace_back(intervals[i - 1].second, intervals[i].first);
  }
  return out;
}

bool Intersect(const WallLine2d& a, const WallLine2d& b, Eigen::Vector2d* point) {
  Eigen::Matrix2d m;
  m << a.normal.transpose(), b.normal.transpose();
  if (std::abs(m.determinant()) < 1e-6) return false;
  *point = m.inverse() * Eigen::Vector2d(-a.offset, -b.offset);
  return true;
}

namespace {

// Closes the gaps of one wall up to `max_gap`.
std::vector<Interval> CloseGaps(const std::vector<Interval>& observed, double max_gap) {
  std::vector<Interval> out;
  for (const Interval& i : observed) {
    if (!out.empty() && i.first - out.back().second <= max_gap) {
      out.back().second = std::max(out.back().second, i.second);
    } else {
      out.push_back(i);
    }
  }
  return out;
}

// Distance from parameter `s` to the interval `e` (0 inside).
double OutsideBy(double s, const Interval& e) {
  return std::max(0.0, std::max(e.first - s, s - e.second));
}

// The corner of the end of `w` at parameter `end` (direction `sign`: +1 for the high end) with
// the line of `other`: how far the end must grow to reach it (negative: the end already passes
// it), how far `other`'s extent stops short of it and (when given) how far the nearer end of
// `other`'s extent is from it. False when the lines are near parallel.
bool CornerOf(const WallLine2d& w, double end, double sign, const WallLine2d& other,
              const Interval& other_extent, const RoomConfig& config, double* grow,
              double* other_short, double* other_end = nullptr) {
  const double sin_min = std::sin(config.min_corner_angle_deg * M_PI / 180.0);
  if (std::abs(w.dir.x() * other.dir.y() - w.dir.y() * other.dir.x()) < sin_min) return false;
  Eigen::Vector2d x;
  if (!Intersect(w, other, &x)) return false;
  *grow = sign * (w.Param(x) - end);
  *other_short = OutsideBy(other.Param(x), other_extent);
  if (other_end != nullptr) {
    *other_end = std::min(std::abs(other.Param(x) - other_extent.first),
                          std::abs(other.Param(x) - other_extent.second));
  }
  return true;
}

// How far one end of wall `i` grows to a corner (+infinity: none). A corner that both walls
// nearly reach (corner_reach_m each) closes; so does one where the other wall ends, nearly
// reaching it, and the unobserved stretches of the two walls together are no longer than a door gap
// (max_door_gap_m: the end of this wall was hidden, e.g. behind a cupboard), unless this end
// already stands at a corner with another wall (a T-junction: a real end).
double EndGrowth(size_t i, double end, double sign, const std::vector<WallLine2d>& walls,
                 const std::vector<bool>& active, const std::vector<Interval>& extents,
                 const RoomConfig& config) {
  const double kNone = std::numeric_limits<double>::infinity();
  double near = kNone, far = kNone;
  bool anchored = false;
  for (size_t j = 0; j < walls.size(); ++j) {
    if (j == i || !active[j]) continue;
    double grow = 0.0, other_short = 0.0, other_end = 0.0;
    if (!CornerOf(walls[i], end, sign, walls[j], extents[j], config, &grow, &other_short,
                  &other_end))
      continue;
    if (other_short > config.corner_reach_m) continue;
    if (std::abs(grow) <= config.corner_reach_m) {
      if (grow <= 0.0)
        anchored = true;
      else
        near = std::min(near, grow);
    } else if (grow > 0.0 && other_end <= config.corner_reach_m &&
               grow + other_short <= config.max_door_gap_m) {
      // The other wall ends at the corner (an L, not a T that a cupboard side stands against).
      far = std::min(far, grow);
    }
  }
  if (std::isfinite(near)) return near;
  return anchored ? kNone : far;
}

}  // namespace

bool EndAtCorner(const std::vector<WallLine2d>& walls, const std::vector<bool>& active,
                 const std::vector<std::vector<Interval>>& spans, size_t i, bool high_end,
                 const RoomConfig& config) {
  if (spans[i].empty()) return false;
  const double end = high_end ? spans[i].back().second : spans[i].front().first;
  for (size_t j = 0; j < walls.size(); ++j) {
    if (j == i || !active[j] || spans[j].empty()) continue;
    double grow = 0.0, other_short = 0.0;
    const Interval extent{spans[j].front().first, spans[j].back().second};
    if (CornerOf(walls[i], end, high_end ? 1.0 : -1.0, walls[j], extent, config, &grow,
                 &other_short) &&
        std::abs(grow) <= config.corner_reach_m && other_short <= config.corner_reach_m) {
      return true;
    }
  }
  return false;
}

std::vector<std::vector<Interval>> ClosedSpans(const std::vector<WallLine2d>& walls,
                                               const std::vector<bool>& active,
                                               const RoomConfig& config) {
  std::vector<std::vector<Interval>> spans(walls.size());
  for (size_t i = 0; i < walls.size(); ++i) {
    if (active[i]) spans[i] = CloseGaps(walls[i].observed, config.max_door_gap_m);
  }
  // Two rounds: a wall grown to a hidden corner in the first lets the other wall of that corner
  // reach it in the second. Each round measures against the previous one's spans, so the result
  // does not depend on the order of the walls.
  std::vector<std::vector<Interval>> out = spans;
  for (int round = 0; round < 2; ++round) {
    std::vector<Interval> extents(walls.size(), Interval{0.0, 0.0});
    for (size_t i = 0; i < walls.size(); ++i) {
      if (active[i]) extents[i] = {out[i].front().first, out[i].back().second};
    }
    for (size_t i = 0; i < walls.size(); ++i) {
      if (!active[i]) continue;
      const double grow_lo = EndGrowth(i, extents[i].first, -1.0, walls, active, extents, config);
      const double grow_hi = EndGrowth(i, extents[i].second, 1.0, walls, active, extents, config);
      if (std::isfinite(grow_lo)) out[i].front().first = extents[i].first - grow_lo;
      if (std::isfinite(grow_hi)) out[i].back().second = extents[i].second + grow_hi;
    }
  }
  return out;
}

}  // namespace strux::rooms
