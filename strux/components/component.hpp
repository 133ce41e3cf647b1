#pragma once
/// \file component.hpp
/// Value types of stages 3-4: candidate planes with labels, building components, and rejected
/// planes with the reason they were dropped.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "strux/geometry/config.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/semantics/class_map.hpp"

namespace strux::components {

using semantics::SemanticClass;

/// Why a geometric plane did not become a building component.
enum class RejectReason {
  kNoSemanticMatch,       ///< Fusion: no semantic plane agrees with it (not validated).
  kNotBuildingClass,      ///< Dangling removal: its label is not wall or floor.
  kOblique,               ///< Geometry-only labelling: neither horizontal nor vertical.
  kUpUnknown,             ///< Geometry-only labelling: no up known yet and the view is ambiguous
                          ///< (a tilted camera; gravity.label_when_up_unknown off, the default).
  kFloorNotHorizontal,    ///< A floor whose normal is tilted from up beyond tolerance.
  kFloorNotBelowCamera,   ///< A floor that faces down or is not below the camera.
  kAboveFloor,            ///< Horizontal, but more than a step above the floor (table, bed).
  kBelowFloor,            ///< Horizontal, but well below the floor (a reflection, distortion).
  kWallNotVertical,       ///< A wall whose normal is not horizontal within tolerance.
  kWallNotPerpendicular,  ///< A wall not perpendicular to this frame's floor.
  kTooSmall,              ///< Plane extent below the validation minimum area.
  kEdgeOn,                ///< Seen edge-on: the viewing ray to its centroid is nearly in the
                          ///< plane (the flying pixels of a depth edge, which form a fan of rays
                          ///< through the camera, or a surface too oblique to measure).
  kWallFreeTop,           ///< A "wall" whose top edge occludes something behind it (a cabinet
                          ///< front, a partition): walls reach the ceiling (completion.hpp).
  kWallFreeTopSeen,       ///< A "wall" whose top is out of view, on a surface seen with a free
                          ///< top in earlier frames (free_top_memory.hpp).
  kWallFurnitureTop,      ///< A "wall" whose top edge is in view at furniture height under a
                          ///< counter or desk top (completion.hpp, FurnitureTopTest).
};

/// A geometric plane with a label, before structural validation.
struct Candidate {
  int plane_index = -1;                        ///< Index into the frame's geometric planes.
  SemanticClass label = SemanticClass::kNone;  ///< Label from fusion or from geometry.
  int semantic_index = -1;  ///< Matched semantic plane, -1 when labelled from geometry.
  double score = 0.0;       ///< Match score in [0, 1] (geometry-only: 1 - angle / tolerance).
};

/// A building component found in one frame.
struct Component {
  SemanticClass label = SemanticClass::kNone;  ///< kWall or kFloor.
  int plane_index = -1;            ///< Index into the frame's geometric planes (the largest
                                   ///< when several coplanar pieces were merged).
  std::vector<int> plane_indices;  ///< All geometric planes making up this component.
  int semantic_index = -1;         ///< Matched semantic plane, or -1.
  Plane plane_cam;                 ///< Canonical camera-frame plane (d > 0).
  Eigen::Vector3d centroid_cam = Eigen::Vector3d::Zero();  ///< Inlier centroid, metres.
  std::optional<Plane> plane_world;       ///< The plane in the world frame, when the pose is known.
  int inliers = 0;                        ///< Inlier pixels of the geometric plane.
  std::vector<int32_t> completed_pixels;  ///< Pixels added by completion (completion.hpp):
                                          ///< row-major indices on the detector's stride grid,
                                          ///< not among any plane's inliers. Pixels of the
                                          ///< component = inliers of plane_indices + these.
  double score = 0.0;                     ///< Fusion score in [0, 1].
};

/// A plane that was dropped, with its reason.
struct RejectedPlane {
  int plane_index = -1;                        ///< Index into the frame's geometric planes.
  Plane plane_cam;                             ///< Canonical camera-frame plane.
  SemanticClass label = SemanticClass::kNone;  ///< Label it had when rejected.
  RejectReason reason = RejectReason::kNoSemanticMatch;  ///< Why.
};

}  // namespace strux::components

namespace strux {
template <>
struct EnumNames<components::RejectReason> {
  using R = components::RejectReason;
  static constexpr std::array<std::pair<R, const char*>, 15> kTable{
      {{R::kNoSemanticMatch, "no_semantic_match"},
       {R::kNotBuildingClass, "not_building_class"},
       {R::kOblique, "oblique"},
       {R::kUpUnknown, "up_unknown"},
       {R::kFloorNotHorizontal, "floor_not_horizontal"},
       {R::kFloorNotBelowCamera, "floor_not_below_camera"},
       {R::kAboveFloor, "above_floor"},
       {R::kBelowFloor, "below_floor"},
       {R::kWallNotVertical, "wall_not_vertical"},
       {R::kWallNotPerpendicular, "wall_not_perpendicular"},
       {R::kTooSmall, "too_small"},
       {R::kEdgeOn, "edge_on"},
       {R::kWallFreeTop, "wall_free_top"},
       {R::kWallFreeTopSeen, "wall_free_top_seen"},
       {R::kWallFurnitureTop, "wall_furniture_top"}}};
};
}  // namespace strux
