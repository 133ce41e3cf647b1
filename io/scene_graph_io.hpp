#pragma once
/// \file scene_graph_io.hpp
/// Exports of the 3D scene graph (docs/formats.md, "strux map output"): scene_graph.json and its
/// reader, scene_graph.graphml (yEd, Gephi, networkx) and map.ply (the components as coloured
/// polygons). Every writer is all-or-nothing: it writes `PATH.partial` next to PATH and renames
/// it, so a failed or killed run never leaves a half-written file under the final name.

#include <Eigen/Geometry>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/mapping/map_types.hpp"
#include "strux/scene_graph/scene_graph.hpp"

namespace strux::io {

/// Version written to scene_graph.json's "version"; the reader accepts this version only.
inline constexpr int kSceneGraphJsonVersion = 1;

/// A component as scene_graph.json holds it (world polygons instead of the plane basis).
struct SceneGraphComponent {
  int id = 0;                                                        ///< Map component id.
  semantics::SemanticClass label = semantics::SemanticClass::kWall;  ///< kWall or kFloor.
  Plane plane_world;                                                 ///< n . p + d = 0, world.
  std::vector<Eigen::Vector3d> polygon_world;                        ///< Outline of all segments.
  Eigen::Vector3d centroid_world = Eigen::Vector3d::Zero();  ///< Area centroid of the outline.
  std::vector<std::vector<Eigen::Vector3d>> segments_world;  ///< Segment polygons.
  std::vector<int> segment_observations;                     ///< Per segment.
  int observations = 0;                                      ///< Frames observing it.
  int missed = 0;              ///< Frames that should have seen it and did not.
  size_t first_frame = 0;      ///< First frame observed.
  size_t last_frame = 0;       ///< Last frame observed.
  std::vector<int> keyframes;  ///< Keyframe ids observing it.
};

/// The content of scene_graph.json.
struct SceneGraphFile {
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();  ///< Unit up.
  std::vector<SceneGraphComponent> components;          ///< Walls and floors.
  std::vector<mapping::Room> rooms;                     ///< Rooms and corridors.
  std::vector<mapping::Door> doors;                     ///< Doors.
  std::vector<mapping::Keyframe> keyframes;             ///< Keyframes, id = index.
  std::vector<scene_graph::Storey> storeys;             ///< Floor levels.
  std::vector<scene_graph::Edge> edges;                 ///< Edges.
};

/// What scene_graph.json holds for `graph` (what ReadSceneGraphJson returns after a write).
SceneGraphFile ToSceneGraphFile(const scene_graph::SceneGraph& graph);

/// The scene_graph.json document of `graph` (docs/formats.md).
nlohmann::ordered_json SceneGraphJson(const scene_graph::SceneGraph& graph);

/// Writes SceneGraphJson(graph) to `path` (creating its folder), atomically. Throws InputError
/// naming the file when it cannot be written.
void WriteSceneGraphJson(const scene_graph::SceneGraph& graph, const std::string& path);

/// Reads a scene_graph.json. Throws InputError naming the file and the field (e.g.
/// "components[2].normal_world: expected an array of 3 numbers") for a missing or unreadable
/// file, bad JSON, a wrong version, a missing or mistyped field, an unknown label, type or node
/// name, or an edge whose end is not a node of the file.
SceneGraphFile ReadSceneGraphJson(const std::string& path);

/// Writes the graph as GraphML (directed; node ids "kind:id"; node data kind, label, layer,
/// x, y, z, observations, frame, timestamp, height_m; edge data type, door), atomically.
void WriteSceneGraphGraphml(const scene_graph::SceneGraph& graph, const std::string& path);

/// Writes the components as an ASCII PLY mesh, atomically: every segment polygon becomes its
/// own vertices (x, y, z float; red, green, blue uchar; component int) and triangles (ear
/// clipping in the segment's plane; vertex_indices, red, green, blue, component), coloured by
/// scene_graph::ClassColor. Components without segments add nothing.
void WriteMapPly(const scene_graph::SceneGraph& graph, const std::string& path);

/// Writes `text` to `path` via `path.partial` + rename, creating the folder. Throws InputError
/// naming the file on failure (the partial file is removed).
void WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace strux::io
