// Tests of strux/slam/optimizer.hpp on a synthetic room built in code: four walls and a floor
// (normals into the room, world z up), points on them, six cameras inside looking around, noise
// from the seeded RNG. Covers full BA, outlier rejection, plane observations fixing a drift that
// too few points leave, structural priors levelling a floor, room centres, a pose graph with a
// loop edge, motion-only refinement, the use_* switches and validation errors.
//
// Timing benchmarks (not timed tests) are DISABLED_ tests: run them with
//   build-h2/tests/slam_optimizer_test --gtest_also_run_disabled_tests --gtest_filter='*Timing*'

#include "strux/slam/optimizer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/random.hpp"
#include "strux/slam/so3.hpp"

namespace strux::slam {
namespace {

// --------------------------------------------------------------------------- the scene

constexpr double kRoomX = 6.0, kRoomY = 5.0, kRoomZ = 3.0;

/// Floor (id 0), walls x = 0 (1), x = 6 (2), y = 0 (3), y = 5 (4); normals into the room.
std::vector<Plane> RoomPlanes() {
  return {{Eigen::Vector3d::UnitZ(), 0.0},
          {Eigen::Vector3d::UnitX(), 0.0},
          {-Eigen::Vector3d::UnitX(), kRoomX},
          {Eigen::Vector3d::UnitY(), 0.0},
          {-Eigen::Vector3d::UnitY(), kRoomY}};
}

/// T_camera_world of a camera at `centre_world` looking at `target_world` (z up, no roll).
Eigen::Isometry3d LookAt(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& target_world) {
  const Eigen::Vector3d z_c = (target_world - centre_world).normalized();
  const Eigen::Vector3d x_c = z_c.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y_c = z_c.cross(x_c);
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() << x_c, y_c, z_c;
  T_world_camera.translation() = centre_world;
  return T_world_camera.inverse();
}

struct Scene {
  PinholeCamera camera;
  std::vector<Eigen::Isometry3d> T_cw;  ///< True poses.
  std::vector<Eigen::Vector3d> points;  ///< True points.
  std::vector<int> plane_of_point;      ///< Plane index of each point.
  std::vector<Plane> planes;            ///< True planes.
};

/// Random point on plane `k` of the room, away from the edges.
Eigen::Vector3d PointOnRoomPlane(int k, Rng& rng) {
  const double u = rng.Uniform(0.3, 0.7 + 0.2), v = rng.Uniform(0.1, 0.9);
  switch (k) {
    case 0:
      return {rng.Uniform(0.3, kRoomX - 0.3), rng.Uniform(0.3, kRoomY - 0.3), 0.0};
    case 1:
      return {0.0, u * kRoomY, v * kRoomZ};
    case 2:
      return {kRoomX, u * kRoomY, v * kRoomZ};
    case 3:
      return {u * kRoomX, 0.0, v * kRoomZ};
    default:
      return {u * kRoomX, kRoomY, v * kRoomZ};
  }
}

Scene MakeScene(int points_per_plane, int num_poses, uint64_t seed) {
  Rng rng(seed);
  Scene scene;
  scene.planes = RoomPlanes();
  const Eigen::Vector3d centre(kRoomX / 2, kRoomY / 2, 1.5);
  for (int i = 0; i < num_poses; ++i) {
    // Headings 15 degrees apart (consecutive views overlap by three quarters), eyes on a small
    // circle, looking slightly down so the floor and one or two walls are in view.
    const double heading = M_PI / 12.0 * i + 0.3;
    const double psi = 0.9 * i;
    const Eigen::Vector3d eye =
        centre + Eigen::Vector3d(0.5 * std::cos(psi), 0.5 * std::sin(psi), 0.1 * rng.Normal());
    const Eigen::Vector3d target =
        eye + Eigen::Vector3d(std::cos(heading), std::sin(heading), -0.5);
    scene.T_cw.push_back(LookAt(eye, target));
  }
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < points_per_plane; ++j) {
      scene.points.push_back(PointOnRoomPlane(k, rng));
      scene.plane_of_point.push_back(k);
    }
  }
  return scene;
}

/// Observations of every point visible in every pose, with pixel and depth noise.
std::vector<BaPointObservation> Observe(const Scene& scene, double sigma_px, double sigma_depth_m,
                                        Rng& rng) {
  std::vector<BaPointObservation> observations;
  for (size_t c = 0; c < scene.T_cw.size(); ++c) {
    for (size_t j = 0; j < scene.points.size(); ++j) {
      const Eigen::Vector3d p_c = scene.T_cw[c] * scene.points[j];
      if (p_c.z() < 0.3) continue;
      const Eigen::Vector2d uv = scene.camera.Project(p_c);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > 639 || uv.y() > 479) continue;
      BaPointObservation o;
      o.pose_id = static_cast<int>(c);
      o.point_id = static_cast<int>(j);
      o.uv = uv + sigma_px * Eigen::Vector2d(rng.Normal(), rng.Normal());
      o.depth_m = p_c.z() + sigma_depth_m * rng.Normal();
      o.sigma_px = std::max(sigma_px, 0.5);
      o.sigma_depth_m = std::max(sigma_depth_m, 0.005);
      observations.push_back(o);
    }
  }
  return observations;
}

Eigen::Isometry3d Perturb(const Eigen::Isometry3d& T, double rot_rad, double trans_m, Rng& rng) {
  Eigen::Isometry3d out = T;
  out.linear() =
      Exp(rot_rad * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal())) * T.linear();
  out.translation() += trans_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  return out;
}

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  // Camera centres (world frame).
  return (a.inverse().translation() - b.inverse().translation()).norm();
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Log(a.linear() * b.linear().transpose()).norm() * 180.0 / M_PI;
}

/// BA problem of the scene: pose 0 fixed, the others and the points perturbed.
BaProblem PerturbedProblem(const Scene& scene, Rng& rng, double pose_rot_rad, double pose_m,
                           double point_m, double sigma_px = 0.5, double sigma_depth_m = 0.005) {
  BaProblem problem;
  problem.camera = scene.camera;
  for (size_t c = 0; c < scene.T_cw.size(); ++c) {
    problem.poses.push_back(
        {static_cast<int>(c),
         c == 0 ? scene.T_cw[c] : Perturb(scene.T_cw[c], pose_rot_rad, pose_m, rng), c == 0});
  }
  problem.observations = Observe(scene, sigma_px, sigma_depth_m, rng);
  std::vector<bool> observed(scene.points.size(), false);
  for (const BaPointObservation& o : problem.observations) {
    observed[static_cast<size_t>(o.point_id)] = true;
  }
  for (size_t j = 0; j < scene.points.size(); ++j) {
    if (!observed[j]) continue;  // Unobserved points are not part of a BA.
    const Eigen::Vector3d noise(rng.Normal(), rng.Normal(), rng.Normal());
    problem.points.push_back({static_cast<int>(j), scene.points[j] + point_m * noise, false});
  }
  return problem;
}

BaConfig TestConfig() {
  BaConfig config;
  config.max_iterations = 30;
  config.max_solver_time_s = 30.0;
  return config;
}

double MaxPoseTranslationError(const Scene& scene, const std::vector<BaPose>& poses) {
  double worst = 0.0;
  for (const BaPose& p : poses) {
    worst =
        std::max(worst, TranslationError(p.T_camera_world, scene.T_cw[static_cast<size_t>(p.id)]));
  }
  return worst;
}

double MaxPoseRotationErrorDeg(const Scene& scene, const std::vector<BaPose>& poses) {
  double worst = 0.0;
  for (const BaPose& p : poses) {
    worst =
        std::max(worst, RotationErrorDeg(p.T_camera_world, scene.T_cw[static_cast<size_t>(p.id)]));
  }
  return worst;
}

double PointRmsError(const Scene& scene, const std::vector<BaPoint>& points) {
  double sum = 0.0;
  for (const BaPoint& p : points) {
    sum += (p.p_world - scene.points[static_cast<size_t>(p.id)]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

// ------------------------------------------------------------------------------ full BA

TEST(SceneTest, EveryPoseSeesEnoughPoints) {
  const Scene scene = MakeScene(150, 6, 1);
  Rng rng(2);
  const std::vector<BaPointObservation> obs = Observe(scene, 0.0, 0.0, rng);
  for (int c = 0; c < 6; ++c) {
    const auto n = std::count_if(obs.begin(), obs.end(),
                                 [c](const BaPointObservation& o) { return o.pose_id == c; });
    EXPECT_GT(n, 40) << "pose " << c;
  }
}

TEST(BundleAdjustmentTest, RecoversTruthExactlyWithoutNoise) {
  const Scene scene = MakeScene(150, 6, 10);
  Rng rng(11);
  const BaProblem problem = PerturbedProblem(scene, rng, 0.02, 0.05, 0.05, 0.0, 0.0);
  ASSERT_GT(MaxPoseTranslationError(scene, problem.poses), 0.05);
  ASSERT_GT(PointRmsError(scene, problem.points), 0.05);
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  EXPECT_LT(MaxPoseTranslationError(scene, result.poses), 1e-6);
  EXPECT_LT(MaxPoseRotationErrorDeg(scene, result.poses), 1e-5);
  EXPECT_LT(PointRmsError(scene, result.points), 1e-6);
  EXPECT_TRUE(result.converged);
}

TEST(BundleAdjustmentTest, RecoversTruthFromPerturbedPosesAndPointsWithNoise) {
  const Scene scene = MakeScene(150, 6, 10);
  Rng rng(11);
  const BaProblem problem = PerturbedProblem(scene, rng, 0.02, 0.05, 0.05);
  const double pose_before = MaxPoseTranslationError(scene, problem.poses);
  const double rot_before = MaxPoseRotationErrorDeg(scene, problem.poses);
  const double points_before = PointRmsError(scene, problem.points);
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  // Noise-limited accuracy (0.5 px, 5 mm depth, each point in ~2.7 of 6 narrow views).
  EXPECT_LT(MaxPoseTranslationError(scene, result.poses), 0.012);
  EXPECT_LT(MaxPoseTranslationError(scene, result.poses), 0.1 * pose_before);
  EXPECT_LT(MaxPoseRotationErrorDeg(scene, result.poses), 0.3);
  EXPECT_LT(MaxPoseRotationErrorDeg(scene, result.poses), 0.1 * rot_before);
  EXPECT_LT(PointRmsError(scene, result.points), 0.01);
  EXPECT_LT(PointRmsError(scene, result.points), 0.15 * points_before);
  EXPECT_LT(result.final_cost, 0.01 * result.initial_cost);
  EXPECT_GT(result.iterations, 0);
  // The fixed pose is untouched; almost every observation is an inlier.
  EXPECT_TRUE(result.poses[0].T_camera_world.isApprox(problem.poses[0].T_camera_world, 1e-12));
  const auto inliers =
      std::count(result.observation_inlier.begin(), result.observation_inlier.end(), true);
  EXPECT_GT(inliers, static_cast<long>(0.9 * static_cast<double>(problem.observations.size())));
}

TEST(BundleAdjustmentTest, FlagsOutlierObservationsAndMatchesTheOutlierFreeSolution) {
  const Scene scene = MakeScene(150, 6, 20);
  Rng rng(21);
  BaProblem problem = PerturbedProblem(scene, rng, 0.01, 0.02, 0.02);
  std::vector<int> views(scene.points.size(), 0);
  for (const BaPointObservation& o : problem.observations) ++views[static_cast<size_t>(o.point_id)];
  // Corrupt every 7th observation, at most one per point and only of points seen at least three
  // times (a point seen once fits any single observation exactly, and two similar corruptions
  // of one point can fit each other: such outliers are undetectable by any method).
  std::vector<bool> corrupted(problem.observations.size(), false);
  std::vector<bool> point_corrupted(scene.points.size(), false);
  for (size_t o = 0; o < problem.observations.size(); o += 7) {
    const size_t j = static_cast<size_t>(problem.observations[o].point_id);
    if (views[j] < 3 || point_corrupted[j]) continue;
    problem.observations[o].uv += Eigen::Vector2d(25.0, -20.0);  // Gross mismatch.
    corrupted[o] = point_corrupted[j] = true;
  }
  // The oracle: the same problem with the corrupted observations left out.
  BaProblem without_outliers = problem;
  without_outliers.observations.clear();
  for (size_t o = 0; o < corrupted.size(); ++o) {
    if (!corrupted[o]) without_outliers.observations.push_back(problem.observations[o]);
  }
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  const BaResult oracle = SolveBundleAdjustment(without_outliers, TestConfig());
  int flagged = 0, false_alarms = 0, bad = 0;
  for (size_t o = 0; o < corrupted.size(); ++o) {
    if (corrupted[o]) {
      ++bad;
      flagged += result.observation_inlier[o] ? 0 : 1;
    } else {
      false_alarms += result.observation_inlier[o] ? 0 : 1;
    }
  }
  ASSERT_GT(bad, 20);
  EXPECT_EQ(flagged, bad);
  EXPECT_LT(false_alarms, static_cast<int>(0.05 * static_cast<double>(corrupted.size())));
  // Up to the few genuine observations classified differently, the result is the oracle's: its
  // distance to the oracle is well below the noise-limited accuracy (~6 mm here).
  const auto worst_distance = [&](const BaResult& r) {
    double worst = 0.0;
    for (size_t c = 0; c < r.poses.size(); ++c) {
      worst = std::max(worst,
                       TranslationError(r.poses[c].T_camera_world, oracle.poses[c].T_camera_world));
    }
    return worst;
  };
  EXPECT_LT(worst_distance(result), 2.5e-3);
  EXPECT_LT(MaxPoseTranslationError(scene, result.poses), 0.012);
  // Without the rejection pass (one pass, Huber only) the outliers bias the estimate more.
  BaConfig huber_only = TestConfig();
  huber_only.robust_passes = 1;
  const BaResult single = SolveBundleAdjustment(problem, huber_only);
  EXPECT_GT(worst_distance(single), 2.0 * worst_distance(result));
}

// ----------------------------------------------------------------- plane observations

/// A pose observed through one fixed point and the five fixed planes of the room; its start is
/// drifted.
BaProblem DriftedPoseProblem(const Scene& scene, int pose, Rng& rng) {
  BaProblem problem;
  problem.camera = scene.camera;
  problem.poses.push_back(
      {pose, Perturb(scene.T_cw[static_cast<size_t>(pose)], 0.03, 0.08, rng), false});
  std::vector<BaPointObservation> all = Observe(scene, 0.3, 0.003, rng);
  int added = 0;
  for (const BaPointObservation& o : all) {
    if (o.pose_id != pose || added == 1) continue;
    problem.points.push_back({o.point_id, scene.points[static_cast<size_t>(o.point_id)], true});
    problem.observations.push_back(o);
    ++added;
  }
  for (int k : {0, 1, 2, 3, 4}) {
    const Plane plane_cam =
        scene.planes[static_cast<size_t>(k)].Transformed(scene.T_cw[static_cast<size_t>(pose)]);
    problem.planes.push_back({k, scene.planes[static_cast<size_t>(k)], true});
    Plane noisy = plane_cam;
    noisy.normal =
        (noisy.normal + 0.001 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()))
            .normalized();
    noisy.d += 0.002 * rng.Normal();
    problem.plane_observations.push_back({pose, k, noisy, 0.002, 0.003});
  }
  return problem;
}

TEST(BundleAdjustmentTest, PlaneObservationsCorrectADriftThatTooFewPointsLeave) {
  const Scene scene = MakeScene(150, 6, 30);
  Rng rng(31);
  const int pose = 2;
  const BaProblem problem = DriftedPoseProblem(scene, pose, rng);
  ASSERT_EQ(problem.observations.size(), 1u);
  const Eigen::Isometry3d& truth = scene.T_cw[static_cast<size_t>(pose)];
  const double drift = TranslationError(problem.poses[0].T_camera_world, truth);
  ASSERT_GT(drift, 0.05);

  BaConfig points_only = TestConfig();
  points_only.use_plane_observations = false;
  const BaResult without = SolveBundleAdjustment(problem, points_only);
  const BaResult with = SolveBundleAdjustment(problem, TestConfig());
  const double err_without = TranslationError(without.poses[0].T_camera_world, truth);
  const double err_with = TranslationError(with.poses[0].T_camera_world, truth);
  const double rot_without = RotationErrorDeg(without.poses[0].T_camera_world, truth);
  const double rot_with = RotationErrorDeg(with.poses[0].T_camera_world, truth);
  // One point (three constraints) leaves the rotations about it free: the drift stays.
  EXPECT_GT(rot_without, 0.5);
  EXPECT_GT(rot_without, 5.0 * rot_with);
  EXPECT_GT(err_without, 2.0 * err_with);
  EXPECT_LT(err_with, 0.01);
  EXPECT_LT(rot_with, 0.1);
}

// ------------------------------------------------------------------------------ plane noise

/// The room seen by six poses with point noise at its sigmas, every room plane observed by every
/// pose with noise at its sigmas and its points tied to it; plane `biased` (-1: none) has
/// observations whose offsets are off by a different 4 to 20 sigma per pose (a range-dependent
/// depth bias, which no plane fits all of).
BaProblem PlaneNoiseProblem(const Scene& scene, int biased, Rng& rng) {
  BaProblem problem = PerturbedProblem(scene, rng, 0.002, 0.01, 0.01);
  constexpr double kSigmaNormal = 0.01, kSigmaOffset = 0.01;
  for (size_t k = 0; k < scene.planes.size(); ++k) {
    problem.planes.push_back({static_cast<int>(k), scene.planes[k], false});
    for (size_t c = 0; c < scene.T_cw.size(); ++c) {
      Plane observed = scene.planes[k].Transformed(scene.T_cw[c]);
      observed.normal =
          (observed.normal + kSigmaNormal * Eigen::Vector3d(rng.Normal(), rng.Normal(), 0.0))
              .normalized();
      observed.d += kSigmaOffset * rng.Normal();
      if (static_cast<int>(k) == biased) observed.d += kSigmaOffset * (4.0 + 3.0 * c);
      problem.plane_observations.push_back(
          {static_cast<int>(c), static_cast<int>(k), observed, kSigmaNormal, kSigmaOffset});
    }
  }
  for (const BaPoint& p : problem.points) {
    problem.points_on_planes.push_back(
        {p.id, scene.plane_of_point[static_cast<size_t>(p.id)], 0.005});
  }
  return problem;
}

BaConfig PlaneNoiseConfig() {
  BaConfig config = TestConfig();
  config.plane_noise_from_residuals = true;
  return config;
}

TEST(BundleAdjustmentTest, PlaneNoiseKeepsTheWeightOfConsistentLandmarks) {
  const Scene scene = MakeScene(60, 6, 70);
  Rng rng(71);
  const BaProblem problem = PlaneNoiseProblem(scene, -1, rng);
  const BaResult result = SolveBundleAdjustment(problem, PlaneNoiseConfig());
  ASSERT_EQ(result.plane_observation_inflation.size(), problem.planes.size());
  for (size_t k = 0; k < problem.planes.size(); ++k) {
    EXPECT_LT(result.plane_observation_inflation[k], 1.5) << "plane " << k;
    EXPECT_LT(result.point_on_plane_inflation[k], 1.5) << "plane " << k;
  }
  BaConfig fixed = PlaneNoiseConfig();
  fixed.plane_noise_from_residuals = false;
  const BaResult without = SolveBundleAdjustment(problem, fixed);
  for (size_t k = 0; k < problem.planes.size(); ++k) {
    EXPECT_EQ(without.plane_observation_inflation[k], 1.0);
  }
  // Consistent data: the solution hardly moves.
  EXPECT_NEAR(MaxPoseTranslationError(scene, result.poses),
              MaxPoseTranslationError(scene, without.poses), 0.002);
}

TEST(BundleAdjustmentTest, PlaneNoiseDownWeightsABiasedLandmark) {
  const Scene scene = MakeScene(60, 6, 72);
  Rng rng(73);
  const int biased = 2;
  const BaProblem problem = PlaneNoiseProblem(scene, biased, rng);
  const BaResult result = SolveBundleAdjustment(problem, PlaneNoiseConfig());
  const size_t b = static_cast<size_t>(biased);
  EXPECT_GT(result.plane_observation_inflation[b], 4.0);
  // Its points on it lose at least as much weight as its observations.
  EXPECT_GE(result.point_on_plane_inflation[b], result.plane_observation_inflation[b]);
  for (size_t k = 0; k < problem.planes.size(); ++k) {
    if (k == b) continue;
    EXPECT_LT(result.plane_observation_inflation[k], 1.5) << "plane " << k;
  }
  BaConfig fixed = PlaneNoiseConfig();
  fixed.plane_noise_from_residuals = false;
  const BaResult without = SolveBundleAdjustment(problem, fixed);
  const double err_with = MaxPoseTranslationError(scene, result.poses);
  const double err_without = MaxPoseTranslationError(scene, without.poses);
  BaConfig none = fixed;
  none.use_plane_observations = false;
  none.use_points_on_planes = false;
  const double err_points_only =
      MaxPoseTranslationError(scene, SolveBundleAdjustment(problem, none).poses);
  // The biased plane pulls the poses at its fixed weight; down-weighted, the result is about
  // the points' own.
  EXPECT_LT(err_with, 0.7 * err_without);
  EXPECT_LT(err_with, 1.1 * err_points_only);
}

// ------------------------------------------------------------------------ structural priors

/// A floor and two walls estimated from points whose measurements are tilted by `tilt_rad`
/// (a calibration bias): priors level the floor, make the walls vertical and perpendicular.
BaProblem TiltedPlanesProblem(double tilt_rad, Rng& rng) {
  BaProblem problem;
  const Eigen::Matrix3d R_tilt = Exp(Eigen::Vector3d(tilt_rad, tilt_rad, 0.0));
  const std::vector<Plane> room = RoomPlanes();
  for (int k : {0, 1, 3}) {
    const Plane& truth = room[static_cast<size_t>(k)];
    problem.planes.push_back({k, {R_tilt * truth.normal, truth.d}, false});
    for (int j = 0; j < 40; ++j) {
      const int id = static_cast<int>(problem.points.size());
      const Eigen::Vector3d p = R_tilt * PointOnRoomPlane(k, rng) +
                                0.005 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
      problem.points.push_back({id, p, true});
      problem.points_on_planes.push_back({id, k, 0.05});
    }
  }
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  using Kind = BaPlanePrior::Kind;
  problem.priors.push_back({Kind::kNormalAlong, 0, -1, up, 0.0005});
  problem.priors.push_back({Kind::kHorizontalNormal, 1, -1, up, 0.0005});
  problem.priors.push_back({Kind::kHorizontalNormal, 3, -1, up, 0.0005});
  problem.priors.push_back({Kind::kPerpendicular, 1, 3, up, 0.0005});
  return problem;
}

TEST(BundleAdjustmentTest, PriorsMakeATiltedFloorLevelAndWallsVertical) {
  Rng rng(40);
  const BaProblem problem = TiltedPlanesProblem(2.0 * M_PI / 180.0, rng);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  BaConfig no_priors = TestConfig();
  no_priors.use_priors = false;
  const BaResult without = SolveBundleAdjustment(problem, no_priors);
  const BaResult with = SolveBundleAdjustment(problem, TestConfig());
  const auto tilt_deg = [&](const BaResult& r) {
    return std::acos(std::min(1.0, r.planes[0].plane_world.normal.dot(up))) * 180.0 / M_PI;
  };
  EXPECT_GT(tilt_deg(without), 1.5);
  EXPECT_LT(tilt_deg(with), 0.1);
  for (size_t w : {1u, 2u}) {
    EXPECT_LT(std::abs(with.planes[w].plane_world.normal.dot(up)), 0.002);
    EXPECT_GT(std::abs(without.planes[w].plane_world.normal.dot(up)), 0.02);
  }
  EXPECT_LT(std::abs(with.planes[1].plane_world.normal.dot(with.planes[2].plane_world.normal)),
            0.002);
}

TEST(BundleAdjustmentTest, RoomCentreIsEquidistantFromFacingWalls) {
  BaProblem problem;
  const std::vector<Plane> room = RoomPlanes();
  for (int k = 1; k <= 4; ++k) problem.planes.push_back({k, room[static_cast<size_t>(k)], true});
  problem.rooms.push_back({7, Eigen::Vector3d(1.0, 4.0, 1.2), {{1, 2}, {3, 4}}, 0.05});
  BaConfig config = TestConfig();
  const BaResult result = SolveBundleAdjustment(problem, config);
  ASSERT_EQ(result.rooms.size(), 1u);
  EXPECT_NEAR(result.rooms[0].centre_world.x(), kRoomX / 2, 1e-6);
  EXPECT_NEAR(result.rooms[0].centre_world.y(), kRoomY / 2, 1e-6);
  config.use_rooms = false;
  EXPECT_NEAR(SolveBundleAdjustment(problem, config).rooms[0].centre_world.x(), 1.0, 1e-12);
}

// ------------------------------------------------------------------------------ pose graph

/// `n` poses on a circle; odometry edges carry a small systematic yaw and scale bias (the same
/// total over the loop for every n), so the chained poses drift; the loop edge (last -> first,
/// exact) pulls the drift back and spreads it over the loop.
void CheckPoseGraphLoop(int n) {
  std::vector<Eigen::Isometry3d> truth;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * M_PI * i / n;
    truth.push_back(LookAt(Eigen::Vector3d(2.0 * std::cos(phi), 2.0 * std::sin(phi), 1.5),
                           Eigen::Vector3d(0.0, 0.0, 1.5)));
  }
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity();
  S.topLeftCorner<3, 3>() *= 1.0 / 0.02;
  S.bottomRightCorner<3, 3>() *= 1.0 / 0.01;
  BaProblem problem;
  problem.poses.push_back({0, truth[0], true});
  Eigen::Isometry3d chained = truth[0];
  for (int i = 1; i < n; ++i) {
    Eigen::Isometry3d odo =
        truth[static_cast<size_t>(i - 1)] * truth[static_cast<size_t>(i)].inverse();
    odo.linear() = odo.linear() * Exp(Eigen::Vector3d(0.0, 0.16 / n, 0.0));
    odo.translation() *= 1.0 + 0.24 / n;
    problem.relative_poses.push_back({i - 1, i, odo, S});
    chained = odo.inverse() * chained;  // T_i_w = T_(i-1)_i^-1 T_(i-1)_w.
    problem.poses.push_back({i, chained, false});
  }
  problem.relative_poses.push_back(
      {n - 1, 0, truth[static_cast<size_t>(n - 1)] * truth[0].inverse(), 10.0 * S});
  const auto error = [&](const BaPose& p) {
    return TranslationError(p.T_camera_world, truth[static_cast<size_t>(p.id)]);
  };
  const auto max_error = [&](const std::vector<BaPose>& poses) {
    double worst = 0.0;
    for (const BaPose& p : poses) worst = std::max(worst, error(p));
    return worst;
  };
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  const double before = max_error(problem.poses);
  EXPECT_GT(before, 0.3);
  EXPECT_LT(max_error(result.poses), 0.5 * before);
  EXPECT_LT(error(result.poses.back()), 0.25 * error(problem.poses.back()));
  // Distributed, not dumped on the last edge: the pose half-way round moves by a good share of
  // the correction too.
  const size_t mid = static_cast<size_t>(n / 2);
  EXPECT_GT(TranslationError(result.poses[mid].T_camera_world, problem.poses[mid].T_camera_world),
            0.3 * error(problem.poses[mid]));
  EXPECT_TRUE(result.converged);
}

TEST(BundleAdjustmentTest, PoseGraphLoopEdgeDistributesTheDrift) { CheckPoseGraphLoop(8); }

TEST(BundleAdjustmentTest, LargePoseGraphUsesTheSparseSolver) { CheckPoseGraphLoop(64); }

TEST(BundleAdjustmentTest, LargeBundleAdjustmentUsesSparseSchurAndRecoversTruth) {
  // 60 poses (more than 300 reduced-camera-system columns): SPARSE_SCHUR; noise-free: exact.
  const Scene scene = MakeScene(300, 60, 90);
  Rng rng(91);
  const BaProblem problem = PerturbedProblem(scene, rng, 0.002, 0.005, 0.005, 0.0, 0.0);
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  EXPECT_LT(MaxPoseTranslationError(scene, result.poses), 1e-6);
  EXPECT_LT(PointRmsError(scene, result.points), 1e-6);
}

// ---------------------------------------------------------------------------- motion-only

BaProblem MotionOnlyProblem(const Scene& scene, int pose, int max_observations, Rng& rng) {
  BaProblem problem;
  problem.camera = scene.camera;
  problem.poses.push_back(
      {pose, Perturb(scene.T_cw[static_cast<size_t>(pose)], 0.03, 0.05, rng), false});
  for (const BaPointObservation& o : Observe(scene, 0.7, 0.005, rng)) {
    if (o.pose_id != pose || static_cast<int>(problem.observations.size()) >= max_observations) {
      continue;
    }
    problem.points.push_back({o.point_id, scene.points[static_cast<size_t>(o.point_id)], true});
    problem.observations.push_back(o);
  }
  return problem;
}

TEST(BundleAdjustmentTest, MotionOnlyRecoversAPerturbedPoseWithFixedPoints) {
  const Scene scene = MakeScene(400, 6, 50);
  Rng rng(51);
  const int pose = 3;
  BaProblem problem = MotionOnlyProblem(scene, pose, 300, rng);
  ASSERT_GT(problem.observations.size(), 150u);
  // Some observations without depth (monocular rows).
  for (size_t o = 0; o < problem.observations.size(); o += 5) problem.observations[o].depth_m = 0;
  // The oracle problem leaves out the observations corrupted below.
  BaProblem clean = problem;
  clean.observations.clear();
  for (size_t o = 0; o < problem.observations.size(); ++o) {
    if (o % 29 != 3) clean.observations.push_back(problem.observations[o]);
  }
  // A few gross outliers ...
  for (size_t o = 3; o < problem.observations.size(); o += 29) {
    problem.observations[o].uv.x() += 40.0;
  }
  // ... and two keypoints matched to the same map point: the point is listed twice.
  problem.points.push_back(problem.points.front());
  problem.observations.push_back(problem.observations.front());
  const Eigen::Isometry3d& truth = scene.T_cw[static_cast<size_t>(pose)];
  ASSERT_GT(TranslationError(problem.poses[0].T_camera_world, truth), 0.03);
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  const BaResult oracle = SolveBundleAdjustment(clean, TestConfig());
  EXPECT_LT(TranslationError(result.poses[0].T_camera_world, truth), 0.005);
  EXPECT_LT(RotationErrorDeg(result.poses[0].T_camera_world, truth), 0.1);
  // Same as without the outliers up to the few genuine observations classified differently.
  EXPECT_LT(TranslationError(result.poses[0].T_camera_world, oracle.poses[0].T_camera_world), 1e-3);
  for (size_t o = 3; o + 1 < problem.observations.size(); o += 29) {
    EXPECT_FALSE(result.observation_inlier[o]) << o;
  }
  for (size_t j = 0; j < problem.points.size(); ++j) {
    EXPECT_EQ(result.points[j].p_world, problem.points[j].p_world);  // Fixed points stay.
  }
}

TEST(BundleAdjustmentTest, MotionOnlyFastPathMatchesCeres) {
  const Scene scene = MakeScene(400, 6, 55);
  Rng rng(56);
  BaProblem problem = MotionOnlyProblem(scene, 2, 300, rng);
  for (size_t o = 0; o < problem.observations.size(); o += 4) problem.observations[o].depth_m = 0;
  for (size_t o = 1; o < problem.observations.size(); o += 23) {
    problem.observations[o].uv.y() -= 30.0;
  }
  // Plane observations of fixed planes join the fast path too.
  for (int k : {0, 1}) {
    problem.planes.push_back({k, scene.planes[static_cast<size_t>(k)], true});
    problem.plane_observations.push_back(
        {2, k, scene.planes[static_cast<size_t>(k)].Transformed(scene.T_cw[2]), 0.01, 0.01});
  }
  BaConfig fast = TestConfig();
  BaConfig ceres_path = TestConfig();
  ceres_path.fast_single_pose = false;
  const BaResult a = SolveBundleAdjustment(problem, fast);
  const BaResult b = SolveBundleAdjustment(problem, ceres_path);
  EXPECT_LT(TranslationError(a.poses[0].T_camera_world, b.poses[0].T_camera_world), 1e-5);
  EXPECT_LT(RotationErrorDeg(a.poses[0].T_camera_world, b.poses[0].T_camera_world), 1e-4);
  EXPECT_EQ(a.observation_inlier, b.observation_inlier);
  EXPECT_NEAR(a.initial_cost, b.initial_cost, 1e-9 * b.initial_cost);
  EXPECT_NEAR(a.final_cost, b.final_cost, 1e-4 * b.final_cost);
  EXPECT_TRUE(a.converged);
  EXPECT_TRUE(b.converged);
}

// ----------------------------------------------------------------------------- validation

TEST(BundleAdjustmentTest, InvalidProblemsAndConfigsThrowNamingTheField) {
  const Scene scene = MakeScene(10, 2, 60);
  Rng rng(61);
  const BaProblem good = PerturbedProblem(scene, rng, 0.0, 0.0, 0.0);
  const auto message = [](const BaProblem& p, const BaConfig& c) {
    try {
      SolveBundleAdjustment(p, c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  BaProblem p = good;
  p.observations[0].point_id = 9999;
  EXPECT_NE(message(p, TestConfig()).find("observations[0].point_id"), std::string::npos);
  p = good;
  p.observations[1].sigma_px = 0.0;
  EXPECT_NE(message(p, TestConfig()).find("observations[1].sigma_px"), std::string::npos);
  p = good;
  p.poses.push_back(p.poses[0]);
  EXPECT_NE(message(p, TestConfig()).find("poses[2].id"), std::string::npos);
  p = good;
  p.points.push_back(p.points[0]);
  p.points.back().p_world.x() += 1.0;
  const std::string repeated = "points[" + std::to_string(p.points.size() - 1) + "].id";
  EXPECT_NE(message(p, TestConfig()).find(repeated), std::string::npos);
  p = good;
  p.priors.push_back({BaPlanePrior::Kind::kPerpendicular, 0, -1, Eigen::Vector3d::UnitZ(), 0.1});
  EXPECT_NE(message(p, TestConfig()).find("priors[0].plane_a"), std::string::npos);
  p = good;
  p.camera.fx = 0.0;
  EXPECT_NE(message(p, TestConfig()).find("BaProblem.camera"), std::string::npos);
  BaConfig c = TestConfig();
  c.max_iterations = 0;
  EXPECT_NE(message(good, c).find("BaConfig.max_iterations"), std::string::npos);
  c = TestConfig();
  c.chi2_rgbd = -1.0;
  EXPECT_NE(message(good, c).find("BaConfig.chi2_rgbd"), std::string::npos);
  c = TestConfig();
  c.plane_noise_passes = 0;
  EXPECT_NE(message(good, c).find("BaConfig.plane_noise_passes"), std::string::npos);
  c = TestConfig();
  c.plane_noise_min_dof = 0.0;
  EXPECT_NE(message(good, c).find("BaConfig.plane_noise_min_dof"), std::string::npos);
  EXPECT_EQ(message(good, TestConfig()), "no exception");
}

/// Collects the field names a VisitFields call reports.
struct NameCollector {
  std::vector<std::string> names;
  template <class F>
  void operator()(const char* name, F& /*field*/) {
    names.emplace_back(name);
  }
};

TEST(BundleAdjustmentTest, ConfigVisitsEveryFieldOnce) {
  BaConfig config;
  NameCollector collector;
  BaConfig::VisitFields(config, collector);
  std::vector<std::string> sorted = collector.names;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_EQ(collector.names.size(), 18u);
}

TEST(BundleAdjustmentTest, EmptyProblemReturnsItsInput) {
  BaProblem problem;
  problem.poses.push_back({3, Eigen::Isometry3d::Identity(), false});
  const BaResult result = SolveBundleAdjustment(problem, TestConfig());
  ASSERT_EQ(result.poses.size(), 1u);
  EXPECT_EQ(result.poses[0].id, 3);
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.iterations, 0);
}

// ------------------------------------------------------------- timing notes (not tests)

/// Median wall time of `f` in ms; `cpu_ms` gets the median process CPU time (the machine is
/// shared, so wall time includes waiting for a core).
template <class F>
double MedianMs(int repeats, F&& f, double* cpu_ms) {
  std::vector<double> ms, cpu;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    f();
    cpu.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + repeats / 2, ms.end());
  std::nth_element(cpu.begin(), cpu.begin() + repeats / 2, cpu.end());
  *cpu_ms = cpu[static_cast<size_t>(repeats / 2)];
  return ms[static_cast<size_t>(repeats / 2)];
}

TEST(BundleAdjustmentTest, DISABLED_MotionOnlyTiming) {
  const Scene scene = MakeScene(800, 6, 70);
  Rng rng(71);
  const BaProblem problem = MotionOnlyProblem(scene, 1, 300, rng);
  for (bool fast : {true, false}) {
    BaConfig config;  // Defaults: 10 iterations, 2 robust passes.
    config.fast_single_pose = fast;
    int iterations = 0;
    double cpu = 0.0;
    const double ms = MedianMs(
        500, [&] { iterations = SolveBundleAdjustment(problem, config).iterations; }, &cpu);
    std::printf(
        "motion-only (%s): %zu observations, %d iterations, median %.3f ms wall, %.3f ms "
        "CPU\n",
        fast ? "fast path" : "Ceres DENSE_QR", problem.observations.size(), iterations, ms, cpu);
  }
}

TEST(BundleAdjustmentTest, DISABLED_LocalBaTiming) {
  for (int per_plane : {60, 200}) {
    const Scene scene = MakeScene(per_plane, 10, 80);
    Rng rng(81);
    const BaProblem problem = PerturbedProblem(scene, rng, 0.005, 0.01, 0.01);
    BaConfig config;
    int iterations = 0;
    double cpu = 0.0;
    const double ms = MedianMs(
        9, [&] { iterations = SolveBundleAdjustment(problem, config).iterations; }, &cpu);
    std::printf(
        "local BA: 10 poses, %zu points, %zu observations, %d iterations, median %.1f ms "
        "wall, %.1f ms CPU\n",
        problem.points.size(), problem.observations.size(), iterations, ms, cpu);
  }
}

}  // namespace
}  // namespace strux::slam
