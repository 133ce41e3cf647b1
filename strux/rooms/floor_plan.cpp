#include "strux/rooms/floor_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strux::rooms {

namespace {

constexpr int kDx[4] = {1, 0, -1, 0};
constexpr int kDy[4] = {0, 1, 0, -1};

// Bounding box of the spans' end points and the path.
void PlanBounds(const std::vector<WallLine2d>& walls,
                const std::vector<std::vector<Interval>>& spans,
                const std::vector<Eigen::Vector2d>& path_2d, Eigen::Vector2d* lo,
                Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  *hi = -*lo;
  auto grow = [&](const Eigen::Vector2d& q) {
    *lo = lo->cwiseMin(q);
    *hi = hi->cwiseMax(q);
  };
  for (size_t i = 0; i < walls.size(); ++i) {
    for (const Interval& s : spans[i]) {
      grow(walls[i].At(s.first));
      grow(walls[i].At(s.second));
    }
  }
  for (const Eigen::Vector2d& q : path_2d) grow(q);
  if (!(lo->x() <= hi->x())) *lo = *hi = Eigen::Vector2d::Zero();
}

// Marks the cells whose centre lies within `radius` of the segment [a, b].
void RasteriseSegment(const Grid& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                      double radius, std::vector<uint8_t>* cells) {
  const Eigen::Vector2d lo = a.cwiseMin(b).array() - radius, hi = a.cwiseMax(b).array() + radius;
  const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.min.x()) / g.cell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - g.min.y()) / g.cell)));
  const int x1 = std::min(g.nx - 1, static_cast<int>(std::floor((hi.x() - g.min.x()) / g.cell)));
  const int y1 = std::min(g.ny - 1, static_cast<int>(std::floor((hi.y() - g.min.y()) / g.cell)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const int i = g.Index(x, y);
      if (SegmentDistance(g.Center(i), a, b) <= radius) (*cells)[i] = 1;
    }
  }
}

// Scanline fill of a polygon (cells whose centre is inside).
void RasterisePolygon(const Grid& g, const Polygon2d& poly, std::vector<uint8_t>* cells) {
  std::vector<double> xs;
  for (int y = 0; y < g.ny; ++y) {
    const double cy = g.min.y() + (y + 0.5) * g.cell;
    xs.clear();
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Eigen::Vector2d &a = poly[i], &b = poly[j];
      if ((a.y() > cy) != (b.y() > cy)) {
        xs.push_back(a.x() + (cy - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    }
    std::sort(xs.begin(), xs.end());
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int x0 = std::max(0, static_cast<int>(std::ceil((xs[k] - g.min.x()) / g.cell - 0.5)));
      const int x1 =
          std::min(g.nx - 1, static_cast<int>(std::floor((xs[k + 1] - g.min.x()) / g.cell - 0.5)));
      for (int x = x0; x <= x1; ++x) (*cells)[g.Index(x, y)] = 1;
    }
  }
}

// Chamfer distance (cells) from every cell to the nearest set cell of a w x h mask.
std::vector<float> DistanceToSet(const std::vector<uint8_t>& m, int w, int h) {
  const float kInf = 1e9f, kDiag = 1.41421356f;
  std::vector<float> d(m.size());
  for (size_t i = 0; i < m.size(); ++i) d[i] = m[i] ? 0.0f : kInf;
  auto relax = [&](int x, int y, int dx, int dy, float cost) {
    const int nx = x + dx, ny = y + dy;
    if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
    d[y * w + x] = std::min(d[y * w + x], d[ny * w + nx] + cost);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      relax(x, y, -1, 0, 1.0f), relax(x, y, 0, -1, 1.0f);
      relax(x, y, -1, -1, kDiag), relax(x, y, 1, -1, kDiag);
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    for (int x = w - 1; x >= 0; --x) {
      relax(x, y, 1, 0, 1.0f), relax(x, y, 0, 1, 1.0f);
      relax(x, y, 1, 1, kDiag), relax(x, y, -1, 1, kDiag);
    }
  }
  return d;
}

// Cells within `r` (cells) of the set.
std::vector<uint8_t> Dilate(const std::vector<uint8_t>& m, int w, int h, double r) {
  const std::vector<float> d = DistanceToSet(m, w, h);
  std::vector<uint8_t> out(m.size());
  for (size_t i = 0; i < m.size(); ++i) out[i] = d[i] <= r + 1e-6 ? 1 : 0;
  return out;
}

std::vector<uint8_t> Closing(const std::vector<uint8_t>& m, int w, int h, double r) {
  if (r <= 0.0) return m;
  std::vector<uint8_t> grown = Dilate(m, w, h, r);
  for (uint8_t& v : grown) v = !v;
  std::vector<uint8_t> out = Dilate(grown, w, h, r);
  for (uint8_t& v : out) v = !v;
  return out;
}

// `seed` when it is free; a camera on a wall cell seeds nothing (a free cell next to it may lie
// behind the wall); one over unobserved floor moves to observed floor within two cells.
int FreeSeed(const FloorPlan& plan, int seed, bool within_floor) {
  const Grid& g = plan.grid;
  if (plan.wall[seed]) return -1;
  auto free = [&](int i) { return !plan.wall[i] && (!within_floor || plan.floor_seen[i]); };
  const int sx = seed % g.nx, sy = seed / g.nx;
  for (int r = 0; r <= 2; ++r) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        if (g.Inside(sx + dx, sy + dy) && free(g.Index(sx + dx, sy + dy))) {
          return g.Index(sx + dx, sy + dy);
        }
      }
    }
  }
  return -1;
}

}  // namespace

int Grid::IndexOf(const Eigen::Vector2d& q) const {
  const int ix = static_cast<int>(std::floor((q.x() - min.x()) / cell));
  const int iy = static_cast<int>(std::floor((q.y() - min.y()) / cell));
  return Inside(ix, iy) ? Index(ix, iy) : -1;
}

Eigen::Vector2d Grid::Center(int index) const {
  return min + cell * Eigen::Vector2d(index % nx + 0.5, index / nx + 0.5);
}

FloorPlan BuildFloorPlan(const std::vector<WallLine2d>& walls,
                         const std::vector<std::vector<Interval>>& spans,
                         const std::vector<FloorPatch2d>& floors,
                         const std::vector<Eigen::Vector2d>& path_2d, const RoomConfig& config) {
  Eigen::Vector2d lo, hi;
  PlanBounds(walls, spans, path_2d, &lo, &hi);
  FloorPlan plan;
  Grid& g = plan.grid;
  const Eigen::Vector2d size = (hi - lo).array() + 2.0 * config.grid_margin_m;
  // Coarsen the cell rather than allocate an unbounded grid (a far outlier on the path).
  g.cell = std::max(config.cell_m, std::sqrt(size.x() * size.y() / config.max_grid_cells));
  g.min = lo.array() - config.grid_margin_m;
  g.nx = static_cast<int>(std::ceil(size.x() / g.cell)) + 1;
  g.ny = static_cast<int>(std::ceil(size.y() / g.cell)) + 1;
  plan.wall.assign(g.Size(), 0);
  // At least half a cell diagonal, so that a raster line is 4-connected and cannot be leaked.
  const double radius = std::max(config.wall_half_thickness_m, 0.75 * g.cell);
  for (size_t i = 0; i < walls.size(); ++i) {
    for (const Interval& s : spans[i]) {
      RasteriseSegment(g, walls[i].At(s.first), walls[i].At(s.second), radius, &plan.wall);
    }
  }
  bool any_floor = false;
  std::vector<uint8_t> floor(g.Size(), 0);
  for (const FloorPatch2d& f : floors) {
    for (const Polygon2d& poly : f.outlines) {
      RasterisePolygon(g, poly, &floor);
      any_floor = true;
    }
  }
  if (any_floor) plan.floor_seen = Closing(floor, g.nx, g.ny, config.floor_closing_m / g.cell);
  return plan;
}

std::vector<Region> FloodRegions(const FloorPlan& plan, const std::vector<int>& seeds,
                                 bool within_floor) {
  const Grid& g = plan.grid;
  std::vector<Region> regions;
  if (within_floor && plan.floor_seen.empty()) return regions;
  std::vector<int> label(g.Size(), -1);
  std::vector<int> queue;
  for (int seed : seeds) {
    const int start = seed < 0 ? -1 : FreeSeed(plan, seed, within_floor);
    if (start < 0) continue;
    if (label[start] >= 0) {
      regions[label[start]].seeds.push_back(seed);
      continue;
    }
    Region r;
    r.seeds.push_back(seed);
    const int id = static_cast<int>(regions.size());
    queue.assign(1, start);
    label[start] = id;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int c = queue[head], cx = c % g.nx, cy = c / g.nx;
      if (cx == 0 || cy == 0 || cx == g.nx - 1 || cy == g.ny - 1) r.touches_border = true;
      for (int k = 0; k < 4; ++k) {
        const int nx = cx + kDx[k], ny = cy + kDy[k];
        if (!g.Inside(nx, ny)) continue;
        const int n = g.Index(nx, ny);
        if (label[n] >= 0 || plan.wall[n] || (within_floor && !plan.floor_seen[n])) continue;
        label[n] = id;
        queue.push_back(n);
      }
    }
    r.cells = queue;
    regions.push_back(std::move(r));
  }
  return regions;
}

std::vector<int> PolygonCells(const Grid& grid, const Polygon2d& poly) {
  std::vector<uint8_t> in(grid.Size(), 0);
  if (poly.size() >= 3) RasterisePolygon(grid, poly, &in);
  std::vector<int> cells;
  for (int i = 0; i < grid.Size(); ++i) {
    if (in[i]) cells.push_back(i);
  }
  return cells;
}

CellMask MakeMask(const Grid& grid, const std::vector<int>& cells, int pad) {
  CellMask mask;
  if (cells.empty()) return mask;
  int x0 = grid.nx, y0 = grid.ny, x1 = -1, y1 = -1;
  for (int c : cells) {
    x0 = std::min(x0, c % grid.nx), x1 = std::max(x1, c % grid.nx);
    y0 = std::min(y0, c / grid.nx), y1 = std::max(y1, c / grid.nx);
  }
  mask.x0 = x0 - pad, mask.y0 = y0 - pad;
  mask.w = x1 - x0 + 1 + 2 * pad, mask.h = y1 - y0 + 1 + 2 * pad;
  mask.m.assign(static_cast<size_t>(mask.w) * mask.h, 0);
  for (int c : cells) mask.m[(c / grid.nx - mask.y0) * mask.w + (c % grid.nx - mask.x0)] = 1;
  return mask;
}

std::vector<int> MaskCells(const Grid& grid, const CellMask& mask) {
  std::vector<int> cells;
  for (int y = 0; y < mask.h; ++y) {
    for (int x = 0; x < mask.w; ++x) {
      if (mask.m[y * mask.w + x] && grid.Inside(mask.x0 + x, mask.y0 + y)) {
        cells.push_back(grid.Index(mask.x0 + x, mask.y0 + y));
      }
    }
  }
  return cells;
}

void FillHoles(CellMask* mask) {
  const int w = mask->w, h = mask->h;
  std::vector<uint8_t> outside(mask->m.size(), 0);
  std::vector<int> queue;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
      if (border && !mask->m[y * w + x]) outside[y * w + x] = 1, queue.push_back(y * w + x);
    }
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head], cx = c % w, cy = c / w;
    for (int k = 0; k < 4; ++k) {
      const int nx = cx + kDx[k], ny = cy + kDy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int n = ny * w + nx;
      if (outside[n] || mask->m[n]) continue;
      outside[n] = 1;
      queue.push_back(n);
    }
  }
  for (size_t i = 0; i < outside.size(); ++i) mask->m[i] = !outside[i];
}

void CloseMask(CellMask* mask, double radius_cells) {
  mask->m = Closing(mask->m, mask->w, mask->h, radius_cells);
}

double WallBoundaryFraction(const FloorPlan& plan, const CellMask& mask, int reach_cells) {
  const Grid& g = plan.grid;
  int edges = 0, walled = 0;
  for (int y = 0; y < mask.h; ++y) {
    for (int x = 0; x < mask.w; ++x) {
      if (!mask.m[y * mask.w + x]) continue;
      for (int k = 0; k < 4; ++k) {
        if (mask.At(x + kDx[k], y + kDy[k])) continue;
        ++edges;
        for (int step = 1; step <= std::max(1, reach_cells); ++step) {
          const int gx = mask.x0 + x + step * kDx[k], gy = mask.y0 + y + step * kDy[k];
          if (!g.Inside(gx, gy)) break;
          if (plan.wall[g.Index(gx, gy)]) {
            ++walled;
            break;
          }
        }
      }
    }
  }
  return edges ? static_cast<double>(walled) / edges : 0.0;
}

}  // namespace strux::rooms
