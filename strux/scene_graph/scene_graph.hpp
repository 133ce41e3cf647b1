#pragma once
/// \file scene_graph.hpp
/// The layered 3D scene graph of a building map (the paper's third contribution): keyframes at
/// the bottom, then the building components (walls, floors), then the rooms and corridors (with
/// the doors between them), then the floor levels (storeys) on top.
///
/// Nodes are named "kind:id" ("keyframe:7", "component:3", "room:1", "door:2", "storey:0"). A
/// keyframe's id is its index in SceneGraph::keyframes (the index MapComponent::keyframes uses);
/// the other ids are the ids of the map's components, rooms, doors and storeys. Edges:
///  - observed_in: component -> keyframe, for every keyframe that observed the component;
///  - bounds:      wall -> room and floor -> room, for the walls and the floor of a space;
///  - adjacent_to: room -> room, one per door that joins two spaces (the edge names the door);
///  - contains:    storey -> room for the spaces of a floor level, and room -> keyframe for the
///                 keyframes whose camera was inside the space (see SceneGraphConfig).
///
/// Core library: Eigen and the standard library only. Frames: world frame of the poses, metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "strux/geometry/config.hpp"
#include "strux/mapping/map_types.hpp"

namespace strux::scene_graph {

/// Kind of a scene-graph node.
enum class NodeKind { kKeyframe, kComponent, kRoom, kDoor, kStorey };

/// Kind of a scene-graph edge.
enum class EdgeType { kObservedIn, kBounds, kAdjacentTo, kContains };

/// A node reference: kind and id.
struct NodeRef {
  NodeKind kind = NodeKind::kComponent;  ///< Kind.
  int id = 0;                            ///< Id within the kind.
  bool operator==(const NodeRef& o) const { return kind == o.kind && id == o.id; }
};

/// "kind:id", e.g. "component:3".
std::string NodeName(NodeKind kind, int id);
/// Parses "kind:id"; std::nullopt for anything else (unknown kind, missing or non-integer id).
std::optional<NodeRef> ParseNodeName(const std::string& name);

/// Layer of a node kind, bottom (0) to top: keyframe 0, component 1, room and door 2, storey 3.
int LayerOf(NodeKind kind);

/// A floor level: floor components (and floorless spaces) at one height along up.
struct Storey {
  int id = 0;                  ///< Id, 0 = lowest storey.
  double height_m = 0.0;       ///< Height of its floor along up_world (up . point), metres.
  std::vector<int> floor_ids;  ///< Floor components of the level, ascending ids.
  std::vector<int> room_ids;   ///< Rooms and corridors on the level, ascending ids.
  bool operator==(const Storey& o) const {
    return id == o.id && height_m == o.height_m && floor_ids == o.floor_ids &&
           room_ids == o.room_ids;
  }
};

/// A directed edge between two named nodes.
struct Edge {
  std::string source;                 ///< "kind:id".
  std::string target;                 ///< "kind:id".
  EdgeType type = EdgeType::kBounds;  ///< Relation.
  int door_id = -1;                   ///< The door of an adjacent_to edge, else -1.
  bool operator==(const Edge& o) const {
    return source == o.source && target == o.target && type == o.type && door_id == o.door_id;
  }
};

/// Parameters of BuildSceneGraph.
struct SceneGraphConfig {
  /// Floors (and floorless spaces) whose heights along up differ by less than this (chained)
  /// belong to one storey, metres.
  double storey_gap_m = 0.5;
  /// A keyframe is contained in a space when its camera, projected along up, lies inside the
  /// space's floor outline and at most this high above the space's floor, metres (0: no
  /// room -> keyframe edges).
  double keyframe_max_height_m = 3.0;

  /// Throws std::invalid_argument for a non-positive storey_gap_m or a negative
  /// keyframe_max_height_m.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("storey_gap_m", self.storey_gap_m);
    v("keyframe_max_height_m", self.keyframe_max_height_m);
  }
};

/// The scene graph: the map's reliable components, its spaces, doors and keyframes, the storeys
/// built from them and the edges of all layers.
struct SceneGraph {
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();  ///< Unit up of the world frame.
  std::vector<mapping::MapComponent> components;        ///< Walls and floors, ascending ids.
  std::vector<mapping::Room> rooms;                     ///< Rooms and corridors.
  std::vector<mapping::Door> doors;                     ///< Doors.
  std::vector<mapping::Keyframe> keyframes;             ///< Keyframes; id = index.
  std::vector<Storey> storeys;                          ///< Floor levels, lowest first.
  std::vector<Edge> edges;                              ///< All edges (see the file comment).
};

/// Node and edge counts of a graph, per layer.
struct GraphCounts {
  int keyframe = 0;   ///< Keyframe nodes.
  int component = 0;  ///< Component nodes (walls and floors).
  int room = 0;       ///< Room and corridor nodes.
  int door = 0;       ///< Door nodes.
  int storey = 0;     ///< Storey nodes.
  int edge = 0;       ///< Edges.
  bool operator==(const GraphCounts& o) const {
    return keyframe == o.keyframe && component == o.component && room == o.room && door == o.door &&
           storey == o.storey && edge == o.edge;
  }
};

/// Builds the layered graph from a map's components, its layout and its keyframes.
///
/// Only reliable components enter the graph: `valid`, labelled kWall or kFloor, and not among
/// `layout.rejected_wall_ids` and `rejected_floor_ids`. Components are sorted by id. References to
/// components, rooms or keyframes that are not in the graph are dropped (a room's wall ids; a
/// room's floor or a door's wall becomes -1; a door's space ids; a component's keyframe indices,
/// which are also sorted and made unique). Storeys cluster the heights (up . point) of the floor
/// components (outline centroid) and of the spaces without a floor (floor outline centroid) with
/// single-linkage gaps below `config.storey_gap_m`; a storey's height is the
/// observation-weighted mean of its floors' heights (mean of its spaces' heights without
/// floors). `up_world` need not be unit (it is normalized); a zero vector throws
/// std::invalid_argument, as does an invalid config.
SceneGraph BuildSceneGraph(std::vector<mapping::MapComponent> components, mapping::Layout layout,
                           std::vector<mapping::Keyframe> keyframes,
                           const Eigen::Vector3d& up_world, const SceneGraphConfig& config = {});

/// Counts of the graph's nodes and edges.
GraphCounts CountNodes(const SceneGraph& graph);

/// A polygon of a component's plane basis in the world frame (origin + s * axis_u + t * axis_v).
std::vector<Eigen::Vector3d> PlaneToWorld(const mapping::PlaneBasis& basis, const Polygon2d& poly);

/// World-frame outline of a component: the convex hull of all its segments' vertices in its
/// plane, counter-clockwise in (s, t). Empty without segments.
std::vector<Eigen::Vector3d> ComponentOutlineWorld(const mapping::MapComponent& component);

/// Area centroid of a component's outline (ComponentOutlineWorld), on its plane; the mean of the
/// outline's vertices when the outline has no area, and the plane's point closest to the world
/// origin (-d n) without segments.
Eigen::Vector3d ComponentCentroidWorld(const mapping::MapComponent& component);

/// World-frame polygons of a component's segments, in segment order.
std::vector<std::vector<Eigen::Vector3d>> SegmentPolygonsWorld(
    const mapping::MapComponent& component);

/// Mean of the vertices of a world polygon (zero for an empty one).
Eigen::Vector3d VertexCentroid(const std::vector<Eigen::Vector3d>& polygon);

/// Triangles (vertex index triples) covering a simple polygon of either winding, by ear
/// clipping (exact for convex and non-convex simple polygons; a polygon on which ear clipping
/// gets stuck, e.g. self-intersecting, falls back to a fan from vertex 0). Fewer than three
/// vertices give no triangles.
std::vector<std::array<int, 3>> TriangulatePolygon(const Polygon2d& polygon);

/// An 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;  ///< Channels.
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
};

/// Display colour of a class in map.ply and the viewer: wall (80, 130, 200) steel blue, floor
/// (210, 170, 100) sand, ceiling (190, 190, 190), other (150, 150, 150), none (110, 110, 110).
Rgb ClassColor(semantics::SemanticClass label);

}  // namespace strux::scene_graph

namespace strux {
template <>
struct EnumNames<scene_graph::NodeKind> {
  static constexpr std::array<std::pair<scene_graph::NodeKind, const char*>, 5> kTable{
      {{scene_graph::NodeKind::kKeyframe, "keyframe"},
       {scene_graph::NodeKind::kComponent, "component"},
       {scene_graph::NodeKind::kRoom, "room"},
       {scene_graph::NodeKind::kDoor, "door"},
       {scene_graph::NodeKind::kStorey, "storey"}}};
};
template <>
struct EnumNames<scene_graph::EdgeType> {
  static constexpr std::array<std::pair<scene_graph::EdgeType, const char*>, 4> kTable{
      {{scene_graph::EdgeType::kObservedIn, "observed_in"},
       {scene_graph::EdgeType::kBounds, "bounds"},
       {scene_graph::EdgeType::kAdjacentTo, "adjacent_to"},
       {scene_graph::EdgeType::kContains, "contains"}}};
};
}  // namespace strux
