// Tests of strux/slam/tracker.hpp: the local-map search cascade.
#include "strux/slam/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "strux/geometry/random.hpp"
#include "tests/slam/descriptors.hpp"

namespace strux::slam {
namespace {

using testing::Flip;
using testing::RandomDescriptor;

void AddKeypoint(const Eigen::Vector2d& uv, double depth_m, const Descriptor& d, FeatureFrame* f) {
  Keypoint k;
  k.uv = uv;
  k.depth_m = depth_m;
  f->keypoints.push_back(k);
  f->descriptors.push_back(d);
}

/// Repeated texture: each of 40 points (more than min_matches, fewer than twice it) is seen by
/// the second frame at its true pixel with a worn descriptor (20 bits off) and has a look-alike
/// 14 px to its right (outside the narrow radius, inside the wide one) with a closer descriptor
/// (4 bits off). The look-alikes are consistent with a camera turned by 1.5 degrees, so a wide
/// search refines to that wrong pose with every match an inlier.
TEST(Tracker, RepeatedTextureDoesNotPullTheWideSearchOverTheNarrowMatches) {
  Rng rng(7);
  const SensorConfig sensor;
  TrackerConfig config;
  Tracker tracker(config, sensor);
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> descriptors;
  FeatureFrame first;
  for (int row = 0; row < 5; ++row)
    for (int col = 0; col < 8; ++col) {
      const Eigen::Vector2d uv(60.0 + 70.0 * col, 60.0 + 85.0 * row);
      const double z = 2.0 + 0.25 * ((row + col) % 5);
      points.push_back(first.camera.Backproject(uv.x(), uv.y(), z));
      descriptors.push_back(RandomDescriptor(rng));
      AddKeypoint(uv, z, descriptors.back(), &first);
    }
  // 300 keypoints with depth are needed to start the map: pad with far, unmatched ones.
  for (int i = 0; i < 300; ++i)
    AddKeypoint({rng.Uniform(0, 640), rng.Uniform(0, 480)}, 9.0, RandomDescriptor(rng), &first);
  SlamMap map;
  const TrackResult start = tracker.Track(first, 0.0, map);
  ASSERT_TRUE(start.new_keyframe);
  Keyframe kf;
  kf.features = first;
  kf.point_of_keypoint.assign(first.size(), -1);
  const int kf_id = map.AddKeyframe(kf);
  for (size_t i = 0; i < points.size(); ++i)
    map.AddPoint(points[i], descriptors[i], kf_id, static_cast<int>(i));
  tracker.OnKeyframe(kf_id);

  Eigen::Isometry3d T_world_second = Eigen::Isometry3d::Identity();
  T_world_second.translation() = Eigen::Vector3d(0.01, 0.0, 0.005);
  FeatureFrame second;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p_cam = T_world_second.inverse() * points[i];
    const Eigen::Vector2d uv = second.camera.Project(p_cam);
    AddKeypoint(uv, p_cam.z(), Flip(descriptors[i], 20), &second);
    AddKeypoint(uv + Eigen::Vector2d(14.0, 0.0), p_cam.z(), Flip(descriptors[i], 4), &second);
  }
  const TrackResult r = tracker.Track(second, 1.0 / 30.0, map);
  ASSERT_TRUE(r.T_world_camera.has_value());
  EXPECT_EQ(r.state, TrackingState::kOk);
  EXPECT_GE(r.inliers, config.min_inliers);
  const Eigen::Isometry3d error = T_world_second.inverse() * *r.T_world_camera;
  EXPECT_LT(error.translation().norm(), 0.002);
  EXPECT_LT(Eigen::AngleAxisd(error.linear()).angle() * 180.0 / M_PI, 0.1);
  // Every match is a point's true keypoint (the even ones), none a look-alike.
  int look_alikes = 0;
  for (size_t k = 1; k < r.point_of_keypoint.size(); k += 2)
    look_alikes += r.point_of_keypoint[k] >= 0;
  EXPECT_EQ(look_alikes, 0);
}

}  // namespace
}  // namespace strux::slam
