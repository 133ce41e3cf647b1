// The steps of the RANSAC estimator (strux/detection/ransac.cpp) one by one, on depth images of
// analytic planes built in code.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <vector>

#include "strux/detection/detector_internal.hpp"
#include "strux/geometry/plane_refit.hpp"
#include "tests/common/analytic_scene.hpp"

namespace strux::detection::internal {
namespace {

/// A small camera: 80 x 60 pixels, f = 60 px (a wide field of view, so that a plane spans a
/// range of depths).
PinholeCamera SmallCamera() {
  PinholeCamera cam;
  cam.fx = cam.fy = 60.0;
  cam.cx = 39.5;
  cam.cy = 29.5;
  cam.width = 80;
  cam.height = 60;
  return cam;
}

/// Down-sampling to every 2nd pixel of SmallCamera (2 px of view at f = 60 px).
PreprocessConfig TwoPixelSampling() {
  PreprocessConfig pre;
  pre.sample_angle_deg = std::atan(2.0 / 60.0) * 180.0 / M_PI;
  return pre;
}

/// Depth (mm) of `plane` (camera frame, canonical) along the ray of pixel (u, v); 0 when the ray
/// misses it.
uint16_t PlaneRaw(const PinholeCamera& cam, const Plane& plane, int u, int v) {
  const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  const double nr = plane.normal.dot(ray);
  if (!(nr < -1e-9)) return 0;
  const double z = -plane.d / nr;
  return z > 0.0 && z < 60.0 ? static_cast<uint16_t>(std::lround(z * 1000.0)) : 0;
}

/// A depth image (mm): pixel (u, v) shows the plane that `plane_of(u, v)` picks (nullptr =
/// invalid pixel).
DepthImage Depth(const PinholeCamera& cam,
                 const std::function<const Plane*(int u, int v)>& plane_of) {
  DepthImage depth;
  depth.depth_scale = 1000.0;
  depth.raw = Image<uint16_t>(cam.width, cam.height, 1, 0);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Plane* p = plane_of(u, v);
      depth.raw.data[static_cast<size_t>(v) * cam.width + u] = p ? PlaneRaw(cam, *p, u, v) : 0;
    }
  }
  return depth;
}

/// The canonical camera-frame plane with normal `n` (any length) at distance `d` (> 0).
Plane PlaneCam(const Eigen::Vector3d& n, double d) { return {n.normalized(), d}; }

/// A floor 1.2 m below the camera, tilted so that the camera looks down onto it.
Plane Floor() { return PlaneCam({0.0, -1.0, -0.35}, 1.2); }
/// A wall facing the camera at 3 m.
Plane Wall() { return PlaneCam({0.2, 0.0, -1.0}, 3.0); }

Eigen::Vector3d PointOf(const RansacScratch& s, int32_t i) { return {s.x[i], s.y[i], s.z[i]}; }

// ---- SamplePoints ----

// Stride, range filter and back-projection: exactly the even pixels with a valid depth inside
// the sensor's range survive, at their back-projected positions, all in the pool.
TEST(RansacSamplePoints, KeepsStridedValidPixelsInRangeBackprojected) {
  const PinholeCamera cam = SmallCamera();
  const Plane near = PlaneCam({0, 0, -1}, 2.0), far = PlaneCam({0, 0, -1}, 7.0);
  DepthImage depth = Depth(cam, [&](int u, int v) -> const Plane* {
    if (v == 10) return nullptr;   // an invalid row
    return u < 40 ? &far : &near;  // the left half beyond 6 m
  });
  depth.raw.data[20 * cam.width + 50] = 65535;  // a saturated pixel on the sampled grid
  PreprocessConfig pre = TwoPixelSampling();
  const SensorConfig sensor;  // 0.3 .. 6 m
  RansacScratch s;
  const RansacGrid grid = SamplePoints(depth, cam, pre, sensor, /*pad=*/2, s);
  EXPECT_EQ(grid.width, 40);
  EXPECT_EQ(grid.height, 30);
  EXPECT_EQ(grid.padded_width(), 44);
  // 20 near columns x 29 rows (row 10 invalid) - the saturated pixel.
  ASSERT_EQ(s.x.size(), 20u * 29u - 1u);
  ASSERT_EQ(s.remaining.size(), s.x.size());
  for (size_t i = 0; i < s.x.size(); ++i) {
    const int u = s.pixel[i] % cam.width, v = s.pixel[i] / cam.width;
    EXPECT_EQ(u % 2, 0);
    EXPECT_EQ(v % 2, 0);
    EXPECT_GE(u, 40);
    EXPECT_NE(v, 10);
    EXPECT_FALSE(u == 50 && v == 20);
    const Eigen::Vector3d p = cam.Backproject(u, v, depth.MetresAt(s.pixel[i]));
    EXPECT_LT((PointOf(s, static_cast<int32_t>(i)) - p).norm(), 1e-5);
    // The padded grid maps back to the point.
    EXPECT_EQ(s.point_of_grid[s.grid_of_point[i]], static_cast<int32_t>(i));
    EXPECT_EQ(s.grid_of_point[i], (v / 2 + 2) * grid.padded_width() + u / 2 + 2);
    EXPECT_EQ(s.remaining[i], static_cast<int32_t>(i));
    EXPECT_EQ(s.stamp[i], -1);
  }
  // A longer range keeps the far half too.
  SensorConfig far_sensor;
  far_sensor.max_depth_m = 8.0;
  SamplePoints(depth, cam, pre, far_sensor, 2, s);
  EXPECT_EQ(s.x.size(), 40u * 29u - 1u);
}

// The Euclidean range filter measures |p|, which exceeds the depth off the optical axis.
TEST(RansacSamplePoints, EuclideanRangeFiltersOnDistance) {
  const PinholeCamera cam = SmallCamera();
  const Plane wall = PlaneCam({0, 0, -1}, 2.0);
  const DepthImage depth = Depth(cam, [&](int, int) { return &wall; });
  PreprocessConfig pre = TwoPixelSampling();
  SensorConfig sensor;
  sensor.max_depth_m = 2.3;
  RansacScratch s;
  SamplePoints(depth, cam, pre, sensor, 1, s);
  const size_t by_depth = s.x.size();
  EXPECT_EQ(by_depth, 40u * 30u);  // every sample has z = 2 m
  pre.euclidean_range = true;
  SamplePoints(depth, cam, pre, sensor, 1, s);
  EXPECT_GT(s.x.size(), 0u);
  EXPECT_LT(s.x.size(), by_depth);
  for (size_t i = 0; i < s.x.size(); ++i) {
    EXPECT_LE(PointOf(s, static_cast<int32_t>(i)).norm(), 2.3 + 1e-4);
  }
}

// The voxel grid keeps one point per occupied voxel: the first in point order.
TEST(RansacSamplePoints, VoxelGridKeepsFirstPointOfEveryVoxel) {
  const PinholeCamera cam = SmallCamera();
  const Plane floor = Floor();
  const DepthImage depth = Depth(cam, [&](int, int) { return &floor; });
  PreprocessConfig pre = TwoPixelSampling();
  RansacScratch s;
  SamplePoints(depth, cam, pre, SensorConfig{}, 1, s);
  const double voxel = 0.25;
  auto key = [&](const Eigen::Vector3d& p) {
    return std::array<long, 3>{static_cast<long>(std::floor(p.x() / voxel)),
                               static_cast<long>(std::floor(p.y() / voxel)),
                               static_cast<long>(std::floor(p.z() / voxel))};
  };
  std::set<std::array<long, 3>> voxels;
  std::vector<int32_t> first_pixels;
  for (size_t i = 0; i < s.x.size(); ++i) {
    if (voxels.insert(key(PointOf(s, static_cast<int32_t>(i)))).second) {
      first_pixels.push_back(s.pixel[i]);
    }
  }
  ASSERT_LT(voxels.size(), s.x.size() / 2);  // the fixture really thins
  pre.voxel_size_m = voxel;
  SamplePoints(depth, cam, pre, SensorConfig{}, 1, s);
  EXPECT_EQ(s.pixel, first_pixels);
  EXPECT_EQ(s.remaining.size(), voxels.size());
  for (size_t i = 0; i < s.x.size(); ++i) {
    EXPECT_EQ(s.point_of_grid[s.grid_of_point[i]], static_cast<int32_t>(i));
  }
}

// ---- RequiredIterations ----

TEST(RansacRequiredIterations, MatchesTheClosedForm) {
  const double log_fail = std::log(1.0 - 0.995);
  // w = 0.5: w^3 = 1/8, k = log(0.005) / log(7/8) = 39.7 -> 40.
  EXPECT_EQ(RequiredIterations(0.5, log_fail), 40);
  // w = 0.9: k = log(0.005) / log(1 - 0.729) = 4.06 -> 5.
  EXPECT_EQ(RequiredIterations(0.9, log_fail), 5);
  EXPECT_EQ(RequiredIterations(1.0, log_fail), 0);
  EXPECT_EQ(RequiredIterations(0.0, log_fail), std::numeric_limits<long>::max());
  // More inliers, fewer draws.
  EXPECT_GT(RequiredIterations(0.2, log_fail), RequiredIterations(0.3, log_fail));
}

// ---- FindBestHypothesis ----

/// The floor in the lower 60% of the image (1.6 to 4.9 m away), a wall above it.
DepthImage FloorAndWall(const PinholeCamera& cam) {
  static const Plane floor = Floor(), wall = Wall();
  return Depth(cam, [&](int, int v) { return v >= 24 ? &floor : &wall; });
}

/// No plane at all: every pixel at a random depth in [1, 5) m.
DepthImage RandomDepths(const PinholeCamera& cam) {
  DepthImage depth;
  depth.raw = Image<uint16_t>(cam.width, cam.height, 1, 0);
  Rng rng(5);
  for (auto& r : depth.raw.data) r = static_cast<uint16_t>(1000 + rng.Below(4000));
  return depth;
}

TEST(RansacFindBestHypothesis, FindsTheLargestPlane) {
  const PinholeCamera cam = SmallCamera();
  const DepthImage depth = FloorAndWall(cam);
  RansacConfig cfg;
  cfg.min_inliers = 100;
  for (const int local : {0, 20}) {
    cfg.local_sampling_radius = local;
    RansacScratch s;
    const RansacGrid grid =
        SamplePoints(depth, cam, TwoPixelSampling(), SensorConfig{}, cfg.connectivity_radius, s);
    Rng rng(42);
    const auto h = FindBestHypothesis(cfg, grid, rng, s);
    ASSERT_TRUE(h.has_value()) << "local " << local;
    const Plane found{h->normal.cast<double>(), static_cast<double>(h->d)};
    const Plane canonical = found.OrientedToward(Eigen::Vector3d::Zero());
    EXPECT_LT(canonical.AngleDeg(Floor()), 2.0) << "local " << local;
    EXPECT_NEAR(canonical.d, Floor().d, 0.03) << "local " << local;
    EXPECT_EQ(h->subset_size, std::min<int>(cfg.score_sample_size, s.remaining.size()));
    // The floor holds 60% of the samples.
    EXPECT_NEAR(static_cast<double>(h->subset_inliers) / h->subset_size, 0.6, 0.06);
    // The same seed draws the same hypothesis.
    Rng again(42);
    const auto h2 = FindBestHypothesis(cfg, grid, again, s);
    ASSERT_TRUE(h2.has_value());
    EXPECT_EQ(h2->normal, h->normal);
    EXPECT_EQ(h2->subset_inliers, h->subset_inliers);
  }
}

TEST(RansacFindBestHypothesis, NothingWhenThePoolOrTheBestPlaneIsTooSmall) {
  const PinholeCamera cam = SmallCamera();
  RansacConfig cfg;
  Rng rng(1);
  {
    RansacScratch s;
    const RansacGrid grid = SamplePoints(FloorAndWall(cam), cam, TwoPixelSampling(), SensorConfig{},
                                         cfg.connectivity_radius, s);
    const int npts = static_cast<int>(s.remaining.size());
    // The floor (60% of the pool) reaches half of a minimum of the whole pool...
    cfg.min_inliers = npts;
    EXPECT_TRUE(FindBestHypothesis(cfg, grid, rng, s).has_value());
    // ... but no plane can be found in a pool smaller than the minimum.
    cfg.min_inliers = npts + 1;
    EXPECT_FALSE(FindBestHypothesis(cfg, grid, rng, s).has_value());
  }
  // Without a plane, the best hypothesis holds a few percent of the pool: below half of a
  // minimum of the whole pool, though large enough for a minimum of 3 points.
  RansacScratch s;
  const RansacGrid grid = SamplePoints(RandomDepths(cam), cam, TwoPixelSampling(), SensorConfig{},
                                       cfg.connectivity_radius, s);
  cfg.min_inliers = static_cast<int>(s.remaining.size());
  EXPECT_FALSE(FindBestHypothesis(cfg, grid, rng, s).has_value());
  cfg.min_inliers = 3;
  const auto h = FindBestHypothesis(cfg, grid, rng, s);
  ASSERT_TRUE(h.has_value());
  EXPECT_LT(static_cast<double>(h->subset_inliers) / h->subset_size, 0.2);
}

// ---- RefineAndCollect ----

TEST(RansacRefineAndCollect, RefitRecoversThePlaneAndAllItsInliers) {
  const PinholeCamera cam = SmallCamera();
  const Plane floor = Floor();
  const DepthImage depth = Depth(cam, [&](int, int) { return &floor; });
  RansacScratch s;
  RansacConfig cfg;
  SamplePoints(depth, cam, TwoPixelSampling(), SensorConfig{}, cfg.connectivity_radius, s);
  const size_t npts = s.remaining.size();
  // A hypothesis tilted by 1 deg about an axis through the floor's centre: its far points lie
  // beyond the 2 cm threshold.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < npts; ++i) centre += PointOf(s, static_cast<int32_t>(i));
  centre /= static_cast<double>(npts);
  const Eigen::Vector3d axis = floor.normal.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(1.0 * M_PI / 180.0, axis) * floor.normal;
  const Plane start = Plane::FromPointNormal(centre, tilted);
  size_t start_inliers = 0;
  for (size_t i = 0; i < npts; ++i) {
    start_inliers += std::abs(start.SignedDistance(PointOf(s, static_cast<int32_t>(i)))) <
                     cfg.distance_threshold_m;
  }
  ASSERT_LT(start_inliers, npts * 9 / 10);
  ASSERT_GT(start_inliers, npts / 4);
  RansacHypothesis h;
  h.normal = start.normal.cast<float>();
  h.d = static_cast<float>(start.d);
  const Plane refined = RefineAndCollect(h, cfg, s);
  EXPECT_LT(refined.AngleDeg(floor), 0.05);
  EXPECT_NEAR(refined.d, floor.d, 0.002);
  EXPECT_EQ(s.inliers.size(), npts);
  EXPECT_TRUE(std::is_sorted(s.inliers.begin(), s.inliers.end()));
}

/// Noisy floor points y = 1.2 m (sigma 8 mm, constant) on a 40 x 60 grid from 1 to 5.7 m ahead,
/// all of them in the pool.
RansacScratch NoisyFloorPool() {
  RansacScratch s;
  Rng rng(3);
  for (int k = 0; k < 60; ++k) {
    for (int j = 0; j < 40; ++j) {
      s.x.push_back(static_cast<float>(-1.6 + 0.08 * j));
      s.y.push_back(static_cast<float>(1.2 + 0.008 * rng.Normal()));
      s.z.push_back(static_cast<float>(1.0 + 0.08 * k));
    }
  }
  s.remaining.resize(s.x.size());
  for (size_t i = 0; i < s.x.size(); ++i) s.remaining[i] = static_cast<int32_t>(i);
  s.rx = s.x;
  s.ry = s.y;
  s.rz = s.z;
  return s;
}

// One least-squares refit of a tilted hypothesis on noisy points stays tilted: the threshold
// truncates the noise asymmetrically, toward the hypothesis. Repeated refits (each on the
// inliers of the last) converge onto the plane and collect all its inliers.
TEST(RansacRefineAndCollect, RepeatedRefitsUndoTheTruncationBias) {
  RansacScratch s = NoisyFloorPool();
  const Plane floor = PlaneCam({0, -1, 0}, 1.2);
  size_t truth_inliers = 0;
  for (size_t i = 0; i < s.x.size(); ++i) {
    truth_inliers += std::abs(floor.SignedDistance(PointOf(s, static_cast<int32_t>(i)))) < 0.02;
  }
  const Eigen::Vector3d tilted =
      Eigen::AngleAxisd(1.5 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * floor.normal;
  const Plane start = Plane::FromPointNormal({0.0, 1.2, 3.4}, tilted);
  RansacHypothesis h;
  h.normal = start.normal.cast<float>();
  h.d = static_cast<float>(start.d);
  RansacConfig cfg;
  cfg.max_refits = 1;
  const Plane once = RefineAndCollect(h, cfg, s);
  const size_t once_inliers = s.inliers.size();
  EXPECT_GT(once.AngleDeg(floor), 0.2);
  EXPECT_LT(once_inliers, truth_inliers * 95 / 100);
  cfg.max_refits = 3;
  const Plane repeated = RefineAndCollect(h, cfg, s);
  EXPECT_LT(repeated.AngleDeg(floor), 0.05);
  EXPECT_NEAR(repeated.d, floor.d, 0.002);
  EXPECT_GE(s.inliers.size(), truth_inliers * 99 / 100);
}

// ---- SplitConnected ----

TEST(RansacSplitConnected, SplitsAtImageGapsAndDepthStepsAndReturnsFragments) {
  const PinholeCamera cam = SmallCamera();
  const Plane wall = PlaneCam({0, 0, -1}, 2.0), behind = PlaneCam({0, 0, -1}, 2.5);
  // Left block (u < 30) and right block (u >= 34) of the wall, separated by invalid columns; the
  // right block's lower part (v >= 40) is 0.5 m behind (adjacent in the image, not in 3D); a
  // 4 x 4-pixel island (2 x 2 samples) of the wall at the top right, ringed by invalid pixels.
  const DepthImage depth = Depth(cam, [&](int u, int v) -> const Plane* {
    if (u >= 70 && u < 74 && v >= 2 && v < 6) return &wall;  // island
    if (u >= 68 && v < 8) return nullptr;                    // its ring
    if (u >= 30 && u < 34) return nullptr;                   // the gap
    return u >= 34 && v >= 40 ? &behind : &wall;
  });
  RansacScratch s;
  RansacConfig cfg;
  cfg.min_inliers = 20;
  const RansacGrid grid =
      SamplePoints(depth, cam, TwoPixelSampling(), SensorConfig{}, cfg.connectivity_radius, s);
  // Every point is an inlier of this round (as if one plane had claimed them all).
  const int round = 3;
  s.inliers = s.remaining;
  for (const int32_t i : s.inliers) s.stamp[i] = round;
  const ConnectedPieces pieces = SplitConnected(cfg, grid, round, s);
  ASSERT_EQ(pieces.kept.size(), 3u);
  EXPECT_EQ(pieces.fragments.size(), 4u);  // the island: 2 x 2 samples
  size_t total = pieces.fragments.size();
  auto region = [&](int32_t i) {
    const int u = s.pixel[i] % cam.width, v = s.pixel[i] / cam.width;
    if (u >= 68 && v < 8) return 3;
    if (u < 30) return 0;
    return v >= 40 ? 2 : 1;
  };
  std::set<int> regions;
  for (const auto& piece : pieces.kept) {
    ASSERT_FALSE(piece.empty());
    EXPECT_TRUE(std::is_sorted(piece.begin(), piece.end()));
    const int r = region(piece.front());
    for (const int32_t i : piece) ASSERT_EQ(region(i), r);
    regions.insert(r);
    total += piece.size();
  }
  EXPECT_EQ(regions, (std::set<int>{0, 1, 2}));
  for (const int32_t i : pieces.fragments) EXPECT_EQ(region(i), 3);
  EXPECT_EQ(total, s.inliers.size());
  // A wider gap tolerance joins across the depth step (0.5 m), not across the image gap.
  cfg.connectivity_max_gap_m = 0.6;
  for (const int32_t i : s.inliers) s.stamp[i] = round + 1;  // a new round: nothing visited
  EXPECT_EQ(SplitConnected(cfg, grid, round + 1, s).kept.size(), 2u);
}

// ---- DetectRansac: the pieces of one round ----

// A floor seen in two pieces, a near one and a small far one, in one RANSAC round: with
// pieces_share_plane both are reported on the plane of the whole round (one plane), which puts
// the far piece closer to the truth than its own fit over several noise draws.
TEST(RansacPieces, ShareThePlaneOfTheirRound) {
  using V = Eigen::Vector3d;
  strux::testing::Scene scene;
  scene.rects.push_back({V(2.2, 2.0, 0.0), V::UnitX(), V::UnitY(), 0.7, 0.9, 2});
  scene.rects.push_back({V(4.6, 2.0, 0.0), V::UnitX(), V::UnitY(), 0.4, 0.5, 2});
  const PinholeCamera cam;
  const Eigen::Isometry3d T = strux::testing::LookAt({0.6, 2.0, 1.6}, {3.5, 2.0, 0.0});
  const Plane truth =
      scene.rects[0].PlaneWorld().Transformed(T.inverse()).OrientedToward(Eigen::Vector3d::Zero());
  PlaneDetectorConfig shared_cfg;
  shared_cfg.method = Method::kRansac;
  PlaneDetectorConfig own_cfg = shared_cfg;
  own_cfg.ransac.pieces_share_plane = false;
  PlaneDetector shared(shared_cfg), own(own_cfg);
  // The far piece's error: angle (deg) + offset (cm).
  auto far_error = [&](const PlaneDetectionResult& res, const strux::testing::Rendered& frame) {
    std::vector<const DetectedPlane*> floor;
    for (const auto& p : res.planes) {
      if (p.plane_cam.AngleDeg(truth) < 3.0 && std::abs(p.plane_cam.d - truth.d) < 0.05) {
        floor.push_back(&p);
      }
    }
    EXPECT_EQ(floor.size(), 2u);
    if (floor.size() != 2) return 10.0;
    const DetectedPlane* far =
        frame.rect_index[floor[0]->inlier_pixels[0]] == 1 ? floor[0] : floor[1];
    return far->plane_cam.AngleDeg(truth) + 100.0 * std::abs(far->plane_cam.d - truth.d);
  };
  double err_shared = 0.0, err_own = 0.0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const auto frame = strux::testing::Render(scene, cam, T, /*noise=*/true, seed);
    const auto res = shared.Detect(frame.depth, cam);
    ASSERT_EQ(res.planes.size(), 2u);
    EXPECT_EQ(res.planes[0].plane_cam.normal, res.planes[1].plane_cam.normal);
    EXPECT_EQ(res.planes[0].plane_cam.d, res.planes[1].plane_cam.d);
    err_shared += far_error(res, frame);
    const auto res_own = own.Detect(frame.depth, cam);
    ASSERT_EQ(res_own.planes.size(), 2u);
    EXPECT_NE(res_own.planes[0].plane_cam.d, res_own.planes[1].plane_cam.d);
    err_own += far_error(res_own, frame);
  }
  std::printf("far floor piece error (deg + cm, 4 draws): shared %.3f, own %.3f\n", err_shared,
              err_own);
  EXPECT_LT(err_shared, err_own);
}

// ---- FitPlane and EmitPlane ----

/// Points of the floor y = 1.2 (camera frame) from 0.6 to 6 m; the ones beyond 4 m lie 3 cm
/// above it (a bias the size of their noise sigma(z), ~40x that of the near points).
RansacScratch BiasedFloorPoints() {
  RansacScratch s;
  for (int k = 0; k < 40; ++k) {
    const float z = 0.6f + 0.135f * static_cast<float>(k);
    for (int j = 0; j < 15; ++j) {
      const float x = -1.0f + 0.14f * static_cast<float>(j);
      s.x.push_back(x);
      s.y.push_back(z > 4.0f ? 1.17f : 1.2f);
      s.z.push_back(z);
      s.pixel.push_back(k * 100 + j);
    }
  }
  return s;
}

std::vector<int32_t> AllPoints(const RansacScratch& s) {
  std::vector<int32_t> all(s.x.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int32_t>(i);
  return all;
}

TEST(RansacFitPlane, WeightedRefitDiscountsTheNoisyFarPoints) {
  const RansacScratch s = BiasedFloorPoints();
  const std::vector<int32_t> members = AllPoints(s);
  const Plane truth = PlaneCam({0, -1, 0}, 1.2);
  RansacConfig cfg;
  const SensorConfig sensor;
  cfg.weighted_refit = false;
  const auto plain = FitPlane(members, cfg, sensor, s);
  cfg.weighted_refit = true;
  const auto weighted = FitPlane(members, cfg, sensor, s);
  ASSERT_TRUE(plain && weighted);
  // Unweighted: the least-squares plane; weighted: far closer to the truth.
  PlaneStats stats;
  for (const int32_t i : members) stats.Add(PointOf(s, i));
  EXPECT_LT(plain->AngleDeg(stats.Fit()->plane), 1e-9);
  EXPECT_GT(plain->AngleDeg(truth), 0.2);
  EXPECT_LT(weighted->AngleDeg(truth), plain->AngleDeg(truth) / 5.0);
  EXPECT_GT(weighted->d, 0.0);
  EXPECT_NEAR(weighted->normal.norm(), 1.0, 1e-12);
  // Fewer than three points: nothing.
  EXPECT_FALSE(FitPlane({0, 1}, cfg, sensor, s).has_value());
}

TEST(RansacEmitPlane, ReportsTheMembersOnTheGivenPlane) {
  const RansacScratch s = BiasedFloorPoints();
  const std::vector<int32_t> members = AllPoints(s);
  const Plane truth = PlaneCam({0, -1, 0}, 1.2);
  const auto dp = EmitPlane(members, truth, s);
  ASSERT_TRUE(dp.has_value());
  EXPECT_EQ(dp->plane_cam.normal, truth.normal);
  EXPECT_EQ(dp->plane_cam.d, truth.d);
  // Support: all members, unweighted; the RMSE is against the given plane: 3 cm on the 14 of 40
  // rows beyond 4 m.
  EXPECT_DOUBLE_EQ(dp->stats.count, static_cast<double>(members.size()));
  ASSERT_EQ(dp->inlier_pixels.size(), members.size());
  EXPECT_EQ(dp->inlier_pixels[7], s.pixel[7]);
  EXPECT_NEAR(dp->rmse_m, 0.03 * std::sqrt(14.0 / 40.0), 1e-6);
  EXPECT_NEAR(dp->centroid_cam.y(), 1.2 - 0.03 * 14.0 / 40.0, 1e-6);
  // Extent along z: sqrt(12 var) of 40 rows 0.135 m apart = 0.135 sqrt(40^2 - 1).
  EXPECT_NEAR(dp->extent_m.x(), 0.135 * std::sqrt(1599.0), 0.01);
  EXPECT_FALSE(EmitPlane({0, 1}, truth, s).has_value());
}

}  // namespace
}  // namespace strux::detection::internal
