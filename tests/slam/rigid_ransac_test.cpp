// Tests of strux/slam/rigid_ransac.hpp.
#include "strux/slam/rigid_ransac.hpp"

#include <gtest/gtest.h>

#include "strux/geometry/random.hpp"

namespace strux::slam {
namespace {

TEST(RigidRansac, RecoversThePoseDespiteFortyPercentOutliers) {
  Rng rng(11);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.0, -0.5, 0.3);
  std::vector<Eigen::Vector3d> p_world, p_cam;
  std::vector<double> sigma;
  std::vector<bool> truth;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d c(rng.Uniform(-2, 2), rng.Uniform(-1.5, 1.5), rng.Uniform(1, 5));
    const bool outlier = i % 5 < 2;
    Eigen::Vector3d w = T * c + 0.003 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    if (outlier) w += Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    p_cam.push_back(c);
    p_world.push_back(w);
    sigma.push_back(0.01);
    truth.push_back(!outlier);
  }
  const auto r = EstimateRigidRansac(p_world, p_cam, sigma, RigidRansacConfig{});
  ASSERT_TRUE(r.has_value());
  EXPECT_LT((r->T_world_camera.translation() - T.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(r->T_world_camera.linear().transpose() * T.linear()).angle(), 0.003);
  int agree = 0;
  for (size_t i = 0; i < truth.size(); ++i) agree += r->inlier[i] == truth[i];
  EXPECT_GE(agree, 195);
}

TEST(RigidRansac, NoPoseFromTooFewOrDegenerateCorrespondences) {
  RigidRansacConfig config;
  EXPECT_FALSE(
      EstimateRigidRansac({{0, 0, 1}, {1, 0, 1}}, {{0, 0, 1}, {1, 0, 1}}, {0.01, 0.01}, config));
  // 50 collinear points: the rotation about the line is not determined.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.05 * i, 0, 2);
  EXPECT_FALSE(EstimateRigidRansac(line, line, std::vector<double>(50, 0.01), config));
}

}  // namespace
}  // namespace strux::slam
