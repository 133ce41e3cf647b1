#include "strux/geometry/plane_refit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "strux/geometry/random.hpp"

namespace strux {
namespace {

struct WeightedPoint {
  Eigen::Vector3d p;
  double w;
};

/// Three points in the x-z plane, each at y = -1 and y = +1 (so y never is the normal):
/// (-1, 2) and (1, 2) with weight 1, (0, 3) with weight 2. Weighted centroid z = (2 + 2 + 6) / 4
/// = 2.5; weighted variances: x 0.5, z 0.25, xz 0, y 1: the normal is z and the plane is
/// z = 2.5. Unweighted, z = 7 / 3.
std::vector<WeightedPoint> HandCase() {
  std::vector<WeightedPoint> pts;
  for (const double y : {-1.0, 1.0}) {
    pts.push_back({{-1.0, y, 2.0}, 1.0});
    pts.push_back({{1.0, y, 2.0}, 1.0});
    pts.push_back({{0.0, y, 3.0}, 2.0});
  }
  return pts;
}

TEST(CentredPlaneStats, WeightedFitEqualsTheHandComputedPlane) {
  CentredPlaneStats weighted, unweighted;
  weighted.origin = unweighted.origin = Eigen::Vector3d(0.1, -0.2, 2.4);
  for (const auto& q : HandCase()) {
    weighted.Add(q.p, q.w);
    unweighted.Add(q.p, 1.0);
  }
  const auto w = weighted.Fit();
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(std::abs(w->normal.z()), 1.0, 1e-12);
  EXPECT_LT(w->normal.z(), 0.0);  // toward the camera at the origin
  EXPECT_NEAR(w->d, 2.5, 1e-12);
  const auto u = unweighted.Fit();
  ASSERT_TRUE(u.has_value());
  EXPECT_NEAR(u->d, 7.0 / 3.0, 1e-12);
  EXPECT_FALSE(CentredPlaneStats{}.Fit().has_value());
}

/// RMS distance from the moments equals the RMS of the point distances.
TEST(RmsDistance, MatchesKnownData) {
  PlaneStats s;
  for (const auto& q : HandCase()) s.Add(q.p);  // z = 2, 2, 3 (twice)
  const Plane z25{Eigen::Vector3d(0, 0, -1), 2.5};
  EXPECT_NEAR(RmsDistance(s, z25), 0.5, 1e-12);  // every point 0.5 off
  const Plane z2{Eigen::Vector3d(0, 0, -1), 2.0};
  EXPECT_NEAR(RmsDistance(s, z2), std::sqrt(1.0 / 3.0), 1e-12);  // 0, 0, 1
  const Plane x0{Eigen::Vector3d(1, 0, 0), 0.0};
  EXPECT_NEAR(RmsDistance(s, x0), std::sqrt(2.0 / 3.0), 1e-12);  // 1, 1, 0
  EXPECT_EQ(RmsDistance(PlaneStats{}, z2), 0.0);
}

TEST(MomentSums, ManySetsEqualAddingEachSet) {
  // Two point sets (float means and packed covariances, as the detector's cells) summed in one
  // MomentSums equal the two added through AddMoments.
  const float mean_a[3] = {0.1f, -0.2f, 2.0f}, cov_a[6] = {0.02f, 0.001f, 0, 0.03f, 0, 1e-4f};
  const float mean_b[3] = {0.5f, 0.3f, 2.2f}, cov_b[6] = {0.01f, 0, 0.002f, 0.02f, 0.001f, 2e-4f};
  CentredPlaneStats batched, each;
  batched.origin = each.origin = Eigen::Vector3d(0.3, 0.0, 2.1);
  MomentSums sums;
  sums.Add(4.0, mean_a, cov_a, batched.origin);
  sums.Add(2.5, mean_b, cov_b, batched.origin);
  sums.AddTo(batched);
  for (const auto& [w, m, c] : {std::tuple{4.0, mean_a, cov_a}, std::tuple{2.5, mean_b, cov_b}}) {
    Eigen::Matrix3d cov;
    cov << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
    each.AddMoments(w, Eigen::Vector3f(m[0], m[1], m[2]).cast<double>(), cov);
  }
  EXPECT_NEAR(batched.stats.count, 6.5, 1e-12);
  EXPECT_TRUE(batched.stats.sum.isApprox(each.stats.sum, 1e-12));
  EXPECT_TRUE(batched.stats.sum_outer.isApprox(each.stats.sum_outer, 1e-12));
}

TEST(CentredPlaneStats, AddMomentsEqualsAddingThePoints) {
  std::vector<Eigen::Vector3d> pts;
  Rng rng(4);
  for (int i = 0; i < 50; ++i)
    pts.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-0.5, 0.5), 3.0 + 0.1 * rng.Normal());
  const double wi = 0.7;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p / static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose() / double(pts.size());
  CentredPlaneStats one_by_one, moments;
  one_by_one.origin = moments.origin = Eigen::Vector3d(0.2, 0.0, 2.9);
  for (const auto& p : pts) one_by_one.Add(p, wi);
  moments.AddMoments(wi * static_cast<double>(pts.size()), mean, cov);
  EXPECT_NEAR(moments.stats.count, one_by_one.stats.count, 1e-12);
  EXPECT_TRUE(moments.stats.sum.isApprox(one_by_one.stats.sum, 1e-12));
  EXPECT_TRUE(moments.stats.sum_outer.isApprox(one_by_one.stats.sum_outer, 1e-12));
  const auto a = one_by_one.Fit(), b = moments.Fit();
  ASSERT_TRUE(a && b);
  EXPECT_LT(a->AngleDeg(*b), 1e-9);
  EXPECT_NEAR(a->d, b->d, 1e-12);
}

/// Adds `points` to a pass with the pass's weight (the plain RefitWeighted callback).
auto AddAll(const std::vector<Eigen::Vector3d>& points) {
  return [&points](const RefitPass& pass, CentredPlaneStats& sums) {
    for (const auto& p : points) {
      const double w = pass.Weight(p);
      if (w > 0.0) sums.Add(p, w);
    }
  };
}

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3d>& points) {
  PlaneStats s;
  for (const auto& p : points) s.Add(p);
  return s.sum / s.count;
}

/// A floor 1.5 m below the camera seen from 1 to 3 m exactly, and from 5 to 6 m tilted up by
/// 3 deg (a far piece biased by the depth error). With weights 1 / sigma(z)^2 (sigma grows from
/// 2 mm to 4-6 cm) the near points decide the plane; an unweighted fit follows the far points
/// about four times as much.
TEST(RefitWeighted, InverseVarianceWeightsFollowTheNearPoints) {
  const DepthNoiseModel noise;
  const Plane floor{Eigen::Vector3d(0, -1, 0), 1.5};  // y = 1.5 (camera y down)
  std::vector<Eigen::Vector3d> pts;
  const double tilt = std::tan(3.0 * M_PI / 180.0);
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 10; ++j) {
      const double x = -1.0 + 0.1 * i;
      pts.emplace_back(x, 1.5, 1.0 + 0.2 * j);  // near: on the floor
      const double z = 5.0 + 0.1 * j;           // far: tilted
      pts.emplace_back(x, 1.5 - tilt * (z - 5.0), z);
    }
  }
  const RefitOptions no_irls{0, 2.5};
  const Plane weighted = RefitWeighted(floor, Centroid(pts), noise, no_irls, AddAll(pts));
  PlaneStats plain;
  for (const auto& p : pts) plain.Add(p);
  const auto unweighted = plain.Fit();
  ASSERT_TRUE(unweighted.has_value());
  const double a_w = weighted.AngleDeg(floor), a_u = unweighted->plane.AngleDeg(floor);
  EXPECT_LT(a_w, a_u / 3.0) << a_w << " vs " << a_u;
  EXPECT_LT(a_w, 0.15);
  EXPECT_LT(std::abs(weighted.d - 1.5), std::abs(unweighted->plane.d - 1.5) / 3.0);
  EXPECT_LT(std::abs(weighted.d - 1.5), 0.004);
}

/// A wall 3 m away with a compact cluster of 5 % of the points 0.3 m in front of its centre
/// (a chair back). The first weighted fit is pulled 1.5 cm toward it; the robust pass (cut at
/// 2.5 sigma(3 m) = 3.5 cm of that plane) drops the cluster and recovers the wall exactly.
TEST(RefitWeighted, RobustPassRemovesAGrossOutlierCluster) {
  const DepthNoiseModel noise;
  const Plane wall{Eigen::Vector3d(0, 0, -1), 3.0};
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 30; ++j) pts.emplace_back(-1.0 + 0.05 * i, -0.75 + 0.05 * j, 3.0);
  const size_t n_wall = pts.size();
  for (size_t k = 0; k < n_wall / 19; ++k)  // 5 % of all points
    pts.emplace_back(-0.05 + 0.01 * static_cast<double>(k % 10),
                     -0.03 + 0.01 * static_cast<double>(k / 10), 2.7);
  const Plane tilted_start{Eigen::Vector3d(0.02, 0, -1).normalized(), 3.0};
  const Plane once =
      RefitWeighted(tilted_start, Centroid(pts), noise, RefitOptions{0, 2.5}, AddAll(pts));
  EXPECT_GT(std::abs(once.d - 3.0), 0.01);
  const Plane robust =
      RefitWeighted(tilted_start, Centroid(pts), noise, RefitOptions{1, 2.5}, AddAll(pts));
  EXPECT_NEAR(robust.d, 3.0, 1e-9);
  EXPECT_LT(robust.AngleDeg(wall), 1e-6);
}

/// A pass that keeps nothing ends the refit with the last good plane.
TEST(RefitWeighted, EmptyPassKeepsTheLastPlane) {
  const Plane start{Eigen::Vector3d(0, 0, -1), 2.0};
  int passes = 0;
  const Plane out =
      RefitWeighted(start, Eigen::Vector3d(0, 0, 2), DepthNoiseModel{}, RefitOptions{3, 2.5},
                    [&](const RefitPass&, CentredPlaneStats&) { ++passes; });
  EXPECT_EQ(passes, 1);
  EXPECT_EQ(out.d, start.d);
  EXPECT_EQ(out.normal, start.normal);
}

TEST(ApplyRefit, SetsPlaneAndRmseOfTheInliers) {
  PlaneStats s;
  for (const auto& q : HandCase()) s.Add(q.p);
  auto dp = DetectedPlaneFromStats(s, {1, 2, 3});
  ASSERT_TRUE(dp.has_value());
  const Plane z25{Eigen::Vector3d(0, 0, -1), 2.5};
  ApplyRefit(*dp, z25);
  EXPECT_EQ(dp->plane_cam.d, 2.5);
  EXPECT_NEAR(dp->rmse_m, 0.5, 1e-12);
  EXPECT_EQ(dp->inlier_pixels.size(), 3u);
}

}  // namespace
}  // namespace strux
