// strux eval ate's core (eval/trajectory_eval.hpp, eval/trajectory_plot.hpp) and the 7-Scenes
// pose reader (io/seven_scenes_poses.hpp), on hand-made trajectories with known error.
#include "eval/trajectory_eval.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "eval/trajectory_plot.hpp"
#include "io/errors.hpp"
#include "io/seven_scenes_poses.hpp"
#include "io/trajectory.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::eval {
namespace {

using strux::testing::TempDir;

constexpr double kDegToRad = M_PI / 180.0;

/// A non-planar, non-collinear camera path (metres) at time t (s).
Eigen::Vector3d PathPoint(double t) {
  return {1.5 * std::cos(0.6 * t), 0.8 * std::sin(0.9 * t), 0.3 * t + 0.2 * std::sin(2.0 * t)};
}

/// Rotation of the camera at time t: a slow turn about a tilted axis.
Eigen::Quaterniond PathRotation(double t) {
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(0.4 * t, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()));
}

io::StampedPose Sample(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, int line) {
  io::StampedPose s;
  s.timestamp = t;
  s.t_world_camera = p;
  s.q_world_camera = q.normalized();
  s.line = line;
  return s;
}

/// `n` samples of the path at `rate_hz` from t0.
io::Trajectory PathTrajectory(int n, double rate_hz = 30.0, double t0 = 0.0,
                              const std::string& path = "gt.txt") {
  io::Trajectory traj;
  traj.path = path;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i / rate_hz;
    traj.samples.push_back(Sample(t, PathPoint(t), PathRotation(t), i + 1));
  }
  return traj;
}

/// `traj` with every pose moved by T (T * T_world_camera) and stamps shifted by dt.
io::Trajectory Transformed(const io::Trajectory& traj, const Eigen::Isometry3d& T, double dt = 0.0,
                           const std::string& path = "est.txt") {
  io::Trajectory out;
  out.path = path;
  for (const auto& s : traj.samples) {
    out.samples.push_back(Sample(s.timestamp + dt, T * s.t_world_camera,
                                 Eigen::Quaterniond(T.linear()) * s.q_world_camera, s.line));
  }
  return out;
}

Eigen::Isometry3d SomeRigidTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(2.0, -1.0, 0.5);
  return T;
}

TEST(TrajectoryEval, RigidlyMovedCopyHasZeroErrorAndRecoversTheTransform) {
  const io::Trajectory gt = PathTrajectory(200);
  const Eigen::Isometry3d T_est_gt = SomeRigidTransform();
  const io::Trajectory est = Transformed(gt, T_est_gt);
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, {});
  EXPECT_EQ(m.pairs.size(), 200u);
  EXPECT_NEAR(m.ate_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(m.ate_m.max, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.alignment.scale, 1.0);
  const Eigen::Isometry3d expected = T_est_gt.inverse();
  EXPECT_TRUE(m.alignment.T_gtworld_estworld.matrix().isApprox(expected.matrix(), 1e-9));
  EXPECT_NEAR(m.rpe.trans_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(m.rpe.rot_deg.rmse, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(m.tracked_share, 1.0);
}

TEST(TrajectoryEval, ScaledCopyNeedsSim3AndRecoversTheScale) {
  const io::Trajectory gt = PathTrajectory(120);
  io::Trajectory est = Transformed(gt, SomeRigidTransform());
  for (auto& s : est.samples) s.t_world_camera *= 0.5;  // the estimate is half size
  TrajectoryEvalConfig se3, sim3;
  sim3.with_scale = true;
  const TrajectoryMetrics rigid = EvaluateTrajectory(gt, est, se3);
  const TrajectoryMetrics similar = EvaluateTrajectory(gt, est, sim3);
  EXPECT_GT(rigid.ate_m.rmse, 0.1);
  EXPECT_NEAR(similar.ate_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(similar.alignment.scale, 2.0, 1e-9);
  EXPECT_NEAR(similar.rpe.trans_m.rmse, 0.0, 1e-9);
}

/// Ground truth that pauses: samples 2k and 2k+1 share a position, so offsets +d, -d on the two
/// leave the best alignment the identity (zero mean, zero cross-covariance with the path).
/// Pair k gets |d| = a for even k, b for odd k, along x.
void PausingPathWithOffsets(double a, double b, io::Trajectory& gt, io::Trajectory& est) {
  gt = io::Trajectory{"gt.txt", {}};
  est = io::Trajectory{"est.txt", {}};
  for (int i = 0; i < 160; ++i) {
    const double t = i / 30.0;
    const Eigen::Vector3d p = PathPoint((i / 2) * 2 / 30.0);
    const double e = ((i / 2) % 2 == 0 ? a : b) * (i % 2 == 0 ? 1.0 : -1.0);
    gt.samples.push_back(Sample(t, p, PathRotation(t), i + 1));
    est.samples.push_back(Sample(t, p + Eigen::Vector3d(e, 0, 0), PathRotation(t), i + 1));
  }
}

TEST(TrajectoryEval, AlternatingOffsetsGiveTheirRmseAfterAnyRigidMotion) {
  const double a = 0.03, b = 0.01;
  io::Trajectory gt, est;
  PausingPathWithOffsets(a, b, gt, est);
  const TrajectoryMetrics m = EvaluateTrajectory(gt, Transformed(est, SomeRigidTransform()), {});
  EXPECT_NEAR(m.ate_m.rmse, std::sqrt((a * a + b * b) / 2.0), 1e-9);
  EXPECT_NEAR(m.ate_m.mean, (a + b) / 2.0, 1e-9);
  EXPECT_NEAR(m.ate_m.median, (a + b) / 2.0, 1e-9);
  EXPECT_NEAR(m.ate_m.std, (a - b) / 2.0, 1e-9);
  EXPECT_NEAR(m.ate_m.min, b, 1e-9);
  EXPECT_NEAR(m.ate_m.max, a, 1e-9);
  ASSERT_EQ(m.ate_errors_m.size(), 160u);
  EXPECT_NEAR(m.ate_errors_m[0], a, 1e-9);
  EXPECT_NEAR(m.ate_errors_m[2], b, 1e-9);
}

TEST(TrajectoryEval, AlignmentMinimisesTheSquaredResiduals) {
  // Noisy estimate: no perturbation of the closed-form alignment may lower the cost.
  const io::Trajectory gt = PathTrajectory(90);
  io::Trajectory est = Transformed(gt, SomeRigidTransform());
  for (size_t i = 0; i < est.samples.size(); ++i) {
    est.samples[i].t_world_camera +=
        0.05 * Eigen::Vector3d(std::sin(7.0 * i), std::cos(11.0 * i), std::sin(3.0 * i + 1));
  }
  std::vector<Eigen::Vector3d> p_gt, p_est;
  for (size_t i = 0; i < gt.samples.size(); ++i) {
    p_gt.push_back(gt.samples[i].t_world_camera);
    p_est.push_back(est.samples[i].t_world_camera);
  }
  for (bool with_scale : {false, true}) {
    const TrajectoryAlignment best = AlignUmeyama(p_gt, p_est, with_scale);
    auto cost = [&](const TrajectoryAlignment& a) {
      double c = 0.0;
      for (double e : ComputeAte(p_gt, p_est, a)) c += e * e;
      return c;
    };
    const double c0 = cost(best);
    for (int k = 0; k < 7; ++k) {
      TrajectoryAlignment a = best;
      if (k < 3) a.T_gtworld_estworld.translation()[k] += 1e-3;
      if (k >= 3 && k < 6) {
        a.T_gtworld_estworld.linear() =
            Eigen::AngleAxisd(1e-3, Eigen::Vector3d::Unit(k - 3)).toRotationMatrix() *
            a.T_gtworld_estworld.linear();
      }
      if (k == 6) a.scale *= 1.001;
      EXPECT_GT(cost(a), c0) << "perturbation " << k << (with_scale ? " (sim3)" : "");
    }
  }
}

TEST(TrajectoryEval, AssociationTakesClosestStampsOnceEach) {
  io::Trajectory gt{"gt.txt", {}}, est{"est.txt", {}};
  for (double t : {1.0, 1.1, 1.2}) gt.samples.push_back(Sample(t, PathPoint(t), {1, 0, 0, 0}, 0));
  // 1.012 loses gt 1.0 to 1.005; 1.19 and 1.215 both want 1.2 (1.19 is closer); 1.3 has none.
  for (double t : {1.005, 1.012, 1.095, 1.19, 1.215, 1.3})
    est.samples.push_back(Sample(t, PathPoint(t), {1, 0, 0, 0}, 0));
  const std::vector<TimePair> pairs = AssociateByTime(gt, est, 0.02);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].gt, 0u);
  EXPECT_EQ(pairs[0].est, 0u);
  EXPECT_EQ(pairs[1].gt, 1u);
  EXPECT_EQ(pairs[1].est, 2u);
  EXPECT_EQ(pairs[2].gt, 2u);
  EXPECT_EQ(pairs[2].est, 3u);
}

TEST(TrajectoryEval, TimeOffsetsWithinToleranceAssociateAndBeyondFail) {
  const io::Trajectory gt = PathTrajectory(60, 10.0);  // 0.1 s apart: one candidate per stamp
  const TrajectoryMetrics within =
      EvaluateTrajectory(gt, Transformed(gt, Eigen::Isometry3d::Identity(), 0.015), {});
  EXPECT_EQ(within.pairs.size(), 60u);
  EXPECT_NEAR(within.ate_m.rmse, 0.0, 1e-9);
  const io::Trajectory late = Transformed(gt, Eigen::Isometry3d::Identity(), 0.025);
  EXPECT_TRUE(AssociateByTime(gt, late, 0.02).empty());
  try {
    EvaluateTrajectory(gt, late, {});
    FAIL() << "expected an error";
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("est.txt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("60 stamps, 0.025 to 5.925 s"), std::string::npos) << msg;
    EXPECT_NE(msg.find("60 stamps, 0.000 to 5.900 s"), std::string::npos) << msg;
  }
  TrajectoryEvalConfig wide;
  wide.max_time_diff_s = 0.03;
  EXPECT_EQ(EvaluateTrajectory(gt, late, wide).pairs.size(), 60u);
}

TEST(TrajectoryEval, TrackedShareCountsAssociatedGroundTruthPoses) {
  const io::Trajectory gt = PathTrajectory(100);
  io::Trajectory est = Transformed(gt, SomeRigidTransform());
  est.samples.erase(est.samples.begin() + 20, est.samples.begin() + 50);  // lost for 1 s
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, {});
  EXPECT_EQ(m.pairs.size(), 70u);
  EXPECT_NEAR(m.tracked_share, 0.70, 1e-12);
  EXPECT_NE(FormatTrajectoryTable(m).find("70.0 %"), std::string::npos);
}

TEST(TrajectoryEval, RpeMeasuresTranslationalDriftPerSecond) {
  // Ground truth moves along x at 1 m/s; the estimate also drifts 5 cm/s along y.
  io::Trajectory gt{"gt.txt", {}}, est{"est.txt", {}};
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 10.0;
    gt.samples.push_back(Sample(t, {t, 0.1 * std::sin(t), 0.0}, {1, 0, 0, 0}, i + 1));
    est.samples.push_back(Sample(t, {t, 0.1 * std::sin(t) + 0.05 * t, 0.0}, {1, 0, 0, 0}, i + 1));
  }
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, {});
  EXPECT_EQ(m.rpe.trans_m.count, 91u);  // start stamps 0 .. 9 s
  EXPECT_NEAR(m.rpe.trans_m.rmse, 0.05, 1e-6);
  EXPECT_NEAR(m.rpe.trans_m.max, 0.05, 1e-6);
  EXPECT_NEAR(m.rpe.rot_deg.rmse, 0.0, 1e-6);
  TrajectoryEvalConfig two_s;
  two_s.rpe_delta_s = 2.0;
  EXPECT_NEAR(EvaluateTrajectory(gt, est, two_s).rpe.trans_m.rmse, 0.10, 1e-6);
}

TEST(TrajectoryEval, RpeMeasuresRotationalDriftPerSecond) {
  // Same positions; the estimate's heading drifts 2 deg/s about z.
  const io::Trajectory gt = PathTrajectory(121, 20.0);
  io::Trajectory est = gt;
  for (auto& s : est.samples)
    s.q_world_camera = Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * kDegToRad * s.timestamp,
                                                            Eigen::Vector3d::UnitZ())) *
                       s.q_world_camera;
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, {});
  EXPECT_EQ(m.rpe.rot_deg.count, 101u);
  EXPECT_NEAR(m.rpe.rot_deg.rmse, 2.0, 1e-6);
  EXPECT_NEAR(m.rpe.rot_deg.min, 2.0, 1e-6);
  EXPECT_NEAR(m.ate_m.rmse, 0.0, 1e-9);
}

TEST(TrajectoryEval, ErrorStatsFollowNumpy) {
  const ErrorStats s = ComputeErrorStats({3.0, 1.0, 4.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(ComputeErrorStats({5.0, 1.0, 2.0}).median, 2.0);
  EXPECT_EQ(ComputeErrorStats({}).count, 0u);
}

TEST(TrajectoryEval, BadTrajectoriesAndConfigsAreClearErrors) {
  const io::Trajectory gt = PathTrajectory(30);
  io::Trajectory est = gt;
  est.path = "est.txt";
  est.samples[4].finite = false;
  est.samples[4].line = 7;
  try {
    EvaluateTrajectory(gt, est, {});
    FAIL() << "expected an error";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), "est.txt");
    EXPECT_NE(std::string(e.what()).find("line 7: pose has non-finite values"), std::string::npos)
        << e.what();
  }
  io::Trajectory repeated = gt;
  repeated.samples[3].timestamp = repeated.samples[2].timestamp;
  EXPECT_THROW(EvaluateTrajectory(gt, repeated, {}), io::InputError);
  io::Trajectory two = gt;
  two.samples.resize(2);
  try {
    EvaluateTrajectory(gt, two, {});
    FAIL() << "expected an error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EvaluateTrajectory(gt, io::Trajectory{"empty.txt", {}}, {}), io::InputError);
  for (double bad : {0.0, -0.01, std::nan("")}) {
    TrajectoryEvalConfig c;
    c.max_time_diff_s = bad;
    EXPECT_THROW(EvaluateTrajectory(gt, gt, c), std::invalid_argument) << bad;
  }
}

/// Writes a 7-Scenes pose folder: frames `first`..`first + n - 1` of the path at 30 Hz.
void WriteSevenScenesPoses(const std::string& dir, int first, int n) {
  for (int i = first; i < first + n; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = PathRotation(i / 30.0).toRotationMatrix();
    T.translation() = PathPoint(i / 30.0);
    char name[64];
    std::snprintf(name, sizeof(name), "/frame-%06d.pose.txt", i);
    strux::testing::WritePoseMatrix(dir + name, T.matrix());
  }
}

TEST(TrajectoryEval, SevenScenesFolderIsGroundTruthAtThirtyHertz) {
  TempDir tmp("ate");
  const std::string dir = tmp.Sub("seq-01");
  WriteSevenScenesPoses(dir, 10, 40);
  strux::testing::WriteText(dir + "/frame-000010.color.png.txt", "not a pose file\n");
  const io::Trajectory gt = ReadGroundTruthTrajectory(dir);
  ASSERT_EQ(gt.samples.size(), 40u);
  EXPECT_DOUBLE_EQ(gt.samples.front().timestamp, 10.0 / 30.0);
  EXPECT_DOUBLE_EQ(gt.samples.back().timestamp, 49.0 / 30.0);
  EXPECT_TRUE(gt.samples[5].t_world_camera.isApprox(PathPoint(15.0 / 30.0), 1e-7));
  // An estimate as strux slam writes it (TUM, %.6f stamps), moved rigidly, half of the frames.
  io::Trajectory est = Transformed(gt, SomeRigidTransform(), 0.0, tmp.str() + "/trajectory.txt");
  est.samples.resize(20);
  io::WriteTumTrajectory(est.path, est.samples);
  const TrajectoryMetrics m =
      EvaluateTrajectory(gt, io::ReadTumTrajectory(est.path), TrajectoryEvalConfig{});
  EXPECT_EQ(m.pairs.size(), 20u);
  EXPECT_NEAR(m.tracked_share, 0.5, 1e-12);
  EXPECT_LT(m.ate_m.rmse, 1e-6);
}

TEST(TrajectoryEval, BadSevenScenesPoseFileIsNamed) {
  TempDir tmp("ate");
  const std::string dir = tmp.Sub("seq");
  WriteSevenScenesPoses(dir, 0, 5);
  strux::testing::WriteText(dir + "/frame-000003.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
  try {
    ReadGroundTruthTrajectory(dir);
    FAIL() << "expected an error";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), dir + "/frame-000003.pose.txt");
    EXPECT_NE(std::string(e.what()).find("16 numbers"), std::string::npos) << e.what();
  }
  strux::testing::WriteText(dir + "/frame-000003.pose.txt",
                            "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THROW(io::ReadSevenScenesPoses(dir), io::InputError);
  EXPECT_THROW(io::ReadSevenScenesPoses(tmp.Sub("empty")), io::BadDatasetError);
}

TEST(TrajectoryEval, JsonHoldsTheReportedNumbers) {
  io::Trajectory gt, est;
  PausingPathWithOffsets(0.02, 0.02, gt, est);
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, {});
  const nlohmann::json j = nlohmann::json::parse(TrajectoryMetricsJson(m));
  EXPECT_EQ(j.at("pairs").get<size_t>(), m.pairs.size());
  EXPECT_DOUBLE_EQ(j.at("ate_m").at("rmse").get<double>(), m.ate_m.rmse);
  EXPECT_NEAR(j.at("ate_m").at("rmse").get<double>(), 0.02, 1e-9);
  EXPECT_DOUBLE_EQ(j.at("tracked_percent").get<double>(), 100.0);
  EXPECT_EQ(j.at("alignment").at("type").get<std::string>(), "se3");
  EXPECT_EQ(j.at("rpe").at("pairs").get<size_t>(), m.rpe.trans_m.count);
  EXPECT_DOUBLE_EQ(j.at("rpe").at("rot_deg").at("rmse").get<double>(), m.rpe.rot_deg.rmse);
  EXPECT_EQ(j.at("gt_time_range_s").at(1).get<double>(), m.gt_t1);
}

TEST(TrajectoryPlot, ShowsTheTwoAxesOfLargestExtent) {
  io::Trajectory flat{"gt.txt", {}};
  for (int i = 0; i < 10; ++i)
    flat.samples.push_back(Sample(i, {0.5 * i, 0.01 * (i % 2), -0.3 * i}, {1, 0, 0, 0}, i + 1));
  const PlotAxes axes = ChoosePlotAxes(flat);
  EXPECT_EQ(axes.horizontal, 0);
  EXPECT_EQ(axes.vertical, 2);
  const TrajectoryMetrics m = EvaluateTrajectory(flat, flat, {});
  const std::string svg = TrajectoryPlotSvg(flat, flat, m);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("x-z plane"), std::string::npos);
  EXPECT_NE(svg.find(">x [m]<"), std::string::npos);
  EXPECT_NE(svg.find(">z [m]<"), std::string::npos);
  EXPECT_NE(svg.find("ground truth (10 poses)"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST(TrajectoryPlot, WritesPngAndSvgAndRejectsOtherExtensions) {
  TempDir tmp("ate");
  const io::Trajectory gt = PathTrajectory(90);
  io::Trajectory est = Transformed(gt, SomeRigidTransform());
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, {});
  WriteTrajectoryPlot(gt, est, m, tmp.str() + "/plot.png");
  const cv::Mat png = cv::imread(tmp.str() + "/plot.png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 1000);
  EXPECT_EQ(png.rows, 800);
  EXPECT_LT(cv::mean(png)[0], 254.0);  // something was drawn on the white page
  WriteTrajectoryPlot(gt, est, m, tmp.str() + "/plot.svg");
  EXPECT_NE(strux::testing::Slurp(tmp.str() + "/plot.svg").find("<polyline"), std::string::npos);
  EXPECT_THROW(WriteTrajectoryPlot(gt, est, m, tmp.str() + "/plot.jpg"), io::InputError);
}

}  // namespace
}  // namespace strux::eval
