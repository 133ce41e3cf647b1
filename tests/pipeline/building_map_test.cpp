#include "strux/pipeline/building_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/common/analytic_scene.hpp"

namespace strux::pipeline {
namespace {

using semantics::SemanticClass;

PinholeCamera Cam() { return PinholeCamera{}.Scaled(320, 240); }

TEST(BuildingMap, BoxRoomSeenFromItsCentreIsFourWallsAFloorAndOneRoom) {
  const testing::Scene room = testing::BoxRoom(5.0, 4.0, 2.7);
  PipelineConfig cfg;
  Pipeline pipe(cfg, semantics::ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
  BuildingMap map(cfg.map, cfg.sensor, Eigen::Vector3d::UnitZ());
  // A slow turn on the spot, then a step: every wall in view several times, looking down a bit.
  for (int i = 0; i < 36; ++i) {
    const double a = 2.0 * M_PI * i / 24.0;
    const Eigen::Vector3d eye(2.3 + 0.02 * i, 2.0, 1.4);
    const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(a), std::sin(a), -0.45);
    RgbdFrame f;
    f.index = static_cast<size_t>(i);
    f.timestamp = i / 30.0;
    f.camera = Cam();
    f.T_world_camera = testing::LookAt(eye, target);
    f.depth = testing::Render(room, f.camera, *f.T_world_camera, true, 7 + i).depth;
    map.Add(f, pipe.ProcessFrame(f, semantics::LabelMap{}));
  }
  RgbdFrame unposed;
  unposed.camera = Cam();
  unposed.depth =
      testing::Render(room, unposed.camera, testing::LookAt({2, 2, 1.4}, {5, 2, 1})).depth;
  map.Add(unposed, pipe.ProcessFrame(unposed, semantics::LabelMap{}));
  EXPECT_EQ(map.frames_mapped(), 36u);
  EXPECT_EQ(map.frames_unposed(), 1u);
  ASSERT_EQ(map.add_ms().size(), 36u);

  const scene_graph::SceneGraph g = map.BuildGraph();
  int walls = 0, floors = 0;
  for (const auto& c : g.components) {
    if (c.label == SemanticClass::kFloor) {
      ++floors;
      EXPECT_NEAR(c.plane_world.normal.z(), 1.0, 0.01);
      EXPECT_NEAR(c.plane_world.d, 0.0, 0.02);
    } else {
      ++walls;
      // Each wall lies on one of the four box walls, its normal into the room.
      const Eigen::Vector3d& n = c.plane_world.normal;
      const double d = c.plane_world.d;
      const bool on_wall =
          (n.x() > 0.99 && std::abs(d) < 0.03) || (n.x() < -0.99 && std::abs(d - 5.0) < 0.03) ||
          (n.y() > 0.99 && std::abs(d) < 0.03) || (n.y() < -0.99 && std::abs(d - 4.0) < 0.03);
      EXPECT_TRUE(on_wall) << "normal " << n.transpose() << " d " << d;
    }
  }
  EXPECT_EQ(walls, 4);
  EXPECT_EQ(floors, 1);
  ASSERT_EQ(g.rooms.size(), 1u);
  EXPECT_EQ(g.rooms[0].wall_ids.size(), 4u);
  const Polygon2d truth{{0, 0}, {5, 0}, {5, 4}, {0, 4}};
  Polygon2d found;
  for (const auto& p : g.rooms[0].polygon_world) found.push_back(p.head<2>());
  EXPECT_NEAR(Area(found), Area(truth), 0.15 * Area(truth));
  EXPECT_TRUE(PointInPolygon(found, {2.5, 2.0}));
  EXPECT_FALSE(g.keyframes.empty());
}

TEST(BuildingMap, EmptyMapGivesAnEmptyGraph) {
  PipelineConfig cfg;
  BuildingMap map(cfg.map, cfg.sensor, std::nullopt);
  const scene_graph::SceneGraph g = map.BuildGraph();
  EXPECT_TRUE(g.components.empty());
  EXPECT_TRUE(g.rooms.empty());
  EXPECT_TRUE(g.keyframes.empty());
  EXPECT_THROW(BuildingMap(cfg.map, cfg.sensor, Eigen::Vector3d::Zero()), std::invalid_argument);
  MapConfig bad;
  bad.observations.max_footprint_samples = 1;
  EXPECT_THROW(BuildingMap(bad, cfg.sensor, std::nullopt), std::invalid_argument);
}

}  // namespace
}  // namespace strux::pipeline
