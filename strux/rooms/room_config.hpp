#pragma once
/// \file room_config.hpp
/// Configuration of the room, corridor and door finder (DetectLayout).

#include <stdexcept>
#include <string>

namespace strux::rooms {

/// Configuration of DetectLayout. Lengths in metres, angles in degrees.
struct RoomConfig {
  // Floor plan.
  double cell_m = 0.05;                  ///< Side of a floor-plan grid cell.
  double wall_half_thickness_m = 0.075;  ///< Cells within this of a wall line are obstacles.
  double max_door_gap_m = 2.0;           ///< Gaps up to this between segments of one wall are
                                         ///< closed (doors, unobserved stretches).
  double corner_reach_m = 0.8;           ///< Wall ends this close to another wall's line are
                                         ///< extended to the intersection (unobserved corners).
  double min_corner_angle_deg = 30.0;    ///< Lines meeting at less than this form no corner.
  double grid_margin_m = 1.0;            ///< Free margin around the walls and the camera path.
  int max_grid_cells = 4000000;          ///< The cell is coarsened beyond this many cells.
  bool continue_crossed_walls = false;   ///< Continue the free ends of walls the camera walked
                                         ///< through across a region they split into visited
                                         ///< parts (off: phantom planes are walked through too).
  // Spaces.
  double min_space_area_m2 = 1.5;           ///< Smaller closed regions are no space.
  double min_wall_boundary_fraction = 0.6;  ///< A region closed only by the observed floor's
                                            ///< edge needs this share of walls on its outline.
  double wall_boundary_reach_m = 0.6;       ///< Outline cells this close to a wall count as
                                            ///< walled (unobserved floor along a wall).
  double floor_closing_m = 0.25;            ///< Holes in the observed floor up to ~2x this are
                                            ///< closed (morphological closing radius).
  double outline_closing_m = 0.2;           ///< Notches of a space narrower than ~2x this
                                            ///< (spurs, door recesses) leave its outline.
  double simplify_tolerance_m = 0.1;        ///< Douglas-Peucker tolerance of the outline.
  double snap_distance_m = 0.2;             ///< Outline edges this close to a wall line snap.
  double snap_angle_deg = 10.0;             ///< ... when within this angle of it.
  double default_camera_height_m = 1.4;     ///< Floor = lowest camera minus this if no floor.
  // Corridors.
  double corridor_min_aspect = 2.5;         ///< Length / width of an elongated space.
  double corridor_max_width_m = 3.0;        ///< Widest corridor.
  double corridor_min_width_m = 0.8;        ///< Narrowest facing pair of corridor walls.
  double corridor_min_overlap_ratio = 2.5;  ///< Facing-pair overlap / gap of a corridor.
  double parallel_angle_deg = 10.0;         ///< Walls within this angle are parallel.
  double strip_min_free_fraction = 0.7;     ///< Share of a corridor strip inside the region.
  double strip_max_extension_ratio = 1.2;   ///< A strip grows past its walls by <= this x gap.
  // Walls of a space and validation.
  double wall_probe_m = 0.15;          ///< Probe distance in front of a wall, metres.
  double min_wall_share_m = 0.3;       ///< A wall bounds a space along at least this.
  double interior_margin_m = 0.3;      ///< A wall this far inside a space is rejected.
  double occluder_min_gap_m = 0.15;    ///< Range of a surface in front of a wall that
  double occluder_max_gap_m = 1.2;     ///< faces the same way (cabinet front, shelf).
  double occluder_min_overlap = 0.3;   ///< Share of the front's length overlapping it.
  double occluder_top_margin_m = 0.1;  ///< The front's top lies this below the wall's.
  // A wall that passes through a much longer wall where that one is observed (CrossingWalls).
  double crossing_min_depth_m = 0.08;  ///< It reaches at least this to both sides of it, m,
  double crossing_min_ratio = 0.2;     ///< ... its shorter reach this share of the longer;
  double crossing_end_margin_m = 0.4;  ///< the crossing lies this far inside the other's spans;
  double crossing_length_ratio = 2.0;  ///< the other wall is this many times as long.
  double raised_floor_min_m = 0.05;    ///< A floor this far above the main floor (and ...
  double raised_floor_max_m = 1.8;     ///< ... at most this, a storey is higher) is a platform.
  // Doors.
  double door_min_width_m = 0.6;  ///< Narrowest door gap.
  double door_max_width_m = 2.0;  ///< Widest door gap.
  double door_probe_m = 0.3;      ///< Probe either side of a gap centre.
  double door_dedupe_m = 0.3;     ///< Doors closer than this are one.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("RoomConfig.") + what);
    };
    auto positive = [&](double v, const char* what) {
      if (!(v > 0.0)) fail(what);
    };
    positive(cell_m, "cell_m: must be > 0");
    positive(wall_half_thickness_m, "wall_half_thickness_m: must be > 0");
    if (!(max_door_gap_m >= 0.0)) fail("max_door_gap_m: must be >= 0");
    if (!(corner_reach_m >= 0.0)) fail("corner_reach_m: must be >= 0");
    if (!(min_corner_angle_deg > 0.0 && min_corner_angle_deg <= 90.0))
      fail("min_corner_angle_deg: must be in (0, 90]");
    if (!(grid_margin_m >= 2.0 * cell_m)) fail("grid_margin_m: must be >= 2 cell_m");
    if (!(max_grid_cells >= 100)) fail("max_grid_cells: must be >= 100");
    if (!(min_space_area_m2 >= 0.0)) fail("min_space_area_m2: must be >= 0");
    if (!(min_wall_boundary_fraction >= 0.0 && min_wall_boundary_fraction <= 1.0))
      fail("min_wall_boundary_fraction: must be in [0, 1]");
    if (!(wall_boundary_reach_m >= 0.0)) fail("wall_boundary_reach_m: must be >= 0");
    if (!(floor_closing_m >= 0.0)) fail("floor_closing_m: must be >= 0");
    if (!(outline_closing_m >= 0.0)) fail("outline_closing_m: must be >= 0");
    positive(simplify_tolerance_m, "simplify_tolerance_m: must be > 0");
    if (!(snap_distance_m >= 0.0)) fail("snap_distance_m: must be >= 0");
    if (!(snap_angle_deg >= 0.0 && snap_angle_deg < 45.0)) fail("snap_angle_deg: [0, 45)");
    if (!(default_camera_height_m >= 0.0)) fail("default_camera_height_m: must be >= 0");
    if (!(corridor_min_aspect >= 1.0)) fail("corridor_min_aspect: must be >= 1");
    if (!(corridor_min_width_m > 0.0)) fail("corridor_min_width_m: must be > 0");
    if (!(corridor_max_width_m >= corridor_min_width_m))
      fail("corridor_max_width_m: must be >= corridor_min_width_m");
    if (!(corridor_min_overlap_ratio > 0.0)) fail("corridor_min_overlap_ratio: must be > 0");
    if (!(parallel_angle_deg >= 0.0 && parallel_angle_deg < 45.0))
      fail("parallel_angle_deg: must be in [0, 45)");
    if (!(strip_min_free_fraction >= 0.0 && strip_min_free_fraction <= 1.0))
      fail("strip_min_free_fraction: must be in [0, 1]");
    if (!(strip_max_extension_ratio >= 0.0)) fail("strip_max_extension_ratio: must be >= 0");
    positive(wall_probe_m, "wall_probe_m: must be > 0");
    if (!(min_wall_share_m >= 0.0)) fail("min_wall_share_m: must be >= 0");
    if (!(interior_margin_m >= 0.0)) fail("interior_margin_m: must be >= 0");
    if (!(occluder_min_gap_m >= 0.0)) fail("occluder_min_gap_m: must be >= 0");
    if (!(occluder_max_gap_m >= occluder_min_gap_m))
      fail("occluder_max_gap_m: must be >= occluder_min_gap_m");
    if (!(occluder_min_overlap >= 0.0 && occluder_min_overlap <= 1.0))
      fail("occluder_min_overlap: must be in [0, 1]");
    if (!(occluder_top_margin_m >= 0.0)) fail("occluder_top_margin_m: must be >= 0");
    positive(crossing_min_depth_m, "crossing_min_depth_m: must be > 0");
    if (!(crossing_min_ratio >= 0.0)) fail("crossing_min_ratio: must be >= 0");
    if (!(crossing_end_margin_m >= 0.0)) fail("crossing_end_margin_m: must be >= 0");
    if (!(crossing_length_ratio >= 1.0)) fail("crossing_length_ratio: must be >= 1");
    positive(raised_floor_min_m, "raised_floor_min_m: must be > 0");
    if (!(raised_floor_max_m >= raised_floor_min_m))
      fail("raised_floor_max_m: must be >= raised_floor_min_m");
    positive(door_min_width_m, "door_min_width_m: must be > 0");
    if (!(door_max_width_m >= door_min_width_m))
      fail("door_max_width_m: must be >= door_min_width_m");
    positive(door_probe_m, "door_probe_m: must be > 0");
    if (!(door_dedupe_m >= 0.0)) fail("door_dedupe_m: must be >= 0");
  }

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("cell_m", self.cell_m);
    v("wall_half_thickness_m", self.wall_half_thickness_m);
    v("max_door_gap_m", self.max_door_gap_m);
    v("corner_reach_m", self.corner_reach_m);
    v("min_corner_angle_deg", self.min_corner_angle_deg);
    v("grid_margin_m", self.grid_margin_m);
    v("max_grid_cells", self.max_grid_cells);
    v("continue_crossed_walls", self.continue_crossed_walls);
    v("min_space_area_m2", self.min_space_area_m2);
    v("min_wall_boundary_fraction", self.min_wall_boundary_fraction);
    v("wall_boundary_reach_m", self.wall_boundary_reach_m);
    v("floor_closing_m", self.floor_closing_m);
    v("outline_closing_m", self.outline_closing_m);
    v("simplify_tolerance_m", self.simplify_tolerance_m);
    v("snap_distance_m", self.snap_distance_m);
    v("snap_angle_deg", self.snap_angle_deg);
    v("default_camera_height_m", self.default_camera_height_m);
    v("corridor_min_aspect", self.corridor_min_aspect);
    v("corridor_max_width_m", self.corridor_max_width_m);
    v("corridor_min_width_m", self.corridor_min_width_m);
    v("corridor_min_overlap_ratio", self.corridor_min_overlap_ratio);
    v("parallel_angle_deg", self.parallel_angle_deg);
    v("strip_min_free_fraction", self.strip_min_free_fraction);
    v("strip_max_extension_ratio", self.strip_max_extension_ratio);
    v("wall_probe_m", self.wall_probe_m);
    v("min_wall_share_m", self.min_wall_share_m);
    v("interior_margin_m", self.interior_margin_m);
    v("occluder_min_gap_m", self.occluder_min_gap_m);
    v("occluder_max_gap_m", self.occluder_max_gap_m);
    v("occluder_min_overlap", self.occluder_min_overlap);
    v("occluder_top_margin_m", self.occluder_top_margin_m);
    v("crossing_min_depth_m", self.crossing_min_depth_m);
    v("crossing_min_ratio", self.crossing_min_ratio);
    v("crossing_end_margin_m", self.crossing_end_margin_m);
    v("crossing_length_ratio", self.crossing_length_ratio);
    v("raised_floor_min_m", self.raised_floor_min_m);
    v("raised_floor_max_m", self.raised_floor_max_m);
    v("door_min_width_m", self.door_min_width_m);
    v("door_max_width_m", self.door_max_width_m);
    v("door_probe_m", self.door_probe_m);
    v("door_dedupe_m", self.door_dedupe_m);
  }
};

}  // namespace strux::rooms
