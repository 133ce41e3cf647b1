// Tests of strux/slam/slam_map.hpp: observation bookkeeping, covisibility, plane merging.
#include "strux/slam/slam_map.hpp"

#include <gtest/gtest.h>

namespace strux::slam {
namespace {

Keyframe KeyframeWith(int keypoints) {
  Keyframe kf;
  kf.features.keypoints.resize(static_cast<size_t>(keypoints));
  kf.features.descriptors.resize(static_cast<size_t>(keypoints));
  return kf;
}

TEST(SlamMap, ObservationsAndCovisibilityStayConsistent) {
  SlamMap map;
  const int a = map.AddKeyframe(KeyframeWith(10));
  std::vector<int> points;
  for (int k = 0; k < 10; ++k) points.push_back(map.AddPoint({0, 0, 1.0 + k}, {}, a, k));
  Keyframe b = KeyframeWith(10);
  b.point_of_keypoint.assign(10, -1);
  for (int k = 0; k < 6; ++k) b.point_of_keypoint[static_cast<size_t>(k)] = points[k];
  const int bid = map.AddKeyframe(b);
  EXPECT_EQ(map.points()[static_cast<size_t>(points[0])].observations.size(), 2u);
  const auto covisible = map.CovisibleKeyframes(a, 5);
  ASSERT_EQ(covisible.size(), 1u);
  EXPECT_EQ(covisible[0], std::make_pair(bid, 6));
  EXPECT_TRUE(map.CovisibleKeyframes(a, 7).empty());
  map.ErasePoint(points[0]);
  EXPECT_EQ(map.keyframes()[static_cast<size_t>(bid)].point_of_keypoint[0], -1);
  EXPECT_EQ(map.TrackedPoints(a), 9);
  EXPECT_EQ(map.TrackedPoints(bid), 5);
  EXPECT_EQ(map.GoodPoints(), 9u);
  EXPECT_EQ(map.PointsOf({a, bid}).size(), 9u);
}

TEST(SlamMap, MergedPlaneMovesSightingsAndPoints) {
  SlamMap map;
  Keyframe kf = KeyframeWith(3);
  kf.planes.push_back({7, PlaneKind::kWall, Plane{}, 0.01, 0.01});
  kf.plane_of_keypoint = {7, -1, 7};
  const int id = map.AddKeyframe(kf);
  const int p = map.AddPoint({1, 2, 3}, {}, id, 0);
  map.points()[static_cast<size_t>(p)].plane_id = 7;
  PlaneLandmark& seven = map.PlaneLandmarkOf(7, PlaneKind::kWall);
  seven.initialised = true;
  seven.sightings = 1;
  map.MergePlane(7, 3);
  EXPECT_EQ(map.keyframes()[0].planes[0].plane_id, 3);
  EXPECT_EQ(map.keyframes()[0].plane_of_keypoint, (std::vector<int>{3, -1, 3}));
  EXPECT_EQ(map.points()[static_cast<size_t>(p)].plane_id, 3);
  EXPECT_TRUE(map.planes()[3].initialised);
  EXPECT_EQ(map.planes()[3].sightings, 1);
  EXPECT_FALSE(map.planes()[7].initialised);
}

}  // namespace
}  // namespace strux::slam
