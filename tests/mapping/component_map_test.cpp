// ComponentMap: association of per-frame observations into persistent map components, their
// extents, re-association, temporal evidence, keyframes and configuration.
#include "strux/mapping/component_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <set>
#include <string>

#include "strux/geometry/random.hpp"

namespace strux::mapping {
namespace {

using Eigen::Vector3d;

/// Noise of a synthetic observation: per-point depth noise and a rigid offset of the whole
/// piece along its normal (a pose / depth bias).
struct Noise {
  double point_sigma_m = 0.0;
  double offset_m = 0.0;
  uint64_t seed = 1;
};

/// An observation of the world rectangle corner + [0,1] edge_a + [0,1] edge_b with unit normal
/// `normal` (toward free space): sampled inlier statistics, its fitted plane, convex footprint.
Observation FromRect(SemanticClass label, const Vector3d& corner, const Vector3d& edge_a,
                     const Vector3d& edge_b, const Vector3d& normal, const Noise& noise = {},
                     bool accepted = true) {
  Observation o;
  o.label = label;
  o.accepted = accepted;
  o.sigma_m = 0.01;
  Rng rng(noise.seed);
  const Vector3d shift = noise.offset_m * normal;
  constexpr int kSide = 12;
  for (int i = 0; i < kSide; ++i) {
    for (int j = 0; j < kSide; ++j) {
      const double a = (i + 0.5) / kSide, b = (j + 0.5) / kSide;
      const double e = noise.point_sigma_m * rng.Normal();
      o.stats_world.Add(corner + a * edge_a + b * edge_b + shift + e * normal);
    }
  }
  const auto fit = o.stats_world.Fit();
  o.plane_world =
      fit->plane.normal.dot(normal) >= 0.0 ? fit->plane : Plane{-fit->plane.normal, -fit->plane.d};
  o.footprint_world = {corner + shift, corner + edge_a + shift, corner + edge_a + edge_b + shift,
                       corner + edge_b + shift};
  return o;
}

/// A wall piece on the plane x = `x`, facing `facing` (+1: normal +X, -1: normal -X), spanning
/// y in [y0, y1] and z in [z0, z1].
Observation WallX(double x, double facing, double y0, double y1, const Noise& noise = {},
                  double z0 = 0.0, double z1 = 2.5) {
  return FromRect(SemanticClass::kWall, {x, y0, z0}, {0, y1 - y0, 0}, {0, 0, z1 - z0},
                  {facing, 0, 0}, noise);
}

/// A floor piece at height z over [x0, x1] x [y0, y1].
Observation FloorAt(double z, double x0, double x1, double y0, double y1) {
  return FromRect(SemanticClass::kFloor, {x0, y0, z}, {x1 - x0, 0, 0}, {0, y1 - y0, 0}, {0, 0, 1});
}

FrameObservations Frame(size_t index, std::vector<Observation> obs,
                        const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity()) {
  FrameObservations f;
  f.frame_index = index;
  f.timestamp = 0.1 * static_cast<double>(index);
  f.T_world_camera = T;
  f.observations = std::move(obs);
  return f;
}

/// Camera at `eye` looking at `target` (camera x right, y down, z forward; world up +Z).
Eigen::Isometry3d LookAt(const Vector3d& eye, const Vector3d& target) {
  const Vector3d z = (target - eye).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();
  const Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, y, z;
  T.translation() = eye;
  return T;
}

/// A 32 x 24 coarse depth grid of the plane x = `wall_x` seen from `T` (0 where the ray misses),
/// or of a constant depth when `constant_m` > 0.
VisibilityGrid RenderWall(const Eigen::Isometry3d& T, double wall_x, double constant_m = 0.0) {
  VisibilityGrid g;
  g.width = 32;
  g.height = 24;
  g.fx = g.fy = 20.0;
  g.cx = 15.5;
  g.cy = 11.5;
  g.depth_m.assign(static_cast<size_t>(g.width * g.height), 0.0f);
  for (int v = 0; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      const Vector3d ray_world = T.linear() * Vector3d((u - g.cx) / g.fx, (v - g.cy) / g.fy, 1.0);
      const double t = (wall_x - T.translation().x()) / ray_world.x();
      const double z = constant_m > 0.0 ? constant_m : (t > 0.0 ? t : 0.0);
      g.depth_m[static_cast<size_t>(v * g.width + u)] = static_cast<float>(z);
    }
  }
  return g;
}

ComponentMapConfig NoAutoReassociation() {
  ComponentMapConfig c;
  c.reassociate_every_frames = 0;
  return c;
}

// One wall seen from two far apart positions, each view with its own small offset error: one
// component, its plane refined between the two from the merged statistics, one segment.
TEST(ComponentMap, WallSeenFromTwoPositionsIsOneComponent) {
  ComponentMap map;
  const Observation a = WallX(3.0, -1, -1.0, 1.0, {0.0, +0.012, 1});
  const Observation b = WallX(3.0, -1, 0.5, 2.5, {0.0, -0.008, 2});
  const auto ids_a = map.Update(Frame(0, {a}, LookAt({0, 0, 1}, {3, 0, 1})));
  const auto ids_b = map.Update(Frame(1, {b}, LookAt({0, 3, 1}, {3, 2, 1})));
  ASSERT_EQ(map.components().size(), 1u);
  EXPECT_EQ(ids_a, std::vector<int>{0});
  EXPECT_EQ(ids_b, std::vector<int>{0});
  const MapComponent& c = map.components()[0];
  EXPECT_EQ(c.observations, 2);
  EXPECT_EQ(c.first_frame, 0u);
  EXPECT_EQ(c.last_frame, 1u);
  EXPECT_DOUBLE_EQ(c.stats_world.count, a.stats_world.count + b.stats_world.count);
  // True plane x = 3. The first view alone was 12 mm off; the merged plane sits between the
  // two views where they were seen (the offset step tilts it slightly: compare on the wall,
  // not by d).
  const Vector3d on_wall(3.0, 0.75, 1.25);
  EXPECT_NEAR(std::abs(a.plane_world.SignedDistance(on_wall)), 0.012, 1e-9);
  EXPECT_LT(std::abs(c.plane_world.SignedDistance(on_wall)), 0.005);
  EXPECT_LT(c.plane_world.AngleDeg(Plane{{-1, 0, 0}, 3.0}), 1.0);
  // Wall basis: v is up, u horizontal; the one segment covers y in [-1, 2.5].
  EXPECT_NEAR(c.basis.axis_v.z(), 1.0, 1e-6);
  ASSERT_EQ(c.segments.size(), 1u);
  EXPECT_NEAR(Area(c.segments[0].polygon_plane), 3.5 * 2.5, 0.05);
  EXPECT_EQ(c.segments[0].observations, 2);
}

// The two faces of a 10 cm partition: opposite normals, two components however often seen.
TEST(ComponentMap, PartitionFacesStaySeparate) {
  ComponentMap map;
  for (size_t f = 0; f < 4; ++f) {
    map.Update(Frame(f, {WallX(2.0, -1, 0, 3, {0, 0, f + 1})}));
    map.Update(Frame(f + 10, {WallX(2.1, +1, 0, 3, {0, 0, f + 20})}));
  }
  ASSERT_EQ(map.components().size(), 2u);
  const MapComponent& a = map.components()[0];
  const MapComponent& b = map.components()[1];
  EXPECT_NEAR(a.plane_world.normal.dot(b.plane_world.normal), -1.0, 1e-9);
  EXPECT_EQ(a.observations, 4);
  EXPECT_EQ(b.observations, 4);
  map.Finish();
  EXPECT_EQ(map.components().size(), 2u);
}

// A furniture front 0.4 m in front of a wall, facing the same way: a separate component.
TEST(ComponentMap, ParallelSurfaceInFrontIsSeparate) {
  ComponentMap map;
  map.Update(Frame(0, {WallX(3.0, -1, 0, 3)}));
  map.Update(Frame(1, {WallX(2.6, -1, 0.5, 1.5, {}, 0.0, 1.0)}));
  EXPECT_EQ(map.components().size(), 2u);
}

// The pieces either side of a 0.9 m door are one component with two segments, however many
// views of each piece arrive; one view across the gap joins them.
TEST(ComponentMap, DoorPiecesAreOneComponentWithTwoSegments) {
  ComponentMap map;
  map.Update(Frame(0, {WallX(3.0, -1, -2.0, 0.0), WallX(3.0, -1, 0.9, 3.0)}));
  ASSERT_EQ(map.components().size(), 1u);
  EXPECT_EQ(map.components()[0].observations, 1);  // two pieces, one frame
  EXPECT_EQ(map.components()[0].segments.size(), 2u);
  Rng rng(5);
  for (size_t f = 1; f < 30; ++f) {
    // Partial views of either piece that never cover the door gap y in (0, 0.9).
    const bool left = f % 2 == 0;
    const double y0 = left ? rng.Uniform(-2.0, -1.0) : rng.Uniform(0.9, 1.5);
    const double y1 = left ? rng.Uniform(-0.6, 0.0) : rng.Uniform(2.0, 3.0);
    map.Update(Frame(f, {WallX(3.0, -1, y0, y1, {0.002, 0.0, f})}));
  }
  ASSERT_EQ(map.components().size(), 1u);
  EXPECT_EQ(map.components()[0].segments.size(), 2u);
  EXPECT_EQ(map.components()[0].observations, 30);
  map.Update(Frame(30, {WallX(3.0, -1, -0.5, 1.5)}));  // e.g. the door closed
  ASSERT_EQ(map.components().size(), 1u);
  EXPECT_EQ(map.components()[0].segments.size(), 1u);
}

// A wall first mapped as two components (parts 2 m apart: beyond the extent gap) whose gap is
// later observed: the reassociation merges them, the old id resolves to the survivor and the
// counts are summed.
TEST(ComponentMap, ComponentsThatTurnOutToBeOneAreMerged) {
  ComponentMap map(NoAutoReassociation());
  map.Update(Frame(0, {WallX(3.0, -1, 0.0, 2.0)}));
  map.Update(Frame(1, {WallX(3.0, -1, 4.0, 6.0)}));
  map.Update(Frame(2, {WallX(3.0, -1, 4.5, 5.5)}));
  ASSERT_EQ(map.components().size(), 2u);
  EXPECT_TRUE(map.Reassociate().empty());  // the 2 m gap keeps them apart
  map.Update(Frame(3, {WallX(3.0, -1, 1.5, 3.3)}));
  ASSERT_EQ(map.components().size(), 2u);  // no automatic pass
  const auto merges = map.Reassociate();
  ASSERT_EQ(merges.size(), 1u);
  EXPECT_EQ(merges[0], ComponentMerge(1, 0));
  ASSERT_EQ(map.components().size(), 1u);
  EXPECT_EQ(map.Resolve(1), 0);
  EXPECT_EQ(map.Resolve(0), 0);
  EXPECT_EQ(map.Resolve(7), -1);
  EXPECT_EQ(map.Resolve(-1), -1);
  ASSERT_NE(map.Find(1), nullptr);
  EXPECT_EQ(map.Find(1)->id, 0);
  const MapComponent& c = map.components()[0];
  EXPECT_EQ(c.observations, 4);
  EXPECT_EQ(c.first_frame, 0u);
  EXPECT_EQ(c.last_frame, 3u);
  EXPECT_EQ(c.segments.size(), 2u);  // [0, 3.3] and [4, 6]: 0.7 m apart
  // A later observation of the absorbed part reports the survivor.
  EXPECT_EQ(map.Update(Frame(4, {WallX(3.0, -1, 4.2, 5.0)})), std::vector<int>{0});
}

// The same with the periodic pass: Update reports the merge and already resolved ids.
TEST(ComponentMap, PeriodicReassociationReportsMerges) {
  ComponentMapConfig cfg;
  cfg.reassociate_every_frames = 3;
  ComponentMap map(cfg);
  std::vector<ComponentMerge> merges;
  map.Update(Frame(0, {WallX(3.0, -1, 0.0, 2.0)}), &merges);
  map.Update(Frame(1, {WallX(3.0, -1, 4.0, 6.0)}), &merges);
  EXPECT_TRUE(merges.empty());
  const auto ids = map.Update(Frame(2, {WallX(3.0, -1, 3.2, 4.5)}), &merges);
  ASSERT_EQ(merges.size(), 1u);
  EXPECT_EQ(merges[0], ComponentMerge(1, 0));
  EXPECT_EQ(ids, std::vector<int>{0});
  EXPECT_EQ(map.components().size(), 1u);
}

// Floor pieces 8 m apart: one floor plane, one component (two segments); its basis horizontal.
TEST(ComponentMap, FloorPiecesFarApartAreOneComponent) {
  ComponentMap map;
  map.Update(Frame(0, {FloorAt(0.0, 0, 2, 0, 2)}));
  map.Update(Frame(1, {FloorAt(0.0, 10, 12, 0, 2)}));
  map.Update(Frame(2, {FloorAt(0.0, 5, 6, 7, 8)}));
  ASSERT_EQ(map.components().size(), 1u);
  const MapComponent& c = map.components()[0];
  EXPECT_EQ(c.label, SemanticClass::kFloor);
  EXPECT_EQ(c.segments.size(), 3u);
  EXPECT_NEAR(c.basis.axis_u.z(), 0.0, 1e-9);
  EXPECT_NEAR(c.basis.axis_v.z(), 0.0, 1e-9);
  // A floor 0.5 m higher (a platform) is another plane.
  map.Update(Frame(3, {FloorAt(0.5, 0, 2, 0, 2)}));
  EXPECT_EQ(map.components().size(), 2u);
}

// Two collinear walls of different rooms, 5 m apart along one infinite plane: two components;
// fragments of one wall 1 m apart (behind furniture): one.
TEST(ComponentMap, CollinearWallsFarApartAreTwoComponents) {
  ComponentMap map;
  map.Update(Frame(0, {WallX(3.0, -1, 0.0, 3.0)}));
  map.Update(Frame(1, {WallX(3.0, -1, 8.0, 11.0)}));
  EXPECT_EQ(map.components().size(), 2u);
  map.Update(Frame(2, {WallX(3.0, -1, 4.0, 5.0)}));  // 1 m from the first
  EXPECT_EQ(map.components().size(), 2u);
  EXPECT_EQ(map.components()[0].segments.size(), 2u);
  map.Finish();
  EXPECT_EQ(map.components().size(), 2u);  // still 3 m apart
}

// A cupboard front labelled wall in one frame and rejected (label cabinet) in five: it votes,
// creates nothing, and is dropped from the output.
TEST(ComponentMap, CupboardFrontLabelledWallOnceIsDropped) {
  ComponentMap map;
  const auto front = [](bool accepted) {
    Observation o = WallX(1.5, -1, 0.0, 1.0, {}, 0.0, 1.0);
    o.accepted = accepted;
    if (!accepted) o.label = SemanticClass::kOther;
    return o;
  };
  map.Update(Frame(0, {front(true)}));
  for (size_t f = 1; f <= 5; ++f)
    EXPECT_EQ(map.Update(Frame(f, {front(false)})), std::vector<int>{-1});
  ASSERT_EQ(map.components().size(), 1u);
  EXPECT_EQ(map.components()[0].observations, 1);
  EXPECT_EQ(map.components()[0].other_label_votes, 5);
  EXPECT_FALSE(map.components()[0].valid);
  EXPECT_TRUE(map.ReliableComponents().empty());
}

// The label fraction alone: seen 3 times as wall (enough observations) but 5 times rejected is
// dropped; 3 times as wall and once rejected is kept. Votes count once per frame.
TEST(ComponentMap, LabelFractionFiltersTheOutput) {
  for (const int rejected_frames : {5, 1}) {
    ComponentMap map;
    size_t f = 0;
    for (int i = 0; i < 3; ++i) map.Update(Frame(f++, {WallX(1.5, -1, 0, 1)}));
    for (int i = 0; i < rejected_frames; ++i) {
      Observation r = WallX(1.5, -1, 0, 1);
      r.accepted = false;
      map.Update(Frame(f++, {r, r}));  // two rejected planes, one vote
    }
    ASSERT_EQ(map.components().size(), 1u);
    EXPECT_EQ(map.components()[0].other_label_votes, rejected_frames);
    EXPECT_EQ(map.ReliableComponents().size(), rejected_frames == 5 ? 0u : 1u);
  }
}

// An accepted floor piece on a component labelled wall only votes (and starts its own).
TEST(ComponentMap, AcceptedPieceOfAnotherLabelOnlyVotes) {
  ComponentMap map;
  map.Update(Frame(0, {WallX(3.0, -1, 0, 2)}));
  Observation other = WallX(3.0, -1, 0, 2);
  other.label = SemanticClass::kCeiling;
  const auto ids = map.Update(Frame(1, {other}));
  ASSERT_EQ(map.components().size(), 2u);
  EXPECT_EQ(ids, std::vector<int>{1});
  EXPECT_EQ(map.components()[0].observations, 1);
  EXPECT_EQ(map.components()[0].other_label_votes, 1);
  EXPECT_EQ(map.components()[1].label, SemanticClass::kCeiling);
}

TEST(ComponentMap, ComponentSeenOnceIsDropped) {
  ComponentMap map;
  map.Update(Frame(0, {WallX(3.0, -1, 0, 2), WallX(-2.0, +1, 0, 2)}));
  map.Update(Frame(1, {WallX(3.0, -1, 0, 2)}));
  map.Update(Frame(2, {WallX(3.0, -1, 0, 2)}));
  ASSERT_EQ(map.components().size(), 2u);
  const auto out = map.ReliableComponents();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0);
  EXPECT_FALSE(map.components()[1].valid);  // kept internally
}

// A wall in full view that stops being observed is counted missed and dropped; one hidden
// behind nearer depth (a person, a door leaf) is not; one out of view neither.
TEST(ComponentMap, MissedCountingUsesTheVisibilityGrid) {
  const Eigen::Isometry3d T = LookAt({0, 0, 1}, {3, 0, 1});
  const Observation wall = WallX(3.0, -1, -1.0, 1.0, {}, 0.5, 1.5);
  struct Case {
    const char* name;
    Eigen::Isometry3d pose;
    double constant_depth_m;
    int expected_missed;
  };
  const Case cases[] = {{"in view", T, 0.0, 10},
                        {"occluded", T, 1.0, 0},
                        {"looking away", LookAt({0, 0, 1}, {-3, 0, 1}), 0.0, 0},
                        {"beyond the wall", T, 6.0, 10}};
  for (const Case& c : cases) {
    ComponentMap map;
    size_t f = 0;
    for (int i = 0; i < 3; ++i) {
      FrameObservations fr = Frame(f++, {wall}, T);
      fr.visibility = RenderWall(T, 3.0);
      map.Update(fr);
    }
    ASSERT_EQ(map.ReliableComponents().size(), 1u) << c.name;
    for (int i = 0; i < 10; ++i) {
      FrameObservations fr = Frame(f++, {}, c.pose);
      fr.visibility = RenderWall(c.pose, 3.0, c.constant_depth_m);
      map.Update(fr);
    }
    ASSERT_EQ(map.components().size(), 1u) << c.name;
    EXPECT_EQ(map.components()[0].missed, c.expected_missed) << c.name;
    EXPECT_EQ(map.ReliableComponents().size(), c.expected_missed > 7 ? 0u : 1u) << c.name;
    // Only the view whose depth lies behind the wall saw through it.
    EXPECT_EQ(map.components()[0].seen_through, c.constant_depth_m > 3.5 ? 10 : 0) << c.name;
  }
}

// Views that see through a surface (their depth lies behind it) drop it long before it would
// count as mostly missed: a phantom plane across a room.
TEST(ComponentMap, SeenThroughDropsAPhantomPlane) {
  const Eigen::Isometry3d T = LookAt({0, 0, 1}, {3, 0, 1});
  const Observation wall = WallX(3.0, -1, -1.0, 1.0, {}, 0.5, 1.5);
  for (const int through : {2, 6}) {
    ComponentMap map;
    size_t f = 0;
    for (int i = 0; i < 10; ++i) {
      FrameObservations fr = Frame(f++, {wall}, T);
      fr.visibility = RenderWall(T, 3.0);
      map.Update(fr);
    }
    for (int i = 0; i < through; ++i) {
      FrameObservations fr = Frame(f++, {}, T);
      fr.visibility = RenderWall(T, 3.0, 5.0);  // the room continues behind the "wall"
      map.Update(fr);
    }
    ASSERT_EQ(map.components().size(), 1u);
    EXPECT_EQ(map.components()[0].seen_through, through);
    // 2 / 12 is within max_seen_through_fraction (0.3), 6 / 16 is not; missed (6 / 16) is.
    EXPECT_EQ(map.ReliableComponents().size(), through == 2 ? 1u : 0u) << through;
  }
}

// Frames without a grid never count missed.
TEST(ComponentMap, NoGridNoMissed) {
  ComponentMap map;
  map.Update(Frame(0, {WallX(3.0, -1, 0, 2)}));
  for (size_t f = 1; f < 10; ++f) map.Update(Frame(f, {}));
  EXPECT_EQ(map.components()[0].missed, 0);
}

// Noisy views (2 cm pose offsets, drawn in +/- pairs so that their mean is exactly the truth;
// 5 mm point noise): the plane refined from the merged statistics is far better than a single
// view, and the component's offset sigma is the honest scatter of the views (cm), not the
// least-squares sigma of its points (< 1 mm).
TEST(ComponentMap, PlaneIsRefinedFromStatistics) {
  ComponentMap map;
  Rng rng(11);
  double single_error = 0.0;
  constexpr int kViews = 40;
  const Vector3d on_wall(3.0, 0.5, 1.25);  // the middle of the observed spans
  double offset = 0.0;
  for (int i = 0; i < kViews; ++i) {
    offset = i % 2 == 0 ? 0.02 * rng.Normal() : -offset;
    const double y0 = rng.Uniform(-1.0, 0.0), y1 = rng.Uniform(1.0, 2.0);
    const Observation o = WallX(3.0, -1, y0, y1, {0.005, offset, static_cast<uint64_t>(100 + i)});
    single_error += std::abs(o.plane_world.SignedDistance(on_wall)) / kViews;
    map.Update(Frame(static_cast<size_t>(i), {o}));
  }
  ASSERT_EQ(map.components().size(), 1u);
  const MapComponent& c = map.components()[0];
  EXPECT_GT(single_error, 0.01);
  EXPECT_LT(std::abs(c.plane_world.SignedDistance(on_wall)), 0.15 * single_error);
  EXPECT_NEAR(c.plane_world.normal.x(), -1.0, 1e-3);
  const double sigma = map.OffsetSigma(c.id);
  EXPECT_GT(sigma, 0.012);
  EXPECT_LT(sigma, 0.035);
  // The basis stays on the refined plane and the segment's vertices on it too.
  EXPECT_NEAR(c.plane_world.SignedDistance(c.basis.origin_world), 0.0, 1e-9);
  for (const Eigen::Vector2d& q : c.segments.at(0).polygon_plane) {
    EXPECT_NEAR(c.plane_world.SignedDistance(ToWorld(c.basis, q)), 0.0, 1e-9);
  }
}

// Keyframes: the first frame, then past 0.5 m or 20 deg from the last keyframe; a component
// lists the keyframes current when it was observed.
TEST(ComponentMap, KeyframesFollowCameraMotion) {
  ComponentMap map;
  auto pose = [](double x, double yaw_deg) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Vector3d(x, 0, 0);
    return T;
  };
  const Observation wall = WallX(3.0, -1, 0, 2);
  map.Update(Frame(0, {wall}, pose(0.0, 0)));   // keyframe 0
  map.Update(Frame(1, {}, pose(0.3, 0)));       // 0.3 m: no
  map.Update(Frame(2, {}, pose(0.6, 0)));       // 0.6 m: keyframe 1
  map.Update(Frame(3, {}, pose(0.6, 15)));      // 15 deg: no
  map.Update(Frame(4, {wall}, pose(0.6, 25)));  // 25 deg: keyframe 2
  map.Update(Frame(5, {wall}, pose(0.7, 30)));  // no
  ASSERT_EQ(map.keyframes().size(), 3u);
  EXPECT_EQ(map.keyframes()[0].frame, 0u);
  EXPECT_EQ(map.keyframes()[1].frame, 2u);
  EXPECT_EQ(map.keyframes()[2].frame, 4u);
  EXPECT_NEAR(map.keyframes()[2].T_world_camera.translation().x(), 0.6, 1e-12);
  EXPECT_EQ(map.components()[0].keyframes, (std::vector<int>{0, 2}));
  EXPECT_EQ(map.frames(), 6u);
}

TEST(ComponentMap, UpIsTheRunningMean) {
  ComponentMap map;
  EXPECT_NEAR((map.up_world() - Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  FrameObservations a = Frame(0, {});
  a.up_world = Vector3d(0.1, 0, 1).normalized();
  FrameObservations b = Frame(1, {});
  b.up_world = Vector3d(-0.1, 0, 1).normalized();
  map.Update(a);
  EXPECT_GT(map.up_world().x(), 0.05);
  map.Update(b);
  EXPECT_NEAR(map.up_world().x(), 0.0, 1e-12);
  EXPECT_NEAR(map.up_world().norm(), 1.0, 1e-12);
}

// A long sequence over many walls stays bounded: about 200 components from 40 observations a
// frame, each with a bounded number of segments and vertices. (Its speed is a benchmark's
// business, not a unit test's.)
TEST(ComponentMap, LongSequenceStaysBounded) {
  ComponentMap map;
  Rng rng(21);
  constexpr int kFrames = 2000;
  for (int f = 0; f < kFrames; ++f) {
    std::vector<Observation> obs;
    for (int k = 0; k < 40; ++k) {
      // 25 wall lines per facing direction, 2 m apart, 4 of them in each group, plus floors.
      const int line = static_cast<int>(rng.Below(25));
      const double y0 = 10.0 * rng.Below(4) + rng.Uniform(0, 4);
      const double facing = rng.Below(2) ? 1.0 : -1.0;
      obs.push_back(WallX(2.0 * line + (facing > 0 ? 0.1 : 0.0), facing, y0,
                          y0 + rng.Uniform(0.5, 3), {0.003, 0.01 * rng.Normal(), rng.Next()}));
    }
    map.Update(Frame(static_cast<size_t>(f), std::move(obs)));
  }
  map.Finish();
  EXPECT_GE(map.components().size(), 150u);  // 25 lines x 2 faces x 4 groups = 200 planes
  EXPECT_LE(map.components().size(), 220u);
  for (const MapComponent& c : map.components()) {
    ASSERT_LE(static_cast<int>(c.segments.size()), map.config().segments.max_segments);
    for (const Segment& s : c.segments) ASSERT_LE(s.polygon_plane.size(), 32u);
  }
}

// ---- Configuration ----

/// Collects every field name VisitFields reports, recursing into nested configs.
struct NameCollector {
  std::vector<std::string> names;
  template <typename F>
  void operator()(const char* name, F& field) {
    names.push_back(name);
    if constexpr (HasVisitFields<F>::value) F::VisitFields(field, *this);
  }
};

TEST(ComponentMapConfig, VisitFieldsListsEveryField) {
  ComponentMapConfig c;
  NameCollector v;
  ComponentMapConfig::VisitFields(c, v);
  const std::vector<std::string> expected{"association",
                                          "max_angle_deg",
                                          "min_offset_tol_m",
                                          "offset_sigmas",
                                          "max_offset_tol_m",
                                          "wall_max_gap_m",
                                          "floor_max_gap_m",
                                          "segments",
                                          "segment_merge_gap_m",
                                          "max_vertices",
                                          "max_segments",
                                          "evidence",
                                          "min_observations",
                                          "min_label_fraction",
                                          "max_missed_fraction",
                                          "max_seen_through_fraction",
                                          "min_depth_m",
                                          "max_view_angle_deg",
                                          "occlusion_margin_m",
                                          "occlusion_sigmas",
                                          "min_visible_fraction",
                                          "samples_per_segment",
                                          "keyframe_min_translation_m",
                                          "keyframe_min_rotation_deg",
                                          "reassociate_every_frames"};
  EXPECT_EQ(v.names, expected);
  EXPECT_EQ(std::set<std::string>(v.names.begin(), v.names.end()).size(), v.names.size());
}

TEST(ComponentMapConfig, ValidateRejectsBadValuesNamingTheField) {
  EXPECT_NO_THROW(ComponentMapConfig{}.Validate());
  const auto expect_bad = [](const std::function<void(ComponentMapConfig&)>& edit,
                             const std::string& field) {
    ComponentMapConfig c;
    edit(c);
    try {
      ComponentMap map(c);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_bad([](auto& c) { c.association.max_angle_deg = 0.0; }, "max_angle_deg");
  expect_bad([](auto& c) { c.association.min_offset_tol_m = -0.01; }, "min_offset_tol_m");
  expect_bad([](auto& c) { c.association.max_offset_tol_m = 0.01; }, "max_offset_tol_m");
  expect_bad([](auto& c) { c.association.wall_max_gap_m = -1.0; }, "wall_max_gap_m");
  expect_bad([](auto& c) { c.segments.segment_merge_gap_m = -0.1; }, "segment_merge_gap_m");
  expect_bad([](auto& c) { c.segments.max_vertices = 3; }, "max_vertices");
  expect_bad([](auto& c) { c.segments.max_segments = 0; }, "max_segments");
  expect_bad([](auto& c) { c.evidence.min_observations = 0; }, "min_observations");
  expect_bad([](auto& c) { c.evidence.min_label_fraction = 1.5; }, "min_label_fraction");
  expect_bad([](auto& c) { c.evidence.max_missed_fraction = -0.1; }, "max_missed_fraction");
  expect_bad([](auto& c) { c.evidence.max_view_angle_deg = 90.0; }, "max_view_angle_deg");
  expect_bad([](auto& c) { c.evidence.min_visible_fraction = 0.0; }, "min_visible_fraction");
  expect_bad([](auto& c) { c.evidence.samples_per_segment = 0; }, "samples_per_segment");
  expect_bad([](auto& c) { c.keyframe_min_translation_m = -1.0; }, "keyframe_min_translation_m");
  expect_bad([](auto& c) { c.keyframe_min_rotation_deg = 400.0; }, "keyframe_min_rotation_deg");
  expect_bad([](auto& c) { c.reassociate_every_frames = -2; }, "reassociate_every_frames");
  expect_bad([](auto& c) { c.association.max_angle_deg = std::nan(""); }, "max_angle_deg");
}

}  // namespace
}  // namespace strux::mapping
