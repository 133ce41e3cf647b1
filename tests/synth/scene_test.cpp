#include "synth/scene.hpp"

#include <gtest/gtest.h>

#include <set>

#include "synth/presets.hpp"
#include "synth/seg_noise.hpp"

namespace strux::synth {
namespace {

template <typename E>
void ExpectEnumRoundTrip() {
  for (const auto& [value, name] : EnumNames<E>::kTable) {
    EXPECT_EQ(ToString(value), name);
    EXPECT_EQ(FromString<E>(name), value);
  }
  EXPECT_THROW(FromString<E>("no-such-name"), std::invalid_argument);
}

TEST(SynthEnums, RoundTrip) {
  ExpectEnumRoundTrip<SemanticClass>();
  ExpectEnumRoundTrip<Material>();
  ExpectEnumRoundTrip<SegNoiseLevel>();
}

TEST(SynthPresets, AllBuildWithConsistentGroundTruth) {
  for (const auto& name : PresetNames()) {
    SCOPED_TRACE(name);
    const SceneModel m = BuildScene(MakePreset(name, 3));
    const auto& gt = m.ground_truth;
    EXPECT_NO_THROW(gt.Validate());
    ASSERT_EQ(gt.surfaces.size(), m.surfaces.size());
    for (size_t i = 0; i < m.surfaces.size(); ++i) {
      const auto& s = m.surfaces[i].gt;
      EXPECT_EQ(s.id, static_cast<int>(i) + 1);
      // Every polygon vertex lies on the surface's plane.
      for (const auto& p : s.polygon_world) EXPECT_NEAR(s.plane_world.SignedDistance(p), 0.0, 1e-9);
      if (s.component_id >= 0) {
        const auto& plane = gt.planes[static_cast<size_t>(s.plane_id)];
        EXPECT_GT(plane.normal.dot(s.plane_world.normal), 1.0 - 1e-9);
        EXPECT_NEAR(plane.d, s.plane_world.d, 1e-6);
      }
    }
    // Floors at z = 0 with normal up, ceilings at 2.5..3 m with normal down.
    for (const auto& s : gt.surfaces) {
      if (s.cls == SemanticClass::kFloor) {
        EXPECT_NEAR(s.plane_world.normal.z(), 1.0, 1e-12);
        EXPECT_NEAR(s.plane_world.d, 0.0, 1e-12);
      }
      if (s.cls == SemanticClass::kCeiling) {
        EXPECT_NEAR(s.plane_world.normal.z(), -1.0, 1e-12);
        EXPECT_GE(s.plane_world.d, 2.5);
        EXPECT_LE(s.plane_world.d, 3.0);
      }
    }
    // Wall normals point into the room that lists them (toward free space).
    for (const auto& room : gt.rooms) {
      EXPECT_GE(room.floor_id, 0);
      EXPECT_FALSE(room.wall_ids.empty());
      for (int w : room.wall_ids) {
        const auto& comp = gt.components[static_cast<size_t>(w)];
        ASSERT_FALSE(comp.surface_ids.empty());
        const GtSurface* s = gt.Surface(comp.surface_ids[0]);
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const auto& p : s->polygon_world) c += p;
        c /= static_cast<double>(s->polygon_world.size());
        const Eigen::Vector3d probe = c + 0.05 * s->plane_world.normal;
        EXPECT_TRUE(PointInPolygon(room.floor_polygon, probe.head<2>()));
      }
    }
  }
}

TEST(SynthPresets, ExpectedStructure) {
  const SceneModel room = BuildScene(MakePreset("room", 1));
  std::set<SemanticClass> classes;
  for (const auto& s : room.ground_truth.surfaces) classes.insert(s.cls);
  for (auto c : {SemanticClass::kWall, SemanticClass::kFloor, SemanticClass::kCeiling,
                 SemanticClass::kTable, SemanticClass::kCabinet, SemanticClass::kBed}) {
    EXPECT_TRUE(classes.count(c)) << ToString(c);
  }
  const SceneModel l = BuildScene(MakePreset("l_room", 1));
  EXPECT_EQ(l.ground_truth.rooms.at(0).wall_ids.size(), 6u);
  const SceneModel glass = BuildScene(MakePreset("glass", 1));
  int glass_components = 0;
  for (const auto& c : glass.ground_truth.components) glass_components += c.type == "window";
  EXPECT_EQ(glass_components, 1);
  const SceneModel curved = BuildScene(MakePreset("curved", 1));
  EXPECT_GE(curved.ground_truth.rooms.at(0).wall_ids.size(), 24u + 4u);
  const SceneModel corr = BuildScene(MakePreset("corridors", 1));
  for (const auto& r : corr.ground_truth.rooms) EXPECT_EQ(r.type, "corridor");
}

TEST(SynthPresets, ApartmentDoorSplitsWallOnOnePlane) {
  const SceneModel m = BuildScene(MakePreset("apartment", 1));
  const auto& gt = m.ground_truth;
  EXPECT_EQ(gt.rooms.size(), 4u);
  // Some plane carries at least two wall components (the segments either side of a door).
  std::map<int, int> walls_per_plane;
  for (const auto& c : gt.components) {
    if (c.type == "wall") ++walls_per_plane[c.plane_id];
  }
  int shared = 0;
  for (const auto& [plane, n] : walls_per_plane) shared += n >= 2;
  EXPECT_GE(shared, 3);  // three doors
  // One floor component per room, all on the single floor plane.
  std::set<int> floor_planes;
  int floors = 0;
  for (const auto& c : gt.components) {
    if (c.type == "floor") {
      ++floors;
      floor_planes.insert(c.plane_id);
    }
  }
  EXPECT_EQ(floors, 4);
  EXPECT_EQ(floor_planes.size(), 1u);
}

TEST(SynthPresets, DeterministicForSeedAndDifferentAcrossSeeds) {
  for (const auto& name : PresetNames()) {
    const SceneModel a = BuildScene(MakePreset(name, 5)), b = BuildScene(MakePreset(name, 5)),
                     c = BuildScene(MakePreset(name, 6));
    ASSERT_EQ(a.surfaces.size(), b.surfaces.size());
    bool differs = a.surfaces.size() != c.surfaces.size();
    for (size_t i = 0; i < a.surfaces.size(); ++i) {
      EXPECT_EQ(a.surfaces[i].gt.polygon_world, b.surfaces[i].gt.polygon_world);
      EXPECT_EQ(a.surfaces[i].color, b.surfaces[i].color);
      if (!differs && a.surfaces[i].gt.polygon_world != c.surfaces[i].gt.polygon_world)
        differs = true;
    }
    EXPECT_TRUE(differs) << name;
  }
}

TEST(SynthPresets, UnknownPresetNamesTheValidOnes) {
  try {
    MakePreset("castle", 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown preset 'castle'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("apartment"), std::string::npos);
  }
}

SceneDescription Box5x4() {
  SceneDescription d;
  d.rooms.push_back({"r", "room", {{0, 0}, {5, 0}, {5, 4}, {0, 4}}});
  d.walls.push_back({});
  d.walls.back().from = {0, 0};
  d.walls.back().to = {5, 0};
  return d;
}

void ExpectError(const SceneDescription& d, const std::string& phrase) {
  try {
    BuildScene(d);
    FAIL() << "expected an error containing '" << phrase << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
  }
}

TEST(SynthScene, BadDescriptionsNameTheProblem) {
  EXPECT_NO_THROW(BuildScene(Box5x4()));
  {
    auto d = Box5x4();
    d.walls[0].to = d.walls[0].from;
    ExpectError(d, "wall 0 from (0, 0) to (0, 0) has zero length");
  }
  {
    auto d = Box5x4();
    d.rooms.push_back({"other", "room", {{4, 3}, {7, 3}, {7, 6}, {4, 6}}});
    ExpectError(d, "rooms 'r' and 'other' overlap");
  }
  {
    auto d = Box5x4();
    d.rooms.push_back({"adjacent", "room", {{5, 0}, {8, 0}, {8, 4}, {5, 4}}});
    EXPECT_NO_THROW(BuildScene(d));  // touching is fine
  }
  {
    auto d = Box5x4();
    d.waypoints = {{1, 1}, {9, 9}};
    ExpectError(d, "waypoint 1 (9, 9) is outside the building");
  }
  {
    auto d = Box5x4();
    d.walls[0].openings.push_back({"door", 4.5, 0.9, 0.0, 2.0});
    ExpectError(d, "lies outside the wall");
  }
  {
    auto d = Box5x4();
    d.walls[0].openings.push_back({"hatch", 1.0, 0.9, 0.0, 2.0});
    ExpectError(d, "type 'hatch'");
  }
  {
    auto d = Box5x4();
    d.rooms.clear();
    ExpectError(d, "no rooms");
  }
  {
    auto d = Box5x4();
    d.ceiling_height_m = 0.5;
    ExpectError(d, "ceiling_height_m");
  }
  {
    auto d = Box5x4();
    d.boxes.push_back({SemanticClass::kTable, {1, 1, 0.5}, {1, 0, 1}});
    ExpectError(d, "box 0 has a size <= 0");
  }
}

TEST(SynthScene, ClearanceAndRoomLookup) {
  const SceneModel m = BuildScene(MakePreset("room", 1));
  EXPECT_EQ(m.RoomAt({1.0, 1.0}), 0);
  EXPECT_EQ(m.RoomAt({-1.0, 1.0}), -1);
  // A point 0.3 m from the y = 0 wall, away from furniture and the window.
  const Eigen::Vector3d p(2.5, 0.3, 0.5);
  EXPECT_LE(m.Clearance(p), 0.3 + 1e-9);
}

}  // namespace
}  // namespace strux::synth
