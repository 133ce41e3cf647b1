#pragma once
/// \file map_types.hpp
/// Value types of the building map (the paper's second contribution): per-frame observations in
/// the world frame (the map's input), persistent map components with their segments, rooms,
/// corridors and doors, and the keyframes of the 3D scene graph.
///
/// Frames: everything here is in the world frame of the poses, metres. Planes are canonical as in
/// plane.hpp (n . p + d = 0, normal toward the free space the camera saw the surface from).
/// `up_world` is the unit up direction (minus gravity) of the world frame.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "strux/geometry/plane.hpp"
#include "strux/geometry/polygon.hpp"
#include "strux/semantics/class_map.hpp"

namespace strux::mapping {

using semantics::SemanticClass;

/// One planar piece seen in one frame, moved into the world frame: one geometric plane of a
/// building component (a per-frame component made of several pieces gives several observations
/// with the same `frame_component`), or a plane the frame rejected (only votes on labels).
struct Observation {
  SemanticClass label = SemanticClass::kNone;  ///< kWall / kFloor; for rejected planes the
                                               ///< label they had (kNone: unlabelled).
  bool accepted = true;    ///< True: a validated building component piece. False: a rejected
                           ///< plane, which never creates a map component but counts as a
                           ///< "seen, not labelled <label>" vote on the one it matches.
  Plane plane_world;       ///< The piece's plane, world frame, normal toward free space.
  PlaneStats stats_world;  ///< Running sums of the piece's inliers in the world frame (count =
                           ///< inlier samples). Planes are refined from these, never from points.
  double sigma_m = 0.01;   ///< Depth noise (1 sigma) at the piece's centroid depth, metres.
  std::vector<Eigen::Vector3d> footprint_world;  ///< Outline of the inliers (convex hull of the
                                                 ///< samples projected on the plane), in order.
  int frame_component = -1;  ///< Index into the frame's components, -1 for rejected planes.
  double score = 0.0;        ///< Fusion score in [0, 1].
};

/// A coarse depth image of a frame, for the map's "should have been visible" test.
struct VisibilityGrid {
  int width = 0;               ///< Columns.
  int height = 0;              ///< Rows.
  double fx = 0, fy = 0;       ///< Intrinsics of the coarse grid, pixels.
  double cx = 0, cy = 0;       ///< Principal point of the coarse grid, pixels.
  std::vector<float> depth_m;  ///< Row-major depth in metres, 0 = no depth.
  double max_depth_m = 4.0;    ///< Beyond this depth a surface does not count as visible.
};

/// Everything the map receives from one posed frame.
struct FrameObservations {
  size_t frame_index = 0;                                            ///< Frame index.
  double timestamp = 0.0;                                            ///< Seconds.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< Camera-to-world.
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();  ///< Unit up used by the frame, world.
  std::vector<Observation> observations;                ///< Pieces and rejected planes.
  VisibilityGrid visibility;  ///< Coarse depth (empty: no missed-observation counting).
};

/// A 2D frame on a map component's plane: world point = origin + s * axis_u + t * axis_v.
/// For walls axis_v is up and axis_u horizontal; for floors both are horizontal.
struct PlaneBasis {
  Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();  ///< A point on the plane.
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();       ///< Unit, in the plane.
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();       ///< Unit, in the plane, _|_ axis_u.
};

/// One piece of a map component: the union of overlapping observed footprints, as a polygon in
/// the component's plane basis (pieces either side of a door are two segments).
struct Segment {
  Polygon2d polygon_plane;  ///< Outline in (s, t) of the component's PlaneBasis, metres.
  int observations = 0;     ///< Observations merged into it.
};

/// One physical plane of the building (all wall pieces on one infinite plane, facing one way).
struct MapComponent {
  int id = 0;                                  ///< Stable id (never reused).
  SemanticClass label = SemanticClass::kNone;  ///< kWall or kFloor.
  Plane plane_world;                           ///< Refined plane, world frame.
  PlaneStats stats_world;                      ///< Accumulated inlier sums, world frame.
  PlaneBasis basis;                            ///< 2D frame of `segments`.
  std::vector<Segment> segments;               ///< Pieces in the plane.
  int observations = 0;                        ///< Frames in which it was observed as `label`.
  int missed = 0;              ///< Frames in which it should have been visible but was not.
  int other_label_votes = 0;   ///< Frames that saw its plane with another label or rejected.
  int seen_through = 0;        ///< Frames (not observing it) whose depth lay behind most of its
                               ///< visible samples: views that saw through it.
  size_t first_frame = 0;      ///< First frame observed.
  size_t last_frame = 0;       ///< Last frame observed.
  std::vector<int> keyframes;  ///< Keyframes (indices into the map's keyframes) observing it.
  bool valid = true;           ///< False when the evidence or the room checks dropped it.
};

/// A keyframe of the scene graph.
struct Keyframe {
  size_t frame = 0;                                                  ///< Frame index.
  double timestamp = 0.0;                                            ///< Seconds.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< Camera-to-world.
};

/// Kind of an enclosed space.
enum class SpaceType { kRoom, kCorridor };

/// A room or corridor found from the layout of the walls.
struct Room {
  int id = 0;                                              ///< Id.
  SpaceType type = SpaceType::kRoom;                       ///< Room or corridor.
  std::vector<int> wall_ids;                               ///< Map components bounding it.
  int floor_id = -1;                                       ///< Floor component under it, or -1.
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();  ///< Centroid of the floor outline.
  std::vector<Eigen::Vector3d> polygon_world;              ///< Floor outline, points on the floor.
};

/// A door: a gap in a wall that joins two spaces or that the camera passed through.
struct Door {
  int id = 0;                                              ///< Id.
  int wall_id = -1;                                        ///< Wall component with the gap.
  std::vector<int> space_ids;                              ///< Rooms / corridors it joins.
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();  ///< Centre of the gap at floor level.
  double width_m = 0.0;                                    ///< Gap width, metres.
};

/// Spaces of a map: rooms and corridors, doors, and the walls the room checks rejected.
struct Layout {
  std::vector<Room> rooms;              ///< Rooms and corridors.
  std::vector<Door> doors;              ///< Doors.
  std::vector<int> rejected_wall_ids;   ///< Walls inside a room or in front of a wall
                                        ///< (furniture, partitions): not walls of the map.
  std::vector<int> rejected_floor_ids;  ///< Floors above the main floor, lower than a storey
                                        ///< (shelf bases, platforms): not floors of the map.
};

}  // namespace strux::mapping

namespace strux {
template <>
struct EnumNames<mapping::SpaceType> {
  static constexpr std::array<std::pair<mapping::SpaceType, const char*>, 2> kTable{
      {{mapping::SpaceType::kRoom, "room"}, {mapping::SpaceType::kCorridor, "corridor"}}};
};
}  // namespace strux
