#include "strux/rooms/room_detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "strux/rooms/corridors.hpp"
#include "strux/rooms/doors.hpp"
#include "strux/rooms/floor_plan.hpp"
#include "strux/rooms/plan_geometry.hpp"
#include "strux/rooms/room_validation.hpp"

namespace strux::rooms {

namespace {

// The map and the camera path seen from above.
struct PlanInput {
  PlanFrame frame;
  std::vector<WallLine2d> walls;
  std::vector<FloorPatch2d> floors;
  std::vector<Eigen::Vector2d> path_2d;
  double lowest_camera_m = 0.0;  // height of the lowest camera centre
};

// A room or corridor in the plan.
struct PlanSpace {
  Polygon2d outline;
  bool corridor = false;
};

// The spaces found with one set of active walls.
struct Pass {
  std::vector<std::vector<Interval>> spans;
  Grid grid;
  std::vector<PlanSpace> spaces;
  std::vector<int> space_of;  // space index per grid cell, -1 for none
};

PlanInput ProjectInput(const std::vector<mapping::MapComponent>& components,
                       const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& up) {
  PlanInput in;
  in.frame = MakePlanFrame(components, up);
  in.walls = ProjectWalls(components, in.frame);
  in.floors = ProjectFloors(components, in.frame);
  in.lowest_camera_m = path.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : path) {
    in.path_2d.push_back(in.frame.To2d(p));
    in.lowest_camera_m = std::min(in.lowest_camera_m, in.frame.Height(p));
  }
  return in;
}

// Closed regions reached from the path: enclosed by walls, or, for a region that leaks to the
// grid border, its parts on the observed floor whose outline is mostly walls.
std::vector<std::vector<int>> ClosedRegions(const FloorPlan& plan, const std::vector<int>& seeds,
                                            const RoomConfig& config) {
  const double min_cells = config.min_space_area_m2 / (plan.grid.cell * plan.grid.cell);
  const int reach = static_cast<int>(std::round(config.wall_boundary_reach_m / plan.grid.cell));
  std::vector<std::vector<int>> out;
  for (Region& r : FloodRegions(plan, seeds, false)) {
    if (static_cast<double>(r.cells.size()) < min_cells) continue;
    if (!r.touches_border) {
      out.push_back(std::move(r.cells));
      continue;
    }
    for (Region& s : FloodRegions(plan, r.seeds, true)) {
      if (s.touches_border || static_cast<double>(s.cells.size()) < min_cells) continue;
      CellMask mask = MakeMask(plan.grid, s.cells);
      FillHoles(&mask);
      if (WallBoundaryFraction(plan, mask, reach) >= config.min_wall_boundary_fraction) {
        out.push_back(std::move(s.cells));
      }
    }
  }
  return out;
}

// Parts of `cells` (4-connected, without the `blocked` cells) of at least `min_cells` cells that
// hold a camera cell of `seeds`.
int VisitedParts(const Grid& grid, const std::vector<int>& cells, std::vector<uint8_t>* mark,
                 const std::vector<uint8_t>& is_seed, double min_cells) {
  // mark: 1 = free cell of the region, 2 = visited, 0 = not in the region or blocked.
  int parts = 0;
  std::vector<int> queue;
  for (int start : cells) {
    if ((*mark)[start] != 1) continue;
    queue.assign(1, start);
    (*mark)[start] = 2;
    bool seeded = false;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int c = queue[head], cx = c % grid.nx, cy = c / grid.nx;
      seeded = seeded || is_seed[c];
      const int nbr[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
      for (const auto& n : nbr) {
        if (!grid.Inside(n[0], n[1])) continue;
        const int k = grid.Index(n[0], n[1]);
        if ((*mark)[k] == 1) (*mark)[k] = 2, queue.push_back(k);
      }
    }
    if (seeded && static_cast<double>(queue.size()) >= min_cells) ++parts;
  }
  return parts;
}

// Whether the camera path crosses the line of `w` within its observed intervals: through a door
// of the wall (whose lintel joins the pieces either side); nobody walks through furniture.
bool CrossedThroughObserved(const WallLine2d& w, const std::vector<Eigen::Vector2d>& path_2d) {
  for (size_t k = 1; k < path_2d.size(); ++k) {
    const double d0 = w.Distance(path_2d[k - 1]), d1 = w.Distance(path_2d[k]);
    if ((d0 > 0.0) == (d1 > 0.0)) continue;
    const double s = w.Param(path_2d[k - 1] + d0 / (d0 - d1) * (path_2d[k] - path_2d[k - 1]));
    for (const Interval& i : w.observed) {
      if (s >= i.first && s <= i.second) return true;
    }
  }
  return false;
}

// Free ends of walls (at no corner) that the camera walked through (a door: the wall is a
// partition between two spaces) continued along their line through a closed region, up to
// where the region ends, when the continuation splits the region into two or more parts that
// the camera walked in: a partition whose stretch toward an unobserved wall was not seen (the
// floor seen through its door joins two rooms). The grown spans are written to `spans`.
bool ContinueWalls(const PlanInput& in, const std::vector<bool>& active, const FloorPlan& plan,
                   const std::vector<std::vector<int>>& regions, const std::vector<int>& seeds,
                   const RoomConfig& config, std::vector<std::vector<Interval>>* spans) {
  const Grid& g = plan.grid;
  const double min_cells = config.min_space_area_m2 / (g.cell * g.cell);
  const double radius = std::max(config.wall_half_thickness_m, 0.75 * g.cell);
  std::vector<uint8_t> is_seed(g.Size(), 0), in_region(g.Size(), 0), mark(g.Size(), 0);
  for (int c : seeds) {
    if (c >= 0) is_seed[c] = 1;
  }
  std::vector<bool> crossed(in.walls.size(), false);
  for (size_t i = 0; i < in.walls.size(); ++i) {
    crossed[i] = active[i] && CrossedThroughObserved(in.walls[i], in.path_2d);
  }
  std::vector<std::pair<size_t, double>> grow_lo, grow_hi;
  for (const std::vector<int>& region : regions) {
    for (int c : region) in_region[c] = 1;
    for (size_t i = 0; i < in.walls.size(); ++i) {
      if (!active[i] || (*spans)[i].empty() || !crossed[i]) continue;
      const WallLine2d& w = in.walls[i];
      for (bool high : {false, true}) {
        if (EndAtCorner(in.walls, active, *spans, i, high, config)) continue;
        const double sign = high ? 1.0 : -1.0;
        const double end = high ? (*spans)[i].back().second : (*spans)[i].front().first;
        // Step off the wall's own cells, then through the region.
        double t = radius + 0.5 * g.cell;
        int c = g.IndexOf(w.At(end + sign * t));
        if (c < 0 || !in_region[c]) continue;
        while (c >= 0 && in_region[c]) {
          t += 0.5 * g.cell;
          c = g.IndexOf(w.At(end + sign * t));
        }
        for (int r : region) mark[r] = 1;
        const Eigen::Vector2d a = w.At(end), b = w.At(end + sign * t);
        for (int r : region) {
          if (SegmentDistance(g.Center(r), a, b) <= radius) mark[r] = 0;
        }
        const int parts = VisitedParts(g, region, &mark, is_seed, min_cells);
        for (int r : region) mark[r] = 0;
        if (parts >= 2) (high ? grow_hi : grow_lo).emplace_back(i, t);
      }
    }
    for (int c : region) in_region[c] = 0;
  }
  for (const auto& [i, t] : grow_lo) (*spans)[i].front().first -= t;
  for (const auto& [i, t] : grow_hi) (*spans)[i].back().second += t;
  return !grow_lo.empty() || !grow_hi.empty();
}

// The floor plan and the closed regions of one set of spans.
struct Regions {
  FloorPlan plan;
  std::vector<int> seeds;  // grid cell of every camera position
  std::vector<std::vector<int>> cells;
};

Regions FindRegions(const PlanInput& in, const std::vector<std::vector<Interval>>& spans,
                    const RoomConfig& config) {
  Regions r;
  r.plan = BuildFloorPlan(in.walls, spans, in.floors, in.path_2d, config);
  for (const Eigen::Vector2d& q : in.path_2d) r.seeds.push_back(r.plan.grid.IndexOf(q));
  r.cells = ClosedRegions(r.plan, r.seeds, config);
  return r;
}

// The spaces of the regions: split into corridors and rooms, outlined.
Pass FindSpaces(const PlanInput& in, std::vector<std::vector<Interval>> spans, const Regions& r,
                const RoomConfig& config) {
  Pass pass;
  pass.spans = std::move(spans);
  const FloorPlan& plan = r.plan;
  pass.grid = plan.grid;
  const std::vector<CorridorStrip> strips = FacingPairs(in.walls, pass.spans, in.path_2d, config);
  pass.space_of.assign(plan.grid.Size(), -1);
  for (const std::vector<int>& region : r.cells) {
    for (const SpaceCells& sc : SplitRegion(plan.grid, region, in.walls, strips, config)) {
      PlanSpace space;
      space.outline = OutlinePolygon(plan.grid, sc.cells, in.walls, pass.spans, config);
      // No space is narrower than the narrowest corridor (a sliver between the two faces of a
      // partition that the camera crossed at a door is none).
      if (space.outline.size() < 3 || Area(space.outline) < config.min_space_area_m2 ||
          MinAreaRectangle(space.outline).y() < config.corridor_min_width_m) {
        continue;
      }
      space.corridor = sc.corridor || IsElongated(space.outline, config);
      for (int c : PolygonCells(plan.grid, space.outline)) {
        pass.space_of[c] = static_cast<int>(pass.spaces.size());
      }
      pass.spaces.push_back(std::move(space));
    }
  }
  return pass;
}

// Walls of every space: the length of each wall whose probe in front of it lands in the space.
std::vector<std::vector<int>> SpaceWalls(const PlanInput& in, const Pass& pass,
                                         const RoomConfig& config) {
  std::vector<std::vector<int>> out(pass.spaces.size());
  const double step = pass.grid.cell;
  const double probe = std::max(config.wall_probe_m, config.wall_half_thickness_m + step);
  for (size_t i = 0; i < in.walls.size(); ++i) {
    std::vector<double> length(pass.spaces.size(), 0.0);
    for (const Interval& s : pass.spans[i]) {
      for (double t = s.first + 0.5 * step; t < s.second; t += step) {
        const int c = pass.grid.IndexOf(in.walls[i].At(t) + probe * in.walls[i].normal);
        if (c >= 0 && pass.space_of[c] >= 0) length[pass.space_of[c]] += step;
      }
    }
    for (size_t k = 0; k < length.size(); ++k) {
      if (length[k] >= config.min_wall_share_m) out[k].push_back(in.walls[i].component_id);
    }
  }
  return out;
}

// Area centroid of a polygon (its mean vertex when degenerate).
Eigen::Vector2d Centroid(const Polygon2d& poly) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero(), mean = Eigen::Vector2d::Zero();
  double a2 = 0.0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double cross = poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
    a2 += cross;
    c += cross * (poly[j] + poly[i]);
    mean += poly[i];
  }
  return std::abs(a2) > 1e-12 ? Eigen::Vector2d(c / (3.0 * a2))
                              : Eigen::Vector2d(mean / poly.size());
}

// The floor under plan point `q` (one containing it, else the nearest outline) and its height
// there; without floors, the lowest camera minus the default camera height.
int FloorUnder(const PlanInput& in, const Eigen::Vector2d& q, const RoomConfig& config,
               double* height) {
  int best = -1;
  double best_dist = std::numeric_limits<double>::infinity();
  for (size_t f = 0; f < in.floors.size(); ++f) {
    for (const Polygon2d& poly : in.floors[f].outlines) {
      const double d = PointInPolygon(poly, q) ? 0.0 : BoundaryDistance(poly, q);
      if (d < best_dist) best_dist = d, best = static_cast<int>(f);
    }
  }
  if (best < 0 && in.floors.size() == 1) best = 0;
  *height = in.lowest_camera_m - config.default_camera_height_m;
  if (best < 0) return -1;
  const Plane& p = in.floors[best].plane_world;
  const double n_up = p.normal.dot(in.frame.up);
  const Eigen::Vector3d foot = in.frame.To3d(q, 0.0);
  if (std::abs(n_up) > 1e-3) *height = -(p.d + p.normal.dot(foot)) / n_up;
  return in.floors[best].component_id;
}

// A point of the outline's interior near its centroid (the centroid of an L may lie outside).
Eigen::Vector2d InteriorPoint(const Polygon2d& poly, const Grid& grid) {
  const Eigen::Vector2d c = Centroid(poly);
  if (PointInPolygon(poly, c)) return c;
  Eigen::Vector2d best = poly.front();
  for (int i : PolygonCells(grid, poly)) {
    if ((grid.Center(i) - c).squaredNorm() < (best - c).squaredNorm()) best = grid.Center(i);
  }
  return best;
}

mapping::Room MakeRoom(const PlanInput& in, const Pass& pass, size_t k, std::vector<int> walls,
                       const RoomConfig& config, double* floor_height) {
  const PlanSpace& s = pass.spaces[k];
  mapping::Room room;
  room.id = static_cast<int>(k);
  room.type = s.corridor ? mapping::SpaceType::kCorridor : mapping::SpaceType::kRoom;
  room.wall_ids = std::move(walls);
  room.floor_id = FloorUnder(in, InteriorPoint(s.outline, pass.grid), config, floor_height);
  room.center_world = in.frame.To3d(Centroid(s.outline), *floor_height);
  for (const Eigen::Vector2d& q : s.outline) {
    room.polygon_world.push_back(in.frame.To3d(q, *floor_height));
  }
  return room;
}

// Drops the spaces that no wall faces (all their walls face away: the inside of a block whose
// outer faces bound the spaces around it) and renumbers the rest; returns their walls.
std::vector<std::vector<int>> DropUnwalled(const PlanInput& in, const RoomConfig& config,
                                           Pass* pass) {
  std::vector<std::vector<int>> walls = SpaceWalls(in, *pass, config);
  std::vector<int> renumber(pass->spaces.size(), -1);
  std::vector<PlanSpace> kept;
  std::vector<std::vector<int>> kept_walls;
  for (size_t k = 0; k < pass->spaces.size(); ++k) {
    if (walls[k].empty()) continue;
    renumber[k] = static_cast<int>(kept.size());
    kept.push_back(std::move(pass->spaces[k]));
    kept_walls.push_back(std::move(walls[k]));
  }
  for (int& s : pass->space_of) {
    if (s >= 0) s = renumber[s];
  }
  pass->spaces = std::move(kept);
  return kept_walls;
}

mapping::Layout ToLayout(const PlanInput& in, Pass pass, const std::vector<bool>& active,
                         const RoomConfig& config) {
  mapping::Layout layout;
  std::vector<std::vector<int>> walls = DropUnwalled(in, config, &pass);
  std::vector<double> heights(pass.spaces.size(), 0.0);
  for (size_t k = 0; k < pass.spaces.size(); ++k) {
    layout.rooms.push_back(MakeRoom(in, pass, k, std::move(walls[k]), config, &heights[k]));
  }
  const std::vector<PlanDoor> doors =
      FindDoors(in.walls, active, pass.spans, pass.grid, pass.space_of, in.path_2d, config);
  for (const PlanDoor& d : doors) {
    mapping::Door door;
    door.id = static_cast<int>(layout.doors.size());
    door.wall_id = in.walls[d.wall].component_id;
    door.space_ids = d.spaces;
    door.width_m = d.width_m;
    door.center_world = in.frame.To3d(d.center, heights[d.spaces.front()]);
    layout.doors.push_back(std::move(door));
  }
  for (size_t i = 0; i < in.walls.size(); ++i) {
    if (!active[i]) layout.rejected_wall_ids.push_back(in.walls[i].component_id);
  }
  std::sort(layout.rejected_wall_ids.begin(), layout.rejected_wall_ids.end());
  return layout;
}

// Removes the raised floors (RaisedFloors) from `in`; returns their component ids, ascending.
std::vector<int> DropRaisedFloors(const RoomConfig& config, PlanInput* in) {
  const std::vector<int> raised = RaisedFloors(in->floors, in->frame, config);
  std::vector<int> ids;
  std::vector<FloorPatch2d> kept;
  for (size_t k = 0; k < in->floors.size(); ++k) {
    if (std::find(raised.begin(), raised.end(), static_cast<int>(k)) != raised.end()) {
      ids.push_back(in->floors[k].component_id);
    } else {
      kept.push_back(std::move(in->floors[k]));
    }
  }
  in->floors = std::move(kept);
  std::sort(ids.begin(), ids.end());
  return ids;
}

void Deactivate(const std::vector<int>& walls, std::vector<bool>* active) {
  for (int w : walls) (*active)[w] = false;
}

std::vector<Polygon2d> Outlines(const Pass& pass) {
  std::vector<Polygon2d> out;
  for (const PlanSpace& s : pass.spaces) out.push_back(s.outline);
  return out;
}

}  // namespace

mapping::Layout DetectLayout(const std::vector<mapping::MapComponent>& components,
                             const std::vector<Eigen::Vector3d>& camera_path_world,
                             const Eigen::Vector3d& up_world, const RoomConfig& config) {
  config.Validate();
  PlanInput in = ProjectInput(components, camera_path_world, up_world);
  const std::vector<int> raised_floors = DropRaisedFloors(config, &in);
  if (in.walls.empty()) {
    mapping::Layout layout;
    layout.rejected_floor_ids = raised_floors;
    return layout;
  }
  std::vector<bool> active(in.walls.size(), true);
  Deactivate(OccludingFronts(in.walls, in.path_2d, config), &active);
  Deactivate(CrossingWalls(in.walls, config), &active);
  std::vector<std::vector<Interval>> spans = ClosedSpans(in.walls, active, config);
  Regions regions = FindRegions(in, spans, config);
  Pass pass = FindSpaces(in, spans, regions, config);
  // Walls inside the spaces are found before any wall is continued (a continued cupboard side
  // would split its room and stand on the outlines).
  const std::vector<int> inside = InteriorWalls(in.walls, active, Outlines(pass), config);
  bool changed = !inside.empty();
  if (changed) {
    Deactivate(inside, &active);
    spans = ClosedSpans(in.walls, active, config);
    regions = FindRegions(in, spans, config);
  }
  if (config.continue_crossed_walls &&
      ContinueWalls(in, active, regions.plan, regions.cells, regions.seeds, config, &spans)) {
    changed = true;
    regions = FindRegions(in, spans, config);
  }
  if (changed) pass = FindSpaces(in, spans, regions, config);
  mapping::Layout layout = ToLayout(in, pass, active, config);
  layout.rejected_floor_ids = raised_floors;
  return layout;
}

}  // namespace strux::rooms
