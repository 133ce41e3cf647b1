#include "synth/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synth/presets.hpp"

namespace strux::synth {
namespace {

/// Distance from `p` to the convex planar polygon `poly` (independent of the scene's obstacles).
double PolygonDistance(const std::vector<Eigen::Vector3d>& poly, const Plane& plane,
                       const Eigen::Vector3d& p) {
  const double sd = plane.SignedDistance(p);
  const Eigen::Vector3d q = p - sd * plane.normal;
  bool inside = true;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d e = poly[(i + 1) % poly.size()] - poly[i];
    if (e.cross(q - poly[i]).dot(plane.normal) < 0) inside = false;
  }
  if (inside) return std::abs(sd);
  double best = 1e9;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d a = poly[i], ab = poly[(i + 1) % poly.size()] - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + t * ab)).norm());
  }
  return best;
}

TEST(SynthTrajectory, EveryPoseKeepsClearanceInsideTheBuilding) {
  for (const auto& name : PresetNames()) {
    SCOPED_TRACE(name);
    const SceneModel m = BuildScene(MakePreset(name, 1));
    TrajectoryConfig cfg;
    cfg.frames = 450;
    const Trajectory t = GenerateTrajectory(m, cfg, 1);
    ASSERT_EQ(t.T_world_camera.size(), 450u);
    ASSERT_EQ(t.timestamps_s.size(), 450u);
    double path = 0;
    for (size_t i = 0; i < t.T_world_camera.size(); ++i) {
      const Eigen::Vector3d p = t.T_world_camera[i].translation();
      ASSERT_GE(m.RoomAt(p.head<2>()), 0) << "pose " << i << " outside the building";
      EXPECT_GT(p.z(), 0.3);
      EXPECT_LT(p.z(), m.description.ceiling_height_m - 0.3);
      // Clearance against every rendered surface except floors and ceilings.
      for (const auto& s : m.ground_truth.surfaces) {
        if (s.cls == SemanticClass::kFloor || s.cls == SemanticClass::kCeiling) continue;
        ASSERT_GE(PolygonDistance(s.polygon_world, s.plane_world, p), cfg.clearance_m - 1e-9)
            << "pose " << i << " too close to surface " << s.id;
      }
      // Rotation is orthonormal, camera y points mostly down.
      const Eigen::Matrix3d R = t.T_world_camera[i].linear();
      EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
      EXPECT_LT(R.col(1).z(), -0.5);
      if (i > 0) {
        const double step = (p - t.T_world_camera[i - 1].translation()).norm();
        EXPECT_LT(step, 2.0 * cfg.speed_mps / cfg.rate_hz + 0.01);  // smooth, hand-held speed
        path += step;
        EXPECT_NEAR(t.timestamps_s[i] - t.timestamps_s[i - 1], 1.0 / 30.0, 1e-9);
      }
    }
    EXPECT_GT(path, 0.5 * 450 / 30.0 * cfg.speed_mps);
  }
}

TEST(SynthTrajectory, ApartmentTourVisitsSeveralRooms) {
  const SceneModel m = BuildScene(MakePreset("apartment", 1));
  TrajectoryConfig cfg;
  cfg.frames = 1800;
  const Trajectory t = GenerateTrajectory(m, cfg, 3);
  std::set<int> rooms;
  for (const auto& T : t.T_world_camera) rooms.insert(m.RoomAt(T.translation().head<2>()));
  EXPECT_GE(rooms.size(), 3u);
}

TEST(SynthTrajectory, DeterministicForSeed) {
  const SceneModel m = BuildScene(MakePreset("l_room", 1));
  TrajectoryConfig cfg;
  cfg.frames = 60;
  const Trajectory a = GenerateTrajectory(m, cfg, 7), b = GenerateTrajectory(m, cfg, 7),
                   c = GenerateTrajectory(m, cfg, 8);
  for (size_t i = 0; i < a.T_world_camera.size(); ++i) {
    EXPECT_EQ(a.T_world_camera[i].matrix(), b.T_world_camera[i].matrix());
  }
  EXPECT_NE(a.T_world_camera[30].translation(), c.T_world_camera[30].translation());
}

TEST(SynthTrajectory, ImpossiblePathIsAClearError) {
  // Two rooms with a wall between them and no door, waypoints on both sides.
  SceneDescription d;
  d.rooms.push_back({"a", "room", {{0, 0}, {4, 0}, {4, 4}, {0, 4}}});
  d.rooms.push_back({"b", "room", {{4, 0}, {8, 0}, {8, 4}, {4, 4}}});
  WallSpec w;
  w.from = {4, 0};
  w.to = {4, 4};
  d.walls.push_back(w);
  d.waypoints = {{2, 2}, {6, 2}};
  const SceneModel m = BuildScene(d);
  TrajectoryConfig cfg;
  cfg.frames = 300;  // 4 m at 0.45 m/s: the path reaches the wall
  cfg.max_attempts = 3;
  try {
    GenerateTrajectory(m, cfg, 1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("passes within"), std::string::npos) << e.what();
  }
  cfg.height_max_m = 2.6;
  EXPECT_THROW(GenerateTrajectory(m, cfg, 1), std::runtime_error);
  cfg = TrajectoryConfig{};
  cfg.frames = 0;
  EXPECT_THROW(GenerateTrajectory(m, cfg, 1), std::invalid_argument);
}

TEST(SynthOdometry, DriftsLikeARandomWalk) {
  const SceneModel m = BuildScene(MakePreset("corridors", 1));
  TrajectoryConfig cfg;
  cfg.frames = 900;
  const Trajectory t = GenerateTrajectory(m, cfg, 1);
  const auto odo = SimulateOdometry(t.T_world_camera, OdometryConfig{}, 1);
  ASSERT_EQ(odo.size(), t.T_world_camera.size());
  EXPECT_TRUE(odo[0].isApprox(t.T_world_camera[0]));
  const double e_early = (odo[30].translation() - t.T_world_camera[30].translation()).norm();
  const double e_late = (odo.back().translation() - t.T_world_camera.back().translation()).norm();
  EXPECT_GT(e_late, e_early);
  EXPECT_GT(e_late, 0.01);
  EXPECT_LT(e_late, 3.0);
  // Relative motions stay close to the truth.
  for (size_t i = 1; i < odo.size(); i += 50) {
    const Eigen::Isometry3d rg = t.T_world_camera[i - 1].inverse() * t.T_world_camera[i];
    const Eigen::Isometry3d ro = odo[i - 1].inverse() * odo[i];
    EXPECT_LT((rg.translation() - ro.translation()).norm(), 0.01);
  }
  const auto zero = SimulateOdometry(t.T_world_camera, {0, 0, 0, 0}, 1);
  EXPECT_TRUE(zero.back().isApprox(t.T_world_camera.back(), 1e-6));
}

}  // namespace
}  // namespace strux::synth
