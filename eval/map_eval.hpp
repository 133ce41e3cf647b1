#pragma once
/// \file map_eval.hpp
/// Map-level metrics of `strux map` against strux synth ground truth (the paper's Table III,
/// counted per sequence instead of per frame), for components and for rooms and corridors.
///
/// Components: the ground-truth unit is one building plane facing one way (all wall components
/// of scene.json on one plane are one unit, as a map component is one physical plane). A unit
/// must be found when it was clearly visible (at least min_pixels pixels) in at least min_frames
/// frames; other units, and the facets of curved walls, are "don't care". A map component matches a
/// unit when the labels are equal, the normals are within angle_tol_deg and the centroid of the
/// component's outline lies within offset_tol_m of the unit's plane. Each unit is matched at most
/// once (the closest component first); a second component on a matched unit is a false positive,
/// one that matches only don't-care units is ignored.
///
/// Rooms and corridors: one-to-one by type and floor-polygon IoU >= min_room_iou, against the
/// ground-truth spaces the camera walked in (a camera position inside the floor polygon).

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/plane.hpp"
#include "strux/geometry/polygon.hpp"

namespace strux::eval {

/// Matching tolerances of the map evaluation.
struct MapEvalConfig {
  double angle_tol_deg = 10.0;  ///< Max normal angle, degrees.
  double offset_tol_m = 0.10;   ///< Max distance of the component's centroid to the plane, m.
  int min_pixels = 2000;        ///< A unit is clearly visible in a frame with this many pixels.
  int min_frames = 3;           ///< ... in at least this many frames, to be required.
  double min_room_iou = 0.5;    ///< Min floor-polygon IoU of a matched room.
  int max_frames = 400;         ///< Ground-truth frames read for visibility (evenly spaced).

  /// Throws std::invalid_argument naming the bad option.
  void Validate() const {
    if (!(angle_tol_deg > 0.0 && angle_tol_deg < 90.0))
      throw std::invalid_argument("--angle-tol-deg: must be in (0, 90)");
    if (!(offset_tol_m > 0.0 && offset_tol_m < 10.0))
      throw std::invalid_argument("--offset-tol-m: must be in (0, 10)");
    if (min_pixels < 1) throw std::invalid_argument("--min-pixels: must be >= 1");
    if (min_frames < 1) throw std::invalid_argument("--min-frames: must be >= 1");
    if (!(min_room_iou > 0.0 && min_room_iou <= 1.0))
      throw std::invalid_argument("--min-room-iou: must be in (0, 1]");
    if (max_frames < 1) throw std::invalid_argument("--max-frames: must be >= 1");
  }
};

/// A ground-truth building plane (one unit of the component metrics).
struct GtPlaneUnit {
  int plane_id = -1;       ///< scene.json plane id.
  std::string label;       ///< "wall" | "floor".
  Plane plane_world;       ///< The plane, world frame.
  int visible_frames = 0;  ///< Frames with at least min_pixels pixels of it.
  bool required = false;   ///< Visible in at least min_frames frames.
};

/// A ground-truth room or corridor.
struct GtSpace {
  int id = -1;           ///< scene.json room id.
  std::string type;      ///< "room" | "corridor".
  Polygon2d polygon_xy;  ///< Floor outline, world x, y (z up), metres.
  bool visited = false;  ///< The camera walked in it.
};

/// A map component as written to scene_graph.json.
struct MapComponentView {
  int id = -1;                                               ///< Component id.
  std::string label;                                         ///< "wall" | "floor".
  Plane plane_world;                                         ///< Plane, world frame.
  Eigen::Vector3d centroid_world = Eigen::Vector3d::Zero();  ///< Centroid of its outline.
};

/// A map room or corridor.
struct MapSpaceView {
  int id = -1;           ///< Room id.
  std::string type;      ///< "room" | "corridor".
  Polygon2d polygon_xy;  ///< Floor outline projected on world x, y, metres.
};

/// True positives, false positives and misses of one kind.
struct MatchCounts {
  int tp = 0;       ///< Ground truth found (= predictions credited).
  int fp = 0;       ///< Predictions credited with nothing (duplicates included).
  int fn = 0;       ///< Ground truth missed.
  int ignored = 0;  ///< Predictions matching only don't-care ground truth.
  double Precision() const { return tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 1.0; }
  double Recall() const { return tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 1.0; }
  double F1() const {
    const double p = Precision(), r = Recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  MatchCounts& operator+=(const MatchCounts& o) {
    tp += o.tp, fp += o.fp, fn += o.fn, ignored += o.ignored;
    return *this;
  }
};

/// Map metrics of one sequence.
struct MapSequenceResult {
  std::string sequence;    ///< Preset (or folder) name.
  int required_units = 0;  ///< Ground-truth planes that had to be found.
  int map_components = 0;  ///< Components in the map.
  MatchCounts components;  ///< Wall and floor planes.
  MatchCounts rooms;       ///< Spaces of type room.
  MatchCounts corridors;   ///< Spaces of type corridor.
};

/// Matches map components to ground-truth planes (rules in the file comment).
MatchCounts MatchComponents(const std::vector<GtPlaneUnit>& gt,
                            const std::vector<MapComponentView>& pred, const MapEvalConfig& config);
/// Matches map spaces of `type` to the visited ground-truth spaces of `type`, one to one by IoU.
MatchCounts MatchSpaces(const std::vector<GtSpace>& gt, const std::vector<MapSpaceView>& pred,
                        const std::string& type, const MapEvalConfig& config);
/// Intersection over union of two simple polygons (rasterised on a grid of `cell_m`), in [0, 1].
double PolygonIoU(const Polygon2d& a, const Polygon2d& b, double cell_m = 0.02);

/// Evaluates `pred_dir` (scene_graph.json of strux map) against the synth sequence `gt_dir`
/// (scene.json, groundtruth.txt, instance/). Throws io::InputError naming the file for missing
/// or malformed input.
MapSequenceResult EvaluateMapSequence(const std::string& gt_dir, const std::string& pred_dir,
                                      const MapEvalConfig& config);

/// Table: Sequence | #Planes | #Map | components P R F1 | rooms P R | corridors P R, and a
/// Total row from the summed counts.
std::string FormatMapTable(const std::vector<MapSequenceResult>& results);
/// JSON: {"sequences": [...], "total": {...}}.
std::string FormatMapJson(const std::vector<MapSequenceResult>& results);

}  // namespace strux::eval
