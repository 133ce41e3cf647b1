// Tests of strux/slam/matching.hpp: projection search and descriptor matching.
#include "strux/slam/matching.hpp"

#include <gtest/gtest.h>

#include "strux/geometry/random.hpp"
#include "tests/slam/descriptors.hpp"

namespace strux::slam {
namespace {

using testing::Flip;
using testing::RandomDescriptor;

/// A frame whose keypoints are the projections of `points` (depth measured) at identity pose.
FeatureFrame FrameOf(const std::vector<Eigen::Vector3d>& points,
                     const std::vector<Descriptor>& descriptors) {
  FeatureFrame f;
  for (size_t i = 0; i < points.size(); ++i) {
    Keypoint k;
    k.uv = f.camera.Project(points[i]);
    k.depth_m = points[i].z();
    f.keypoints.push_back(k);
    f.descriptors.push_back(descriptors[i]);
  }
  return f;
}

TEST(Hamming, CountsDifferingBits) {
  Rng rng(1);
  const Descriptor d = RandomDescriptor(rng);
  EXPECT_EQ(HammingDistance(d, d), 0);
  EXPECT_EQ(HammingDistance(d, Flip(d, 37)), 37);
  EXPECT_EQ(HammingDistance(d, Flip(d, 256)), 256);
}

TEST(KeypointGrid, QueryReturnsExactlyThePointsInTheRadius) {
  Rng rng(2);
  FeatureFrame f;
  for (int i = 0; i < 500; ++i) {
    Keypoint k;
    k.uv = {rng.Uniform(0, 640), rng.Uniform(0, 480)};
    f.keypoints.push_back(k);
    f.descriptors.push_back({});
  }
  const KeypointGrid grid(f, 16);
  std::vector<int> near;
  const Eigen::Vector2d q(300.5, 200.25);
  grid.Query(q, 23.0, &near);
  int expected = 0;
  for (const Keypoint& k : f.keypoints) expected += (k.uv - q).norm() <= 23.0;
  EXPECT_EQ(static_cast<int>(near.size()), expected);
  for (int i : near) EXPECT_LE((f.keypoints[static_cast<size_t>(i)].uv - q).norm(), 23.0);
}

TEST(MatchByProjection, FindsEachPointAtItsKeypointUnderASmallPoseError) {
  Rng rng(3);
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> descriptors;
  for (int i = 0; i < 200; ++i) {
    points.emplace_back(rng.Uniform(-1.5, 1.5), rng.Uniform(-1, 1), rng.Uniform(2, 4));
    descriptors.push_back(RandomDescriptor(rng));
  }
  const FeatureFrame frame = FrameOf(points, descriptors);
  std::vector<MatchCandidate> candidates;
  for (int i = 0; i < 200; ++i)
    candidates.push_back(
        {1000 + i, points[static_cast<size_t>(i)], Flip(descriptors[static_cast<size_t>(i)], 10)});
  // The prediction is 1 cm and 0.2 degrees off: projections move by a few pixels.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.01, 0, 0);
  T.linear() = Eigen::AngleAxisd(0.0035, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const std::vector<int> matched =
      MatchByProjection(frame, KeypointGrid(frame), T, candidates, MatchConfig{});
  int right = 0, wrong = 0;
  for (int k = 0; k < 200; ++k) {
    right += matched[static_cast<size_t>(k)] == 1000 + k;
    wrong += matched[static_cast<size_t>(k)] >= 0 && matched[static_cast<size_t>(k)] != 1000 + k;
  }
  EXPECT_GE(right, 190);
  EXPECT_EQ(wrong, 0);
}

TEST(MatchByProjection, RejectsDistantDescriptorsAndInconsistentDepth) {
  Rng rng(4);
  const std::vector<Eigen::Vector3d> points = {{0, 0, 2}, {0.5, 0, 3}};
  const std::vector<Descriptor> descriptors = {RandomDescriptor(rng), RandomDescriptor(rng)};
  const FeatureFrame frame = FrameOf(points, descriptors);
  const std::vector<MatchCandidate> candidates = {
      {1, points[0], Flip(descriptors[0], 100)},  // too different
      {2, points[1] * 1.5, descriptors[1]}};      // same ray, 50 % deeper
  const std::vector<int> matched = MatchByProjection(
      frame, KeypointGrid(frame), Eigen::Isometry3d::Identity(), candidates, MatchConfig{});
  EXPECT_EQ(matched[0], -1);
  EXPECT_EQ(matched[1], -1);
}

TEST(MatchDescriptors, RatioTestDropsAmbiguousMatches) {
  Rng rng(5);
  const Descriptor a = RandomDescriptor(rng), b = RandomDescriptor(rng);
  // Query 0 matches train 0 clearly; query 1 has two equally close train descriptors.
  const std::vector<Descriptor> query = {a, b};
  const std::vector<Descriptor> train = {Flip(a, 5), Flip(b, 8), Flip(Flip(b, 8), 0)};
  const auto pairs = MatchDescriptors(query, train, MatchConfig{});
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(0, 0));
}

}  // namespace
}  // namespace strux::slam
