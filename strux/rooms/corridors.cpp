#include "strux/rooms/corridors.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace strux::rooms {

namespace {

constexpr int kDx[4] = {1, 0, -1, 0};
constexpr int kDy[4] = {0, 1, 0, -1};
// Share of a cross-section that must lie in the region for a strip to grow through it.
constexpr double kExtendFreeFraction = 0.8;

// `b`'s span hull in `a`'s parameter.
Interval ProjectedExtent(const WallLine2d& a, const WallLine2d& b, const Interval& eb) {
  const double s0 = a.Param(b.At(eb.first)), s1 = a.Param(b.At(eb.second));
  return {std::min(s0, s1), std::max(s0, s1)};
}

// Length along `a` where the spans of `a` and of `b` (projected on `a`) overlap.
double SpanOverlap(const WallLine2d& a, const std::vector<Interval>& sa, const WallLine2d& b,
                   const std::vector<Interval>& sb) {
  double sum = 0.0;
  for (const Interval& x : sa) {
    for (const Interval& y : sb) {
      const Interval p = ProjectedExtent(a, b, y);
      sum += std::max(0.0, std::min(x.second, p.second) - std::max(x.first, p.first));
    }
  }
  return sum;
}

bool PathBetween(const WallLine2d& a, const WallLine2d& b, const Interval& overlap,
                 const std::vector<Eigen::Vector2d>& path_2d) {
  return std::any_of(path_2d.begin(), path_2d.end(), [&](const Eigen::Vector2d& q) {
    const double s = a.Param(q);
    return a.Distance(q) > 0.0 && b.Distance(q) > 0.0 && s >= overlap.first && s <= overlap.second;
  });
}

// Whether cell centre `c` lies in the strip between the lines, with `cross_tol` beyond each line
// and `axis_tol` beyond its ends (negative: that far inside).
bool InStrip(const CorridorStrip& s, const WallLine2d& a, const WallLine2d& b,
             const Eigen::Vector2d& c, double cross_tol, double axis_tol) {
  const double t = a.Param(c);
  return t >= s.lo - axis_tol && t <= s.hi + axis_tol && a.Distance(c) >= -cross_tol &&
         b.Distance(c) >= -cross_tol;
}

// Share of the cross-section of the strip at parameter `t` that lies in the region.
double CrossSectionFree(const Grid& grid, const std::vector<uint8_t>& in_region,
                        const WallLine2d& a, double t, double gap) {
  int total = 0, free = 0;
  for (double d = grid.cell; d <= gap - grid.cell; d += grid.cell) {
    const int i = grid.IndexOf(a.At(t) + d * a.normal);
    ++total;
    if (i >= 0 && in_region[i]) ++free;
  }
  return total ? static_cast<double>(free) / total : 0.0;
}

void ExtendStrip(const Grid& grid, const std::vector<uint8_t>& in_region, const WallLine2d& a,
                 const RoomConfig& config, CorridorStrip* s) {
  const double reach = config.strip_max_extension_ratio * s->gap;
  const double lo0 = s->lo, hi0 = s->hi;
  while (s->hi - hi0 < reach &&
         CrossSectionFree(grid, in_region, a, s->hi + grid.cell, s->gap) >= kExtendFreeFraction) {
    s->hi += grid.cell;
  }
  while (lo0 - s->lo < reach &&
         CrossSectionFree(grid, in_region, a, s->lo - grid.cell, s->gap) >= kExtendFreeFraction) {
    s->lo -= grid.cell;
  }
}

// Cells of the region between the strip's lines (up to two cells past its ends, which the
// extension stops short of at a wall), and the share of the strip's core (further than `tol`
// from the lines) that lies in the region.
std::vector<int> StripCells(const Grid& grid, const std::vector<uint8_t>& in_region,
                            const CorridorStrip& s, const WallLine2d& a, const WallLine2d& b,
                            double tol, double* free_fraction) {
  Eigen::Vector2d lo = a.At(s.lo), hi = lo;
  const Eigen::Vector2d corners[3] = {a.At(s.hi), a.At(s.lo) + s.gap * a.normal,
                                      a.At(s.hi) + s.gap * a.normal};
  for (const Eigen::Vector2d& q : corners) {
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  const double slack = 2.0 * grid.cell;
  lo.array() -= slack, hi.array() += slack;
  const int x0 = std::max(0, static_cast<int>((lo.x() - grid.min.x()) / grid.cell));
  const int y0 = std::max(0, static_cast<int>((lo.y() - grid.min.y()) / grid.cell));
  const int x1 = std::min(grid.nx - 1, static_cast<int>((hi.x() - grid.min.x()) / grid.cell));
  const int y1 = std::min(grid.ny - 1, static_cast<int>((hi.y() - grid.min.y()) / grid.cell));
  std::vector<int> cells;
  int inside = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const int i = grid.Index(x, y);
      const Eigen::Vector2d c = grid.Center(i);
      if (!InStrip(s, a, b, c, 0.0, slack)) continue;
      if (InStrip(s, a, b, c, -tol, 0.0)) ++inside;  // well inside: should be free floor
      if (in_region[i]) cells.push_back(i);
    }
  }
  int core = 0;
  for (int i : cells) core += InStrip(s, a, b, grid.Center(i), -tol, 0.0) ? 1 : 0;
  *free_fraction = inside ? static_cast<double>(core) / inside : 0.0;
  return cells;
}

// Leftover connected parts of the region (owner == -2) become spaces or join a neighbour.
void AssignLeftovers(const Grid& grid, const std::vector<int>& cells, double min_cells,
                     std::vector<int>* owner, std::vector<SpaceCells>* spaces) {
  for (int start : cells) {
    if ((*owner)[start] != -2) continue;
    std::vector<int> part{start};
    (*owner)[start] = -3;
    std::map<int, int> contacts;
    for (size_t head = 0; head < part.size(); ++head) {
      const int c = part[head];
      for (int k = 0; k < 4; ++k) {
        const int nx = c % grid.nx + kDx[k], ny = c / grid.nx + kDy[k];
        if (!grid.Inside(nx, ny)) continue;
        const int n = grid.Index(nx, ny), o = (*owner)[n];
        if (o == -2) (*owner)[n] = -3, part.push_back(n);
        if (o >= 0) ++contacts[o];
      }
    }
    int target = -1;
    for (const auto& [space, count] : contacts) {
      if (target < 0 || count > contacts[target]) target = space;
    }
    if (static_cast<double>(part.size()) >= min_cells || target < 0) {
      target = static_cast<int>(spaces->size());
      spaces->push_back({});
    }
    for (int c : part) (*owner)[c] = target;
    auto& dst = (*spaces)[target].cells;
    dst.insert(dst.end(), part.begin(), part.end());
  }
}

}  // namespace

std::vector<CorridorStrip> FacingPairs(const std::vector<WallLine2d>& walls,
                                       const std::vector<std::vector<Interval>>& spans,
                                       const std::vector<Eigen::Vector2d>& path_2d,
                                       const RoomConfig& config) {
  std::vector<CorridorStrip> out;
  const double cos_par = std::cos(config.parallel_angle_deg * M_PI / 180.0);
  for (size_t i = 0; i < walls.size(); ++i) {
    for (size_t j = i + 1; j < walls.size(); ++j) {
      if (spans[i].empty() || spans[j].empty()) continue;
      const WallLine2d &a = walls[i], &b = walls[j];
      if (a.normal.dot(b.normal) > -cos_par) continue;
      const Interval ea{spans[i].front().first, spans[i].back().second};
      const Interval eb{spans[j].front().first, spans[j].back().second};
      const double ga = a.Distance(b.At(0.5 * (eb.first + eb.second)));
      const double gb = b.Distance(a.At(0.5 * (ea.first + ea.second)));
      const double gap = 0.5 * (ga + gb);
      if (ga <= 0.0 || gb <= 0.0 || gap < config.corridor_min_width_m ||
          gap > config.corridor_max_width_m) {
        continue;
      }
      const Interval pb = ProjectedExtent(a, b, eb);
      const Interval overlap{std::max(ea.first, pb.first), std::min(ea.second, pb.second)};
      // The walls themselves must overlap that much, not only their hulls (two short pieces far
      // apart on one line face nothing in between).
      if (SpanOverlap(a, spans[i], b, spans[j]) < config.corridor_min_overlap_ratio * gap) continue;
      if (!PathBetween(a, b, overlap, path_2d)) continue;
      out.push_back({static_cast<int>(i), static_cast<int>(j), overlap.first, overlap.second, gap});
    }
  }
  return out;
}

std::vector<SpaceCells> SplitRegion(const Grid& grid, const std::vector<int>& cells,
                                    const std::vector<WallLine2d>& walls,
                                    const std::vector<CorridorStrip>& strips,
                                    const RoomConfig& config) {
  std::vector<uint8_t> in_region(grid.Size(), 0);
  for (int c : cells) in_region[c] = 1;
  std::vector<CorridorStrip> grown = strips;
  for (CorridorStrip& s : grown) ExtendStrip(grid, in_region, walls[s.wall_a], config, &s);
  std::vector<size_t> order(grown.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return grown[x].hi - grown[x].lo > grown[y].hi - grown[y].lo;
  });
  // owner: -1 outside the region, -2 unclaimed, >= 0 the space.
  std::vector<int> owner(grid.Size(), -1);
  for (int c : cells) owner[c] = -2;
  std::vector<SpaceCells> spaces;
  const double min_cells = config.min_space_area_m2 / (grid.cell * grid.cell);
  const double tol = config.wall_half_thickness_m + grid.cell;
  for (size_t k : order) {
    const CorridorStrip& s = grown[k];
    double free_fraction = 0.0;
    std::vector<int> mine =
        StripCells(grid, in_region, s, walls[s.wall_a], walls[s.wall_b], tol, &free_fraction);
    if (free_fraction < config.strip_min_free_fraction) continue;
    mine.erase(std::remove_if(mine.begin(), mine.end(), [&](int c) { return owner[c] != -2; }),
               mine.end());
    if (static_cast<double>(mine.size()) < min_cells) continue;
    for (int c : mine) owner[c] = static_cast<int>(spaces.size());
    spaces.push_back({std::move(mine), true});
  }
  AssignLeftovers(grid, cells, min_cells, &owner, &spaces);
  return spaces;
}

Eigen::Vector2d MinAreaRectangle(const Polygon2d& poly) {
  const Polygon2d hull = ConvexHull(poly);
  Eigen::Vector2d best(0.0, 0.0);
  double best_area = -1.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.norm() < 1e-12) continue;
    const Eigen::Vector2d u = e.normalized(), v(-u.y(), u.x());
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (const Eigen::Vector2d& p : hull) {
      u0 = std::min(u0, u.dot(p)), u1 = std::max(u1, u.dot(p));
      v0 = std::min(v0, v.dot(p)), v1 = std::max(v1, v.dot(p));
    }
    const double area = (u1 - u0) * (v1 - v0);
    if (best_area < 0.0 || area < best_area) {
      best_area = area;
      best = {std::max(u1 - u0, v1 - v0), std::min(u1 - u0, v1 - v0)};
    }
  }
  return best;
}

bool IsElongated(const Polygon2d& poly, const RoomConfig& config) {
  const Eigen::Vector2d size = MinAreaRectangle(poly);
  return size.y() > 0.0 && size.y() <= config.corridor_max_width_m &&
         size.x() >= config.corridor_min_aspect * size.y();
}

}  // namespace strux::rooms
