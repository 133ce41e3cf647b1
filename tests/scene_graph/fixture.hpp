#pragma once
/// \file fixture.hpp
/// A small hand-built map for the scene-graph tests (core and io): a room (x 0..4 m) and a
/// corridor (x 4..8 m), y 0..3 m, z up, joined by a door in the partition at x = 4, plus a
/// step floor 0.3 m up (same storey), a mezzanine floor at 3.2 m (its own storey), an invalid
/// wall and a wall the room checks rejected. Six keyframes at 1.4 m: three in the room, two in
/// the corridor, one outside.

#include <Eigen/Geometry>
#include <vector>

#include "strux/mapping/map_types.hpp"
#include "strux/scene_graph/scene_graph.hpp"

namespace strux::testing {

struct HandBuiltMap {
  std::vector<mapping::MapComponent> components;
  mapping::Layout layout;
  std::vector<mapping::Keyframe> keyframes;
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();

  scene_graph::SceneGraph Build() const {
    return scene_graph::BuildSceneGraph(components, layout, keyframes, up_world);
  }
};

/// Rectangle [s0, s1] x [t0, t1] in a plane basis, counter-clockwise.
inline Polygon2d Rect(double s0, double t0, double s1, double t1) {
  return {{s0, t0}, {s1, t0}, {s1, t1}, {s0, t1}};
}

inline mapping::MapComponent Component(int id, semantics::SemanticClass label,
                                       const Eigen::Vector3d& normal, double d,
                                       const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                                       const Eigen::Vector3d& v, std::vector<Polygon2d> segments,
                                       std::vector<int> keyframes, int observations) {
  mapping::MapComponent c;
  c.id = id;
  c.label = label;
  c.plane_world = {normal, d};
  c.basis = {origin, u, v};
  for (auto& s : segments) c.segments.push_back({std::move(s), observations});
  c.observations = observations;
  c.missed = 1;
  c.first_frame = static_cast<size_t>(id);
  c.last_frame = static_cast<size_t>(id + 40);
  c.keyframes = std::move(keyframes);
  return c;
}

inline HandBuiltMap TwoSpacesMap() {
  using semantics::SemanticClass;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ(), O = Eigen::Vector3d::Zero();
  const double h = 2.5;  // wall height
  HandBuiltMap m;
  auto& c = m.components;
  // Listed out of id order on purpose: the graph sorts them.
  c.push_back(Component(10, SemanticClass::kFloor, Z, 0.0, O, X, Y, {Rect(0, 0, 8, 3)},
                        {0, 1, 2, 3, 4}, 20));
  c.push_back(Component(1, SemanticClass::kWall, Y, 0.0, O, X, Z, {Rect(0, 0, 8, h)},
                        {0, 1, 2, 5, 5, 99}, 12));  // 5 twice, 99 out of range
  c.push_back(Component(2, SemanticClass::kWall, X, 0.0, O, Y, Z, {Rect(0, 0, 3, h)}, {0}, 8));
  c.push_back(Component(3, SemanticClass::kWall, -Y, 3.0, Eigen::Vector3d(0, 3, 0), X, Z,
                        {Rect(0, 0, 8, h)}, {1, 3}, 9));
  c.push_back(Component(4, SemanticClass::kWall, -X, 8.0, Eigen::Vector3d(8, 0, 0), Y, Z,
                        {Rect(0, 0, 3, h)}, {4}, 7));
  // The partition with the door gap between y = 1 and y = 2: two segments.
  c.push_back(Component(5, SemanticClass::kWall, -X, 4.0, Eigen::Vector3d(4, 0, 0), Y, Z,
                        {Rect(0, 0, 1, h), Rect(2, 0, 3, h)}, {2, 3}, 10));
  auto invalid = Component(6, SemanticClass::kWall, X, -1.0, Eigen::Vector3d(1, 0, 0), Y, Z,
                           {Rect(0, 0, 1, 1)}, {0}, 2);
  invalid.valid = false;
  c.push_back(invalid);
  c.push_back(Component(7, SemanticClass::kWall, X, -6.0, Eigen::Vector3d(6, 0, 0), Y, Z,
                        {Rect(0.5, 0, 1.5, 1.2)}, {4}, 3));  // a cupboard front: rejected
  // An L-shaped step floor 0.3 m up (same storey) and a mezzanine at 3.2 m (next storey).
  c.push_back(Component(11, SemanticClass::kFloor, Z, -0.3, Eigen::Vector3d(0, 0, 0.3), X, Y,
                        {{{0.2, 0.2}, {1.2, 0.2}, {1.2, 0.6}, {0.6, 0.6}, {0.6, 1.2}, {0.2, 1.2}}},
                        {0}, 2));
  c.push_back(Component(12, SemanticClass::kFloor, Z, -3.2, Eigen::Vector3d(0, 0, 3.2), X, Y,
                        {Rect(5, 0.5, 7, 2.5)}, {}, 4));
  m.layout.rejected_wall_ids = {7};

  mapping::Room room;
  room.id = 0;
  room.type = mapping::SpaceType::kRoom;
  room.wall_ids = {1, 2, 3, 5};
  room.floor_id = 10;
  room.center_world = {2, 1.5, 0};
  room.polygon_world = {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}};
  mapping::Room corridor;
  corridor.id = 1;
  corridor.type = mapping::SpaceType::kCorridor;
  corridor.wall_ids = {1, 3, 4, 5, 7, 99};  // 7 rejected, 99 unknown: both dropped
  corridor.floor_id = 10;
  corridor.center_world = {6, 1.5, 0};
  corridor.polygon_world = {{4, 0, 0}, {8, 0, 0}, {8, 3, 0}, {4, 3, 0}};
  m.layout.rooms = {room, corridor};

  mapping::Door door;
  door.id = 0;
  door.wall_id = 5;
  door.space_ids = {0, 1};
  door.center_world = {4, 1.5, 0};
  door.width_m = 1.0;
  mapping::Door exit;
  exit.id = 1;
  exit.wall_id = 4;
  exit.space_ids = {1};
  exit.center_world = {8, 1.5, 0};
  exit.width_m = 0.9;
  m.layout.doors = {door, exit};

  const double xs[] = {1.0, 2.5, 3.5, 5.0, 7.0, 9.0};
  for (int i = 0; i < 6; ++i) {
    mapping::Keyframe k;
    k.frame = static_cast<size_t>(10 * i);
    k.timestamp = 100.0 + 0.5 * i;
    k.T_world_camera = Eigen::Translation3d(xs[i], 1.5, 1.4) *
                       Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ());
    m.keyframes.push_back(k);
  }
  return m;
}

}  // namespace strux::testing
