#include "strux/detection/plane_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/common/analytic_scene.hpp"
#include "tests/common/redkitchen.hpp"

namespace strux::detection {
namespace {

using strux::testing::AddBox;
using strux::testing::BoxRoom;
using strux::testing::LookAt;
using strux::testing::Render;
using strux::testing::Scene;

PlaneDetectorConfig ConfigFor(Method m) {
  PlaneDetectorConfig c;
  c.method = m;
  return c;
}

/// The canonical camera-frame plane of rect `r` seen from T_world_camera.
Plane RectPlaneCam(const Scene& scene, size_t r, const Eigen::Isometry3d& T_world_camera) {
  return scene.rects[r]
      .PlaneWorld()
      .Transformed(T_world_camera.inverse())
      .OrientedToward(Eigen::Vector3d::Zero());
}

/// Index of the detected plane matching `truth` within the tolerances, or -1.
int FindPlane(const PlaneDetectionResult& res, const Plane& truth, double angle_deg,
              double offset_m) {
  int best = -1;
  for (size_t i = 0; i < res.planes.size(); ++i) {
    const Plane& p = res.planes[i].plane_cam;
    if (p.AngleDeg(truth) < angle_deg && std::abs(p.d - truth.d) < offset_m) {
      if (best < 0 || res.planes[i].inlier_pixels.size() > res.planes[best].inlier_pixels.size()) {
        best = static_cast<int>(i);
      }
    }
  }
  return best;
}

class AnalyticRoom : public ::testing::TestWithParam<Method> {};

// Inside a 4 x 3.5 x 2.6 m box room, from four poses with Kinect noise: the floor and every
// visible wall (>= 4% of the pixels) are found with normal error < 1 deg and offset error
// < 1 cm, and every large detected plane (>= 2% of the sampled pixels) is one of the room's.
TEST_P(AnalyticRoom, FindsFloorAndVisibleWallsWithoutSpuriousPlanes) {
  const double sx = 4.0, sy = 3.5;
  const Scene scene = BoxRoom(sx, sy, 2.6);
  const PinholeCamera cam;
  PlaneDetector detector(ConfigFor(GetParam()));
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> poses = {
      {{1.0, 1.0, 1.4}, {sx - 0.5, sy - 0.8, 0.6}},
      {{sx / 2, sy / 2, 1.6}, {0.2, sy - 0.5, 0.3}},
      {{sx - 1.0, 0.8, 1.2}, {1.0, sy / 2, 0.9}},
      {{sx - 0.8, sy - 0.8, 1.5}, {0.3, 0.3, 0.5}},
  };
  uint32_t seed = 7;
  for (const auto& [eye, target] : poses) {
    const Eigen::Isometry3d T = LookAt(eye, target);
    const auto frame = Render(scene, cam, T, /*noise=*/true, seed++);
    const PlaneDetectionResult res = detector.Detect(frame.depth, cam);
    ASSERT_EQ(res.width, cam.width);
    std::vector<size_t> pixels_of_rect(scene.rects.size(), 0);
    for (const int r : frame.rect_index) {
      if (r >= 0) ++pixels_of_rect[r];
    }
    for (size_t r = 0; r < scene.rects.size(); ++r) {
      if (scene.rects[r].label == 22) continue;  // ceiling: not required
      if (pixels_of_rect[r] < 0.04 * cam.width * cam.height) continue;
      const Plane truth = RectPlaneCam(scene, r, T);
      EXPECT_GE(FindPlane(res, truth, 1.0, 0.01), 0)
          << "rect " << r << " (label " << scene.rects[r].label << ") from eye " << eye.transpose()
          << " not found";
    }
    const int stride = res.stride_px;
    const size_t sampled = cam.width * cam.height / (stride * stride);
    for (const auto& p : res.planes) {
      if (p.inlier_pixels.size() < 0.02 * sampled) continue;
      bool known = false;
      for (size_t r = 0; r < scene.rects.size() && !known; ++r) {
        const Plane truth = RectPlaneCam(scene, r, T);
        known = p.plane_cam.AngleDeg(truth) < 2.0 && std::abs(p.plane_cam.d - truth.d) < 0.02;
      }
      EXPECT_TRUE(known) << "spurious plane with " << p.inlier_pixels.size()
                         << " inliers, n = " << p.plane_cam.normal.transpose()
                         << " d = " << p.plane_cam.d;
    }
  }
}

// A table box with its top at 0.75 m yields a plane separate from the floor.
TEST_P(AnalyticRoom, TableTopIsSeparateFromFloor) {
  Scene scene = BoxRoom();
  AddBox(scene, {1.8, 1.4, 0.0}, {3.2, 2.4, 0.75}, 7);
  const size_t table_top = 6;  // AddBox pushes the top first
  const PinholeCamera cam;
  const Eigen::Isometry3d T = LookAt({0.6, 0.5, 1.6}, {2.6, 2.0, 0.3});
  const auto frame = Render(scene, cam, T, true, 11);
  PlaneDetector detector(ConfigFor(GetParam()));
  const PlaneDetectionResult res = detector.Detect(frame.depth, cam);
  const int floor = FindPlane(res, RectPlaneCam(scene, 0, T), 1.0, 0.01);
  const int table = FindPlane(res, RectPlaneCam(scene, table_top, T), 1.0, 0.01);
  ASSERT_GE(floor, 0);
  ASSERT_GE(table, 0);
  EXPECT_NE(floor, table);
  // The floor plane holds no table-top pixel.
  size_t table_pixels_in_floor = 0;
  for (const int32_t i : res.planes[floor].inlier_pixels) {
    table_pixels_in_floor += frame.rect_index[i] == static_cast<int>(table_top);
  }
  EXPECT_EQ(table_pixels_in_floor, 0u);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, AnalyticRoom,
                         ::testing::Values(Method::kOrganized, Method::kRansac),
                         [](const auto& info) { return ToString(info.param); });

// Results are canonical (d > 0), sorted largest first, ids equal indices, inliers in range.
TEST(PlaneDetector, ResultInvariants) {
  const Scene scene = BoxRoom();
  const PinholeCamera cam;
  const auto frame = Render(scene, cam, LookAt({1.0, 1.0, 1.4}, {4.5, 3.2, 0.6}), true, 3);
  for (const Method m : {Method::kOrganized, Method::kRansac}) {
    PlaneDetector detector(ConfigFor(m));
    const auto res = detector.Detect(frame.depth, cam);
    ASSERT_FALSE(res.planes.empty());
    for (size_t i = 0; i < res.planes.size(); ++i) {
      const auto& p = res.planes[i];
      EXPECT_EQ(p.id, static_cast<int>(i));
      EXPECT_GT(p.plane_cam.d, 0.0);
      EXPECT_NEAR(p.plane_cam.normal.norm(), 1.0, 1e-9);
      EXPECT_NEAR(p.stats.count, static_cast<double>(p.inlier_pixels.size()), 0.5);
      if (i > 0) {
        EXPECT_LE(p.inlier_pixels.size(), res.planes[i - 1].inlier_pixels.size());
      }
      for (const int32_t px : p.inlier_pixels) {
        ASSERT_GE(px, 0);
        ASSERT_LT(px, cam.width * cam.height);
        ASSERT_TRUE(DepthImage::IsValid(frame.depth.raw.data[px]));
      }
    }
    // Deterministic: the same input gives the same planes.
    const auto again = detector.Detect(frame.depth, cam);
    ASSERT_EQ(again.planes.size(), res.planes.size());
    for (size_t i = 0; i < res.planes.size(); ++i) {
      EXPECT_EQ(again.planes[i].inlier_pixels, res.planes[i].inlier_pixels);
    }
  }
}

// Two coplanar floor patches with a gap of empty space between them: the RANSAC connectivity
// split reports two planes; without the split they come out as one.
TEST(RansacSplit, SeparatesDisconnectedCoplanarPatches) {
  using V = Eigen::Vector3d;
  Scene scene;
  scene.rects.push_back({V(1.0, 2.0, 0.0), V::UnitX(), V::UnitY(), 0.6, 0.8, 2});
  scene.rects.push_back({V(3.0, 2.0, 0.0), V::UnitX(), V::UnitY(), 0.6, 0.8, 2});
  const PinholeCamera cam;
  const Eigen::Isometry3d T = LookAt({2.0, 2.0, 2.5}, {2.0, 2.01, 0.0});
  const auto frame = Render(scene, cam, T, true, 5);
  const Plane truth = RectPlaneCam(scene, 0, T);

  PlaneDetectorConfig cfg = ConfigFor(Method::kRansac);
  PlaneDetector split(cfg);
  const auto res = split.Detect(frame.depth, cam);
  int matching = 0;
  for (const auto& p : res.planes) {
    if (p.plane_cam.AngleDeg(truth) < 1.0 && std::abs(p.plane_cam.d - truth.d) < 0.01) {
      ++matching;
      // Each piece lies on one patch only.
      const int first = frame.rect_index[p.inlier_pixels.front()];
      for (const int32_t px : p.inlier_pixels) ASSERT_EQ(frame.rect_index[px], first);
    }
  }
  EXPECT_EQ(matching, 2);

  cfg.ransac.split_connected = false;
  PlaneDetector joined(cfg);
  const auto res2 = joined.Detect(frame.depth, cam);
  ASSERT_FALSE(res2.planes.empty());
  EXPECT_LT(res2.planes[0].plane_cam.AngleDeg(truth), 1.0);
  bool has0 = false, has1 = false;
  for (const int32_t px : res2.planes[0].inlier_pixels) {
    has0 |= frame.rect_index[px] == 0;
    has1 |= frame.rect_index[px] == 1;
  }
  EXPECT_TRUE(has0 && has1);
}

TEST(PlaneDetector, AllInvalidDepthGivesEmptyResult) {
  const PinholeCamera cam;
  for (const uint16_t fill : {uint16_t{0}, uint16_t{65535}}) {
    DepthImage depth;
    depth.raw = Image<uint16_t>(cam.width, cam.height, 1, fill);
    for (const Method m : {Method::kOrganized, Method::kRansac}) {
      PlaneDetector detector(ConfigFor(m));
      PlaneDetectionResult res;
      ASSERT_NO_THROW(res = detector.Detect(depth, cam));
      EXPECT_TRUE(res.planes.empty());
      EXPECT_EQ(res.width, cam.width);
      EXPECT_EQ(res.height, cam.height);
    }
  }
}

TEST(PlaneDetector, DepthOutsideRangeIsIgnored) {
  const Scene scene = BoxRoom();
  const PinholeCamera cam;
  const auto frame = Render(scene, cam, LookAt({1.0, 1.0, 1.4}, {4.5, 3.2, 0.6}), true, 3);
  SensorConfig sensor;
  sensor.max_depth_m = 0.5;  // the whole room is farther away
  for (const Method m : {Method::kOrganized, Method::kRansac}) {
    PlaneDetector detector(ConfigFor(m), sensor);
    EXPECT_TRUE(detector.Detect(frame.depth, cam).planes.empty()) << ToString(m);
  }
}

// The optional preprocessing variants: voxel-grid down-sampling (RANSAC) still recovers the
// floor, and the Euclidean range filter drops everything beyond its limit.
TEST(PlaneDetector, VoxelGridAndEuclideanRangeOptions) {
  const Scene scene = BoxRoom(4.0, 3.5, 2.6);
  const PinholeCamera cam;
  const Eigen::Isometry3d T = LookAt({1.0, 1.0, 1.4}, {3.5, 2.7, 0.6});
  const auto frame = Render(scene, cam, T, true, 9);
  PlaneDetectorConfig cfg = ConfigFor(Method::kRansac);
  cfg.preprocess.voxel_size_m = 0.04;
  cfg.ransac.min_inliers = 100;
  PlaneDetector voxel(cfg);
  const auto res = voxel.Detect(frame.depth, cam);
  const int floor = FindPlane(res, RectPlaneCam(scene, 0, T), 1.0, 0.01);
  ASSERT_GE(floor, 0);
  // Fewer points than the plain stride-2 grid: the voxel grid thinned the cloud.
  PlaneDetector plain(ConfigFor(Method::kRansac));
  const auto res_plain = plain.Detect(frame.depth, cam);
  const int floor_plain = FindPlane(res_plain, RectPlaneCam(scene, 0, T), 1.0, 0.01);
  ASSERT_GE(floor_plain, 0);
  EXPECT_LT(res.planes[floor].inlier_pixels.size(),
            res_plain.planes[floor_plain].inlier_pixels.size());

  for (const Method m : {Method::kOrganized, Method::kRansac}) {
    PlaneDetectorConfig near = ConfigFor(m);
    near.preprocess.euclidean_range = true;
    SensorConfig sensor;
    sensor.max_depth_m = 2.5;
    PlaneDetector detector(near, sensor);
    for (const auto& p : detector.Detect(frame.depth, cam).planes) {
      for (const int32_t px : p.inlier_pixels) {
        const double z = frame.depth.MetresAt(px);
        ASSERT_LE(cam.Backproject(px % cam.width, px / cam.width, z).norm(), 2.5 + 1e-3);
      }
    }
  }
}

TEST(PlaneDetector, MismatchedCameraThrows) {
  PinholeCamera cam;
  DepthImage depth;
  depth.raw = Image<uint16_t>(320, 240, 1, 1000);
  PlaneDetector detector;
  EXPECT_THROW(detector.Detect(depth, cam), std::invalid_argument);
  cam = cam.Scaled(320, 240);
  EXPECT_NO_THROW(detector.Detect(depth, cam));
}

TEST(PlaneDetectorConfig, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(PlaneDetectorConfig{}.Validate());
  EXPECT_NO_THROW(PlaneDetector{});
  auto expect_bad = [](auto mutate) {
    PlaneDetectorConfig c;
    mutate(c);
    EXPECT_THROW(c.Validate(), std::invalid_argument);
    EXPECT_THROW(PlaneDetector{c}, std::invalid_argument);
  };
  expect_bad([](PlaneDetectorConfig& c) { c.preprocess.voxel_size_m = -0.1; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.cell_size_samples = 1; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.cell_size_samples = 65; });
  expect_bad([](PlaneDetectorConfig& c) { c.preprocess.sample_angle_deg = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.preprocess.sample_angle_deg = NAN; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.min_valid_fraction = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.planarity_sigma_factor = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.merge_angle_deg = 95.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.min_plane_area_deg2 = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.refit_irls_passes = -1; });
  expect_bad([](PlaneDetectorConfig& c) { c.organized.refit_sigma_factor = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.distance_threshold_m = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.confidence = 1.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.max_iterations = 0; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.max_planes = 0; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.score_sample_size = 5; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.connectivity_radius = 0; });
  expect_bad([](PlaneDetectorConfig& c) { c.ransac.connectivity_max_gap_m = 0.0; });
  expect_bad([](PlaneDetectorConfig& c) { c.method = static_cast<Method>(7); });
  // The noise model and the depth range are the sensor's: PlaneDetector validates it too.
  auto expect_bad_sensor = [](auto mutate) {
    SensorConfig s;
    mutate(s);
    EXPECT_THROW(s.Validate(), std::invalid_argument);
    EXPECT_THROW((PlaneDetector{PlaneDetectorConfig{}, s}), std::invalid_argument);
  };
  expect_bad_sensor([](SensorConfig& s) { s.min_depth_m = -1.0; });
  expect_bad_sensor([](SensorConfig& s) { s.max_depth_m = s.min_depth_m; });
  expect_bad_sensor([](SensorConfig& s) { s.max_depth_m = NAN; });
  expect_bad_sensor([](SensorConfig& s) { s.depth_noise.sigma0_m = 0.0; });
  expect_bad_sensor([](SensorConfig& s) { s.depth_noise.quadratic_per_m = -1.0; });
}

TEST(PlaneDetectorConfig, MethodRoundTripsThroughStrings) {
  for (const Method m : {Method::kOrganized, Method::kRansac}) {
    EXPECT_EQ(FromString<Method>(ToString(m)), m);
  }
  EXPECT_EQ(ToString(Method::kOrganized), "organized");
  EXPECT_EQ(ToString(Method::kRansac), "ransac");
  EXPECT_THROW(FromString<Method>("hough"), std::invalid_argument);
}

/// Collects every field name VisitFields reports, recursing into nested configs.
struct NameCollector {
  std::vector<std::string> names;
  template <typename F>
  void operator()(const char* name, F& field) {
    names.push_back(name);
    if constexpr (HasVisitFields<F>::value) F::VisitFields(field, *this);
  }
};

TEST(PlaneDetectorConfig, VisitFieldsCoversNestedConfigs) {
  PlaneDetectorConfig c;
  NameCollector v;
  PlaneDetectorConfig::VisitFields(c, v);
  auto has = [&](const std::string& n) {
    return std::find(v.names.begin(), v.names.end(), n) != v.names.end();
  };
  for (const char* n : {"method", "preprocess", "organized", "ransac", "sample_angle_deg",
                        "cell_size_samples", "min_inliers", "distance_threshold_m", "seed",
                        "weighted_refit", "refit_irls_passes", "refit_sigma_factor"}) {
    EXPECT_TRUE(has(n)) << n;
  }
  // The range and the noise model moved to the shared SensorConfig (nested depth_noise).
  for (const char* n : {"max_depth_m", "quadratic_per_m"}) EXPECT_FALSE(has(n)) << n;
  SensorConfig sensor;
  NameCollector sv;
  SensorConfig::VisitFields(sensor, sv);
  for (const char* n :
       {"depth_noise", "sigma0_m", "quadratic_per_m", "z0_m", "min_depth_m", "max_depth_m"}) {
    EXPECT_NE(std::find(sv.names.begin(), sv.names.end(), n), sv.names.end()) << n;
  }
}

// A floor seen at a grazing angle out to 6 m (noise sigma(z) grows ~20x over its range): the
// inverse-variance weighted final refit (maximum likelihood under the Kinect noise the scene is
// rendered with) gives a smaller total floor error over several noise draws than the equally
// weighted fit, for both methods.
TEST_P(AnalyticRoom, WeightedRefitReducesGrazingFloorError) {
  const Scene scene = BoxRoom(9.0, 4.0, 2.6);
  const PinholeCamera cam;
  const Eigen::Isometry3d T = LookAt({0.4, 2.0, 0.9}, {8.0, 2.0, 0.2});
  PlaneDetectorConfig weighted = ConfigFor(GetParam());
  PlaneDetectorConfig plain = weighted;
  plain.organized.weighted_refit = false;
  plain.ransac.weighted_refit = false;
  PlaneDetector det_w(weighted), det_p(plain);
  const Plane truth = RectPlaneCam(scene, 0, T);
  auto floor_error = [&](const PlaneDetectionResult& res) {
    const int f = FindPlane(res, truth, 5.0, 0.10);
    EXPECT_GE(f, 0);
    if (f < 0) return 1.0;
    // Angle (deg) and offset (cm) errors on a common scale.
    const Plane& p = res.planes[f].plane_cam;
    return p.AngleDeg(truth) + 100.0 * std::abs(p.d - truth.d);
  };
  double err_w = 0.0, err_p = 0.0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    const auto frame = Render(scene, cam, T, /*noise=*/true, seed);
    err_w += floor_error(det_w.Detect(frame.depth, cam));
    err_p += floor_error(det_p.Detect(frame.depth, cam));
  }
  std::printf("grazing floor error (deg + cm, 6 draws): weighted %.3f, equal weights %.3f\n", err_w,
              err_p);
  EXPECT_LT(err_w, err_p);
}

// Copies detect like the original (scratch buffers are not shared).
TEST(PlaneDetector, CopiesAndMovesKeepWorking) {
  const Scene scene = BoxRoom();
  const PinholeCamera cam;
  const auto frame = Render(scene, cam, LookAt({1.0, 1.0, 1.4}, {4.5, 3.2, 0.6}), true, 3);
  PlaneDetector a;
  const auto ra = a.Detect(frame.depth, cam);
  PlaneDetector b = a;
  PlaneDetector c = std::move(a);
  EXPECT_EQ(b.Detect(frame.depth, cam).planes.size(), ra.planes.size());
  EXPECT_EQ(c.Detect(frame.depth, cam).planes.size(), ra.planes.size());
}

/// Floor-hit bounds on the 50 redkitchen frames. The frames disagree with any single world floor
/// by up to 3.5 cm / 2 deg (pose and depth-calibration error): even a least-squares fit to each
/// frame's true floor pixels meets the 2 deg / 3 cm tolerance in only 48 frames. Both methods
/// are deterministic; the bounds equal the measured figures with the inverse-variance weighted
/// final refit (organized 48, with one robust reweighting pass; RANSAC 45, was 47 / 43 with the
/// equally weighted fit) minus a small margin for RANSAC's random draws (with strux::Rng, up to
/// 3 refits and pieces on their round's plane: 46, and 44-47 over seeds 1-11). Organized
/// still misses frames 195 and 196 (far floor at a grazing angle, 1.7 deg / -3.8 cm and
/// 3.8 deg / 2.9 cm).
constexpr int kOrganizedMinFloorHits = 48;
constexpr int kRansacMinFloorHits = 42;

/// Floor hits on the 50 real redkitchen frames (7-Scenes), see tests/common/redkitchen.hpp.
int RedkitchenFloorHits(Method m, const std::vector<RgbdFrame>& frames, const Plane& floor) {
  PlaneDetector detector(ConfigFor(m));
  int hits = 0;
  for (const auto& f : frames) {
    hits += strux::testing::FloorFound(detector.Detect(f.depth, f.camera).planes, f, floor);
  }
  return hits;
}

class RealData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    frames_ = strux::testing::LoadRedkitchen(
        std::string(STRUX_SHARED_DATA_DIR) + "/redkitchen-150-199", /*load_color=*/false);
    if (frames_) floor_ = strux::testing::ReferenceFloorWorld(*frames_);
  }
  static std::optional<std::vector<RgbdFrame>> frames_;
  static Plane floor_;
};
std::optional<std::vector<RgbdFrame>> RealData::frames_;
Plane RealData::floor_;

TEST_F(RealData, OrganizedFindsRealFloorInNearlyAllFrames) {
  if (!frames_) GTEST_SKIP() << "redkitchen data absent";
  ASSERT_EQ(frames_->size(), 50u);
  const int hits = RedkitchenFloorHits(Method::kOrganized, *frames_, floor_);
  RecordProperty("floor_hits", hits);
  std::printf("organized: real floor found in %d/50 redkitchen frames\n", hits);
  EXPECT_GE(hits, kOrganizedMinFloorHits);
}

TEST_F(RealData, RansacFindsRealFloorInMostFrames) {
  if (!frames_) GTEST_SKIP() << "redkitchen data absent";
  const int hits = RedkitchenFloorHits(Method::kRansac, *frames_, floor_);
  RecordProperty("floor_hits", hits);
  std::printf("ransac: real floor found in %d/50 redkitchen frames\n", hits);
  EXPECT_GE(hits, kRansacMinFloorHits);
}

// The table top (~0.75 m above the floor) and the counter are never confused with the floor:
// every plane matching the reference floor holds only points near floor height (none at the
// table's), and the table / counter tops (0.5-1.1 m up) come out as separate horizontal planes.
TEST_F(RealData, TableIsNotTheFloor) {
  if (!frames_) GTEST_SKIP() << "redkitchen data absent";
  PlaneDetector detector;
  int frames_with_table = 0;
  for (size_t i = 0; i < frames_->size(); i += 5) {
    const auto& f = (*frames_)[i];
    const Eigen::Isometry3d& T = *f.T_world_camera;
    const Plane floor_cam = floor_.Transformed(T.inverse()).OrientedToward(Eigen::Vector3d::Zero());
    bool table = false;
    for (const auto& p : detector.Detect(f.depth, f.camera).planes) {
      if (p.plane_cam.AngleDeg(floor_cam) > 5.0) continue;
      const double height = floor_cam.d - p.plane_cam.d;  // above the floor, metres
      table |= height > 0.5 && height < 1.1 && p.inlier_pixels.size() > 800;
      if (std::abs(height) > 0.03) continue;
      for (const int32_t px : p.inlier_pixels) {
        const double z = f.depth.MetresAt(px);
        const Eigen::Vector3d q =
            f.camera.Backproject(px % f.depth.width(), px / f.depth.width(), z);
        ASSERT_LT(std::abs(floor_cam.SignedDistance(q)), 0.15) << "frame " << i << " pixel " << px;
      }
    }
    frames_with_table += table;
  }
  EXPECT_GE(frames_with_table, 8);  // table or counter top in view in every sampled frame
}

}  // namespace
}  // namespace strux::detection
