#pragma once
/// \file floor_plan.hpp
/// The 2D floor plan: a grid over the plan frame with the walls rasterised as obstacles and the
/// observed floor, flood fills from the camera path into closed regions, and the outline of a
/// set of cells as a simplified polygon snapped onto the wall lines.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "strux/geometry/polygon.hpp"
#include "strux/rooms/plan_geometry.hpp"
#include "strux/rooms/room_config.hpp"

namespace strux::rooms {

/// A regular grid over the plan; cell (ix, iy) covers min + cell * [ix, ix+1] x [iy, iy+1].
struct Grid {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();  ///< Plan coordinates of the lower corner.
  double cell = 0.05;                             ///< Cell side, metres.
  int nx = 0;                                     ///< Columns.
  int ny = 0;                                     ///< Rows.

  int Size() const { return nx * ny; }
  bool Inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx && iy < ny; }
  int Index(int ix, int iy) const { return iy * nx + ix; }
  /// Cell index of plan point `q`, or -1 outside the grid.
  int IndexOf(const Eigen::Vector2d& q) const;
  /// Plan coordinates of the centre of cell `index`.
  Eigen::Vector2d Center(int index) const;
};

/// Walls and observed floor on the grid.
struct FloorPlan {
  Grid grid;                        ///< The grid.
  std::vector<uint8_t> wall;        ///< 1 for cells on a (closed, extended) wall span.
  std::vector<uint8_t> floor_seen;  ///< 1 for observed floor (closed); empty without a floor.
};

/// A 4-connected set of free cells reached from the camera path.
struct Region {
  std::vector<int> cells;       ///< Cell indices.
  bool touches_border = false;  ///< Reaches the grid's outer ring: not enclosed.
  std::vector<int> seeds;       ///< Camera-path cells that started or joined it.
};

/// Rasterises `spans` (one list per wall, see ClosedSpans) and the floors' outlines onto a grid
/// covering the spans and `path_2d` with config.grid_margin_m around them.
FloorPlan BuildFloorPlan(const std::vector<WallLine2d>& walls,
                         const std::vector<std::vector<Interval>>& spans,
                         const std::vector<FloorPatch2d>& floors,
                         const std::vector<Eigen::Vector2d>& path_2d, const RoomConfig& config);

/// Flood fills free cells from the camera cells `seeds` (-1 or a wall cell: no seed). With
/// `within_floor`, only observed floor cells are free (a seed over unobserved floor moves to
/// observed floor within two cells).
std::vector<Region> FloodRegions(const FloorPlan& plan, const std::vector<int>& seeds,
                                 bool within_floor);

/// A binary mask over a sub-box of the grid with a free ring of one cell around the cells.
struct CellMask {
  int x0 = 0, y0 = 0, w = 0, h = 0;  ///< Grid cell of local (0, 0) and the box size.
  std::vector<uint8_t> m;            ///< Row-major, 1 = in the set.
  bool At(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h && m[y * w + x]; }
};

/// The mask of `cells` (grid indices) with `pad` free cells around them.
CellMask MakeMask(const Grid& grid, const std::vector<int>& cells, int pad = 1);

/// Grid indices of the cells set in `mask`.
std::vector<int> MaskCells(const Grid& grid, const CellMask& mask);

/// Fills the holes of the mask (cells not 4-connected to its border).
void FillHoles(CellMask* mask);

/// Morphological closing of the mask with a disc of radius `radius_cells`.
void CloseMask(CellMask* mask, double radius_cells);

/// Share of the outer outline of `mask` (holes filled) that has a wall cell within
/// `reach_cells` outward. The grid border counts as open.
double WallBoundaryFraction(const FloorPlan& plan, const CellMask& mask, int reach_cells);

/// The outer outline of `cells` (closed by config.outline_closing_m, holes filled) as a
/// counter-clockwise plan polygon: traced along cell edges, simplified (Douglas-Peucker) and with
/// its edges snapped onto the nearby wall lines of `spans`.
Polygon2d OutlinePolygon(const Grid& grid, const std::vector<int>& cells,
                         const std::vector<WallLine2d>& walls,
                         const std::vector<std::vector<Interval>>& spans, const RoomConfig& config);

/// Grid indices of the cells whose centre lies inside the plan polygon.
std::vector<int> PolygonCells(const Grid& grid, const Polygon2d& poly);

/// Douglas-Peucker simplification of a closed polygon with tolerance `tol` (metres).
Polygon2d SimplifyClosed(const Polygon2d& poly, double tol);

}  // namespace strux::rooms
