// FloorTracker: the robust floor height of a posed sequence (mode of supported votes, decay).
#include "strux/components/floor_tracker.hpp"

#include <gtest/gtest.h>

#include "strux/geometry/random.hpp"

namespace strux::components {
namespace {

FloorObservation At(double h, double w = 1.0) {
  FloorObservation o;
  o.height_m = h;
  o.weight = w;
  o.normal_world = Eigen::Vector3d::UnitZ();
  o.centroid_world = Eigen::Vector3d(1.0, 2.0, h);
  return o;
}

TEST(FloorTracker, NeedsSeveralFramesBeforeItHasAReference) {
  FloorTracker t;
  t.Update({At(0.0)});
  t.Update({At(0.0)});
  EXPECT_FALSE(t.Reference().has_value());
  t.Update({At(0.0)});
  ASSERT_TRUE(t.Reference().has_value());
  EXPECT_NEAR(*t.Reference(), 0.0, 1e-12);
  ASSERT_TRUE(t.ReferencePlane().has_value());
  EXPECT_NEAR(t.ReferencePlane()->normal.z(), 1.0, 1e-12);
  EXPECT_NEAR(t.ReferencePlane()->SignedDistance(Eigen::Vector3d(5, 5, 0)), 0.0, 1e-12);
}

// A low outlier in one frame, or repeated but small, cannot move the reference; the old
// lowest-floor rule would have taken it.
TEST(FloorTracker, OneLowOutlierDoesNotMoveIt) {
  FloorTracker t;
  Rng rng(7);
  for (int i = 0; i < 50; ++i) {
    std::vector<FloorObservation> obs{At(0.01 * rng.Normal(), 0.9)};
    if (i == 10) obs.push_back(At(-0.35, 0.9));                  // a big false floor, once
    if (i % 7 == 0) obs.push_back(At(-0.25 + 0.005 * i, 0.05));  // small low pieces, often
    t.Update(obs);
  }
  ASSERT_TRUE(t.Reference().has_value());
  EXPECT_NEAR(*t.Reference(), 0.0, 0.01);
}

// The lowest supported mode wins over a stronger one above it (a table that fills the view).
TEST(FloorTracker, TheFloorBelowAStrongTableModeWins) {
  FloorTracker t;
  for (int i = 0; i < 40; ++i) {
    std::vector<FloorObservation> obs{At(0.75, 0.8)};
    if (i % 2 == 0) obs.push_back(At(0.0, 0.3));
    t.Update(obs);
  }
  ASSERT_TRUE(t.Reference().has_value());
  EXPECT_NEAR(*t.Reference(), 0.0, 1e-9);
}

// Slow drift (8 cm over 600 frames) is followed within the drift of the last half-life.
TEST(FloorTracker, FollowsSlowDrift) {
  FloorTracker t;
  for (int i = 0; i < 600; ++i) t.Update({At(0.08 * i / 600.0)});
  ASSERT_TRUE(t.Reference().has_value());
  EXPECT_GT(*t.Reference(), 0.04);  // 0.08 minus the 4 cm of the last 300 frames
  EXPECT_LT(*t.Reference(), 0.085);
}

TEST(FloorTracker, ResetForgetsAndConfigIsValidated) {
  FloorTracker t;
  for (int i = 0; i < 5; ++i) t.Update({At(0.0)});
  ASSERT_TRUE(t.Reference().has_value());
  t.Reset();
  EXPECT_FALSE(t.Reference().has_value());
  FloorTrackerConfig bad;
  bad.bin_m = 0.2;  // > band_m
  EXPECT_THROW(FloorTracker{bad}, std::invalid_argument);
  bad = {};
  bad.min_support_fraction = 0.0;
  EXPECT_THROW(FloorTracker{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace strux::components
