// Segments of a map component: plane bases, convex distances, union of footprints, bounds.
#include "strux/mapping/segments.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "strux/geometry/random.hpp"

namespace strux::mapping {
namespace {

Polygon2d Box(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

TEST(PlaneBasis, WallBasisHasUpAsVAndIsRightHanded) {
  const Plane wall = Plane::FromPointNormal({3, 0, 0}, {-1, 0, 0});
  const PlaneBasis b =
      MakeBasis(wall, {2, 1, 1}, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  EXPECT_NEAR(b.axis_v.dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-12);
  EXPECT_NEAR(b.axis_u.dot(Eigen::Vector3d::UnitZ()), 0.0, 1e-12);
  EXPECT_NEAR((b.axis_u.cross(b.axis_v) - wall.normal).norm(), 0.0, 1e-12);
  EXPECT_NEAR(wall.SignedDistance(b.origin_world), 0.0, 1e-12);
  EXPECT_NEAR((b.origin_world - Eigen::Vector3d(3, 1, 1)).norm(), 0.0, 1e-12);
}

TEST(PlaneBasis, FloorBasisIsHorizontalAndKeepsTheHint) {
  const Plane floor = Plane::FromPointNormal({0, 0, 0}, {0, 0, 1});
  const PlaneBasis b = MakeBasis(floor, {1, 2, 0.5}, Eigen::Vector3d::UnitZ(), {0, 1, 0});
  EXPECT_NEAR(b.axis_u.dot(Eigen::Vector3d::UnitY()), 1.0, 1e-12);
  EXPECT_NEAR(b.axis_v.z(), 0.0, 1e-12);
  EXPECT_NEAR((b.axis_u.cross(b.axis_v) - floor.normal).norm(), 0.0, 1e-12);
}

TEST(PlaneBasis, RebaseKeepsWorldPoints) {
  const Plane p0 = Plane::FromPointNormal({3, 0, 0}, {-1, 0, 0});
  const PlaneBasis b0 =
      MakeBasis(p0, {3, 0, 0}, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  const PlaneBasis b1 =
      MakeBasis(p0, {3, 5, -2}, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  std::vector<Segment> segs{{Box(0, 0, 1, 2), 1}};
  const Eigen::Vector3d corner = ToWorld(b0, segs[0].polygon_plane[2]);
  Rebase(segs, b0, b1);
  EXPECT_NEAR((ToWorld(b1, segs[0].polygon_plane[2]) - corner).norm(), 0.0, 1e-12);
}

TEST(ConvexDistance, GapsOverlapsAndCrossings) {
  EXPECT_NEAR(ConvexDistance(Box(0, 0, 1, 1), Box(1.5, 0, 2, 1)), 0.5, 1e-12);
  EXPECT_EQ(ConvexDistance(Box(0, 0, 1, 1), Box(0.5, 0.5, 2, 2)), 0.0);
  // A plus sign: no vertex of either inside the other, edges cross.
  EXPECT_EQ(ConvexDistance(Box(-2, -0.1, 2, 0.1), Box(-0.1, -2, 0.1, 2)), 0.0);
  EXPECT_NEAR(ConvexDistance(Box(0, 0, 1, 1), Polygon2d{{3, 0.5}}), 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(ConvexDistance(Box(0, 0, 1, 1), Polygon2d{})));
}

TEST(InsertSegment, JoinsWithinTheGapAndKeepsADoorApart) {
  SegmentConfig cfg;
  std::vector<Segment> segs;
  InsertSegment(segs, Box(0, 0, 2, 2.5), 1, cfg);
  InsertSegment(segs, Box(2.9, 0, 5, 2.5), 1, cfg);  // 0.9 m door
  ASSERT_EQ(segs.size(), 2u);
  InsertSegment(segs, Box(5.1, 0, 6, 2.5), 1, cfg);  // 0.1 m: the same piece
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[1].observations, 2);
  InsertSegment(segs, Box(1.5, 0, 3.5, 2.5), 1, cfg);  // covers the door: all one
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_EQ(segs[0].observations, 4);
  EXPECT_NEAR(Area(segs[0].polygon_plane), 6.0 * 2.5, 1e-9);
}

TEST(InsertSegment, VertexAndSegmentCountsAreBounded) {
  SegmentConfig cfg;
  cfg.max_segments = 5;
  Rng rng(3);
  std::vector<Segment> segs;
  for (int i = 0; i < 2000; ++i) {
    // Random polygons with many vertices scattered over a large area.
    const Eigen::Vector2d c(rng.Uniform(0, 100), rng.Uniform(0, 100));
    Polygon2d poly;
    for (int k = 0; k < 50; ++k) {
      const double a = 2 * M_PI * k / 50.0;
      poly.emplace_back(c + 0.3 * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    InsertSegment(segs, poly, 1, cfg);
    ASSERT_LE(static_cast<int>(segs.size()), cfg.max_segments);
    for (const Segment& s : segs) ASSERT_LE(static_cast<int>(s.polygon_plane.size()), 32);
  }
  int total = 0;
  for (const Segment& s : segs) total += s.observations;
  EXPECT_EQ(total, 2000);
}

TEST(SimplifyConvex, DropsTheLeastImportantVertices) {
  Polygon2d circle;
  for (int k = 0; k < 100; ++k) {
    const double a = 2 * M_PI * k / 100.0;
    circle.emplace_back(std::cos(a), std::sin(a));
  }
  const Polygon2d s = SimplifyConvex(circle, 32);
  EXPECT_EQ(s.size(), 32u);
  EXPECT_GT(Area(s), 0.97 * M_PI);
  EXPECT_LE(Area(s), Area(circle));
}

}  // namespace
}  // namespace strux::mapping
