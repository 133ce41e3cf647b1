// Outline of a set of cells: contour tracing along cell edges, Douglas-Peucker simplification
// and snapping of the edges onto the wall lines (declared in floor_plan.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "strux/rooms/floor_plan.hpp"

namespace strux::rooms {

namespace {

// Adds a cell at every diagonal pinch (two cells touching only at a corner), so that the outline
// of the mask is one simple loop. Returns true when it changed the mask.
bool FixPinches(CellMask* mask) {
  bool changed = false;
  for (int y = 0; y + 1 < mask->h; ++y) {
    for (int x = 0; x + 1 < mask->w; ++x) {
      const bool a = mask->At(x, y), b = mask->At(x + 1, y);
      const bool c = mask->At(x, y + 1), d = mask->At(x + 1, y + 1);
      if ((a && d && !b && !c) || (b && c && !a && !d)) {
        mask->m[y * mask->w + x] = 1;
        mask->m[y * mask->w + x + 1] = 1;
        changed = true;
      }
    }
  }
  return changed;
}

// The outer boundary of a hole-free, pinch-free mask as lattice corners (local cell units),
// counter-clockwise, one vertex per turn.
std::vector<Eigen::Vector2i> TraceLoop(const CellMask& mask) {
  const int vw = mask.w + 1;
  // out[v] = direction (0 +x, 1 +y, 2 -x, 3 -y) of the boundary edge leaving lattice vertex v.
  std::vector<int8_t> out(static_cast<size_t>(vw) * (mask.h + 1), -1);
  int start = -1;
  for (int y = 0; y < mask.h; ++y) {
    for (int x = 0; x < mask.w; ++x) {
      if (!mask.At(x, y)) continue;
      if (!mask.At(x, y - 1)) out[y * vw + x] = 0;
      if (!mask.At(x + 1, y)) out[y * vw + x + 1] = 1;
      if (!mask.At(x, y + 1)) out[(y + 1) * vw + x + 1] = 2;
      if (!mask.At(x - 1, y)) out[(y + 1) * vw + x] = 3;
      if (start < 0) start = y * vw + x;  // lowest row, leftmost: its bottom edge is outer
    }
  }
  std::vector<Eigen::Vector2i> loop;
  if (start < 0) return loop;
  static constexpr int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};
  int v = start, prev_dir = -1;
  for (size_t guard = 0; guard < out.size(); ++guard) {
    const int dir = out[v];
    if (dir < 0) break;
    if (dir != prev_dir) loop.emplace_back(v % vw, v / vw);
    prev_dir = dir;
    v += kDx[dir] + kDy[dir] * vw;
    if (v == start) break;
  }
  // The start vertex may sit in the middle of a straight edge.
  if (loop.size() > 2 && out[start] == prev_dir) loop.erase(loop.begin());
  return loop;
}

void DouglasPeucker(const Polygon2d& pts, size_t i0, size_t i1, double tol,
                    std::vector<bool>* keep) {
  double best = -1.0;
  size_t best_i = i0;
  for (size_t i = i0 + 1; i < i1; ++i) {
    const double d = SegmentDistance(pts[i], pts[i0], pts[i1]);
    if (d > best) best = d, best_i = i;
  }
  if (best <= tol) return;
  (*keep)[best_i] = true;
  DouglasPeucker(pts, i0, best_i, tol, keep);
  DouglasPeucker(pts, best_i, i1, tol, keep);
}

struct EdgeLine {
  Eigen::Vector2d point, dir;  // a point on the line and its unit direction
};

// The wall line the edge [a, b] lies along, if any: near parallel, both ends close, and the
// wall's span covering at least half the edge.
bool SnapLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
              const std::vector<WallLine2d>& walls, const std::vector<std::vector<Interval>>& spans,
              const RoomConfig& config, EdgeLine* line) {
  const double len = (b - a).norm();
  if (len < 1e-9) return false;
  const Eigen::Vector2d d = (b - a) / len;
  const double cos_max = std::cos(config.snap_angle_deg * M_PI / 180.0);
  double best = config.snap_distance_m;
  bool found = false;
  for (size_t i = 0; i < walls.size(); ++i) {
    const WallLine2d& w = walls[i];
    if (spans[i].empty() || std::abs(w.dir.dot(d)) < cos_max) continue;
    const double da = std::abs(w.Distance(a)), db = std::abs(w.Distance(b));
    if (std::max(da, db) > best) continue;
    const double s0 = std::min(w.Param(a), w.Param(b)), s1 = std::max(w.Param(a), w.Param(b));
    double covered = 0.0;
    for (const Interval& s : spans[i]) {
      covered += std::max(0.0, std::min(s1, s.second) - std::max(s0, s.first));
    }
    if (covered < 0.5 * (s1 - s0)) continue;
    best = std::max(da, db);
    *line = {w.At(0.0), w.dir};
    found = true;
  }
  return found;
}

// Replaces each vertex by the intersection of its two edge lines (when they cross nearby).
Polygon2d IntersectEdges(const Polygon2d& poly, const std::vector<EdgeLine>& lines,
                         double max_move) {
  Polygon2d out;
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const EdgeLine& e0 = lines[(i + n - 1) % n];  // edge ending at vertex i
    const EdgeLine& e1 = lines[i];                // edge starting at vertex i
    const double det = e0.dir.x() * e1.dir.y() - e0.dir.y() * e1.dir.x();
    Eigen::Vector2d v = poly[i];
    if (std::abs(det) > 0.17) {  // > ~10 deg: a real corner
      const Eigen::Vector2d r = e1.point - e0.point;
      const double t = (r.x() * e1.dir.y() - r.y() * e1.dir.x()) / det;
      const Eigen::Vector2d x = e0.point + t * e0.dir;
      if ((x - v).norm() <= max_move) v = x;
    } else {
      v = e1.point + (v - e1.point).dot(e1.dir) * e1.dir;
    }
    out.push_back(v);
  }
  return out;
}

// Drops vertices that make no turn and edges shorter than `min_len`.
Polygon2d DropStraight(Polygon2d poly, double min_len) {
  for (bool changed = true; changed && poly.size() > 3;) {
    changed = false;
    for (size_t i = 0; i < poly.size() && poly.size() > 3; ++i) {
      const Eigen::Vector2d& p = poly[(i + poly.size() - 1) % poly.size()];
      const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
      if ((poly[i] - p).norm() < min_len || SegmentDistance(poly[i], p, q) < 0.25 * min_len) {
        poly.erase(poly.begin() + static_cast<long>(i));
        changed = true;
      }
    }
  }
  return poly;
}

}  // namespace

Polygon2d SimplifyClosed(const Polygon2d& poly, double tol) {
  if (poly.size() <= 3) return poly;
  size_t far = 0;
  for (size_t i = 1; i < poly.size(); ++i) {
    if ((poly[i] - poly[0]).squaredNorm() > (poly[far] - poly[0]).squaredNorm()) far = i;
  }
  Polygon2d pts = poly;
  pts.push_back(poly[0]);
  std::vector<bool> keep(pts.size(), false);
  keep[0] = keep[far] = true;
  DouglasPeucker(pts, 0, far, tol, &keep);
  DouglasPeucker(pts, far, pts.size() - 1, tol, &keep);
  Polygon2d out;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    if (keep[i]) out.push_back(pts[i]);
  }
  return out;
}

Polygon2d OutlinePolygon(const Grid& grid, const std::vector<int>& cells,
                         const std::vector<WallLine2d>& walls,
                         const std::vector<std::vector<Interval>>& spans,
                         const RoomConfig& config) {
  // The free ring must be wider than the closing radius, or the closing grows into it.
  const double radius = config.outline_closing_m / grid.cell;
  CellMask mask = MakeMask(grid, cells, static_cast<int>(std::ceil(radius)) + 2);
  CloseMask(&mask, radius);
  for (int k = 0; k < 4; ++k) {
    FillHoles(&mask);
    if (!FixPinches(&mask)) break;
  }
  Polygon2d raw;
  for (const Eigen::Vector2i& v : TraceLoop(mask)) {
    raw.push_back(grid.min + grid.cell * Eigen::Vector2d(mask.x0 + v.x(), mask.y0 + v.y()));
  }
  Polygon2d poly = SimplifyClosed(raw, config.simplify_tolerance_m);
  if (poly.size() < 3) return poly;
  std::vector<EdgeLine> lines(poly.size());
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d &a = poly[i], &b = poly[(i + 1) % poly.size()];
    if (!SnapLine(a, b, walls, spans, config, &lines[i])) {
      lines[i] = {a, (b - a).normalized()};
    }
  }
  poly = IntersectEdges(poly, lines, 2.0 * config.snap_distance_m + grid.cell);
  poly = DropStraight(std::move(poly), 2.0 * grid.cell);
  if (SignedArea(poly) < 0.0) std::reverse(poly.begin(), poly.end());
  return poly;
}

}  // namespace strux::rooms
