#include "strux/geometry/plane.hpp"

#include <gtest/gtest.h>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/config.hpp"
#include "strux/geometry/random.hpp"

namespace strux {
namespace {

TEST(PlaneStats, FitRecoversNoisyPlane) {
  const Plane truth = Plane::FromPointNormal({0, 0, 2}, {0.1, -0.3, -1.0});
  Rng rng(3);
  Eigen::Vector3d a = truth.normal.unitOrthogonal(), b = truth.normal.cross(a);
  PlaneStats stats;
  for (int i = 0; i < 2000; ++i) {
    const double s = rng.Uniform(-1.0, 1.0), t = rng.Uniform(-1.0, 1.0);
    const double noise = 0.002 * rng.Normal();
    stats.Add(Eigen::Vector3d(0, 0, 2) + s * a + t * b + noise * truth.normal);
  }
  const auto fit = stats.Fit();
  ASSERT_TRUE(fit.has_value());
  EXPECT_GT(fit->plane.d, 0.0);  // canonical: normal toward the camera origin
  EXPECT_LT(fit->plane.AngleDeg(truth.OrientedToward(Eigen::Vector3d::Zero())), 0.2);
  EXPECT_NEAR(std::sqrt(fit->mse_m2), 0.002, 0.0003);
}

TEST(PlaneStats, MergeEqualsAddingAll) {
  PlaneStats a, b, all;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d p(i, i * i * 0.1, 3.0 - i * 0.05);
    (i % 2 ? a : b).Add(p);
    all.Add(p);
  }
  a.Merge(b);
  EXPECT_DOUBLE_EQ(a.count, all.count);
  EXPECT_TRUE(a.sum.isApprox(all.sum));
  EXPECT_TRUE(a.sum_outer.isApprox(all.sum_outer));
  a.Subtract(b);
  EXPECT_DOUBLE_EQ(a.count, 5.0);
}

TEST(PlaneStats, TooFewPointsGivesNothing) {
  PlaneStats s;
  s.Add({0, 0, 1});
  s.Add({1, 0, 1});
  EXPECT_FALSE(s.Fit().has_value());
}

TEST(Plane, TransformKeepsPointsOnPlane) {
  const Plane plane_a = Plane::FromPointNormal({1, 2, 3}, {0, 0, -1});
  Eigen::Isometry3d T_b_a = Eigen::Isometry3d::Identity();
  T_b_a.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0.5).normalized()).matrix();
  T_b_a.translation() = Eigen::Vector3d(-0.5, 0.3, 2.0);
  const Plane plane_b = plane_a.Transformed(T_b_a);
  for (const Eigen::Vector3d& p_a : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(5, -1, 3)}) {
    EXPECT_NEAR(plane_b.SignedDistance(T_b_a * p_a), 0.0, 1e-12);
  }
  const Eigen::Vector3d off_a(0, 0, 2);  // on the normal's side
  EXPECT_NEAR(plane_b.SignedDistance(T_b_a * off_a), plane_a.SignedDistance(off_a), 1e-12);
}

TEST(PinholeCamera, ProjectInvertsBackproject) {
  const PinholeCamera cam;
  const Eigen::Vector3d p = cam.Backproject(100.25, 400.5, 2.5);
  const Eigen::Vector2d uv = cam.Project(p);
  EXPECT_NEAR(uv.x(), 100.25, 1e-9);
  EXPECT_NEAR(uv.y(), 400.5, 1e-9);
  PinholeCamera bad;
  bad.fx = 0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(DetectedPlaneFromStats, FillsExtent) {
  PlaneStats s;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 50; ++j) s.Add({i * 0.02 - 1.0, j * 0.02 - 0.5, 3.0});
  const auto dp = DetectedPlaneFromStats(s, {1, 2, 3});
  ASSERT_TRUE(dp.has_value());
  EXPECT_NEAR(dp->extent_m.x(), 2.0, 0.05);
  EXPECT_NEAR(dp->extent_m.y(), 1.0, 0.05);
  EXPECT_NEAR(dp->plane_cam.d, 3.0, 1e-9);
  EXPECT_EQ(dp->inlier_pixels.size(), 3u);
}

}  // namespace
}  // namespace strux

namespace strux {
namespace {
TEST(PlaneStats, TransformedEqualsSumsOfTransformedPoints) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.5, -2.0, 0.3);
  PlaneStats a, b;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(0.1 * i, std::sin(i), 2.0 + 0.05 * i * i);
    a.Add(p, 1.0 + 0.1 * i);
    b.Add(T * p, 1.0 + 0.1 * i);
  }
  const PlaneStats t = a.Transformed(T);
  EXPECT_NEAR(t.count, b.count, 1e-12);
  EXPECT_LT((t.sum - b.sum).norm(), 1e-9);
  EXPECT_LT((t.sum_outer - b.sum_outer).norm(), 1e-8);
}
}  // namespace
}  // namespace strux
