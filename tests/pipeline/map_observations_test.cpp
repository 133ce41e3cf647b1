#include "strux/pipeline/map_observations.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "strux/pipeline/building_map.hpp"
#include "tests/common/analytic_scene.hpp"

namespace strux::pipeline {
namespace {

using semantics::SemanticClass;

PinholeCamera Cam() { return PinholeCamera{}.Scaled(320, 240); }

/// One frame of the analytic 5 x 4 m box room from the middle, looking at the x = 5 wall.
RgbdFrame BoxFrame(bool posed) {
  const testing::Scene room = testing::BoxRoom();
  const Eigen::Isometry3d T = testing::LookAt({2.0, 2.0, 1.4}, {5.0, 2.2, 0.9});
  RgbdFrame f;
  f.camera = Cam();
  f.depth = testing::Render(room, f.camera, T).depth;
  if (posed) f.T_world_camera = T;
  return f;
}

TEST(MapObservations, PiecesAreInTheWorldFrameOnTheirPlanesAndInsideTheSurfaces) {
  const RgbdFrame f = BoxFrame(true);
  Pipeline p(PipelineConfig{}, semantics::ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
  const FrameResult r = p.ProcessFrame(f, semantics::LabelMap{});
  ASSERT_FALSE(r.components.empty());
  const auto obs = MakeFrameObservations(f, r, PipelineConfig{}.sensor, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(obs.has_value());
  EXPECT_NEAR(obs->up_world.z(), 1.0, 1e-9);
  int walls_on_far_wall = 0, floors = 0;
  std::set<int> far_wall_components;
  for (const mapping::Observation& o : obs->observations) {
    if (!o.accepted) continue;
    ASSERT_GE(o.footprint_world.size(), 3u);
    const auto fit = o.stats_world.Fit();
    ASSERT_TRUE(fit.has_value());
    for (const auto& q : o.footprint_world) {
      EXPECT_NEAR(o.plane_world.SignedDistance(q), 0.0, 1e-6);  // footprints lie on the plane
      EXPECT_GT(q.x(), -0.1);  // inside the room (walls at 0 and 5, 0 and 4)
      EXPECT_LT(q.x(), 5.1);
      EXPECT_GT(q.y(), -0.1);
      EXPECT_LT(q.y(), 4.1);
    }
    // World sums: the inlier centroid lies on the world plane.
    EXPECT_NEAR(o.plane_world.SignedDistance(fit->centroid), 0.0, 0.02);
    if (o.label == SemanticClass::kWall && o.plane_world.normal.x() < -0.99) {
      ++walls_on_far_wall;
      far_wall_components.insert(o.frame_component);
      EXPECT_NEAR(o.plane_world.d, 5.0, 0.05);  // x = 5 wall, normal toward the room
      double min_z = 10, max_z = -10;
      for (const auto& q : o.footprint_world)
        min_z = std::min(min_z, q.z()), max_z = std::max(max_z, q.z());
      EXPECT_GT(max_z - min_z, 1.0);  // a wall's footprint spans its visible height
    }
    if (o.label == SemanticClass::kFloor) {
      ++floors;
      EXPECT_NEAR(o.plane_world.normal.z(), 1.0, 0.01);
    }
  }
  EXPECT_GE(walls_on_far_wall, 1);
  EXPECT_EQ(far_wall_components.size(), 1u);  // its pieces are one frame component
  EXPECT_EQ(floors, 1);
  // The visibility grid sees the far wall at about 3 m in its centre.
  const mapping::VisibilityGrid& g = obs->visibility;
  ASSERT_GT(g.width, 10);
  ASSERT_GT(g.height, 5);
  EXPECT_NEAR(g.depth_m[static_cast<size_t>(g.height / 2) * g.width + g.width / 2], 3.0, 0.5);
}

TEST(MapObservations, UnposedFrameGivesNothing) {
  const RgbdFrame f = BoxFrame(false);
  Pipeline p(PipelineConfig{}, semantics::ClassMap::Preset("nyu40"));
  const FrameResult r = p.ProcessFrame(f, semantics::LabelMap{});
  EXPECT_FALSE(MakeFrameObservations(f, r, PipelineConfig{}.sensor, std::nullopt).has_value());
}

TEST(MapObservations, FootprintIsTheConvexOutlineOnThePlane) {
  const RgbdFrame f = BoxFrame(true);
  // All pixels of the centre block: their footprint is a convex polygon on the plane x = 5.
  std::vector<int32_t> px;
  for (int v = 100; v < 140; ++v)
    for (int u = 140; u < 180; ++u) px.push_back(v * f.depth.width() + u);
  const Plane wall_cam =
      Plane{Eigen::Vector3d(-1, 0, 0), 5.0}.Transformed(f.T_world_camera->inverse());
  const auto fp = FootprintCam(f, px, wall_cam, 50);
  ASSERT_GE(fp.size(), 4u);
  for (const auto& q : fp) EXPECT_NEAR(wall_cam.SignedDistance(q), 0.0, 1e-9);
  EXPECT_TRUE(FootprintCam(f, {}, wall_cam, 50).empty());
  EXPECT_TRUE(FootprintCam(f, {-5, 1 << 30}, wall_cam, 50).empty());  // out-of-range indices
}

/// Area of a camera-frame footprint (a planar polygon), m^2.
double FootprintArea(const std::vector<Eigen::Vector3d>& fp) {
  Eigen::Vector3d twice = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < fp.size(); ++k) twice += fp[k].cross(fp[(k + 1) % fp.size()]);
  return 0.5 * twice.norm();
}

TEST(MapObservations, FootprintDropsAnIsolatedStripButKeepsTwoRealParts) {
  const RgbdFrame f = BoxFrame(true);
  const int w = f.depth.width();
  const Plane wall_cam =
      Plane{Eigen::Vector3d(-1, 0, 0), 5.0}.Transformed(f.T_world_camera->inverse());
  std::vector<int32_t> block, strip, far_block;
  for (int v = 100; v < 140; ++v)
    for (int u = 200; u < 240; ++u) block.push_back(v * w + u);
  for (int v = 100; v < 140; ++v) strip.push_back(v * w + 20);  // one column, ~1.5 m away
  for (int v = 100; v < 140; ++v)
    for (int u = 10; u < 50; ++u) far_block.push_back(v * w + u);
  const double a_block = FootprintArea(FootprintCam(f, block, wall_cam, 100000));
  std::vector<int32_t> with_strip = block;
  with_strip.insert(with_strip.end(), strip.begin(), strip.end());
  // 40 of 1640 samples, a metre and more away: dropped, the footprint is the block's.
  EXPECT_NEAR(FootprintArea(FootprintCam(f, with_strip, wall_cam, 100000)), a_block,
              0.05 * a_block);
  // Two parts of one half each are both kept: the hull spans them.
  std::vector<int32_t> two = block;
  two.insert(two.end(), far_block.begin(), far_block.end());
  EXPECT_GT(FootprintArea(FootprintCam(f, two, wall_cam, 100000)), 3.0 * a_block);
}

TEST(MapObservations, ConfigValidation) {
  MapObservationConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.max_footprint_samples = 2;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = {};
  c.visibility_cell_deg = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace strux::pipeline
