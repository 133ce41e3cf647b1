// `strux eval ate` as a process: TUM and 7-Scenes ground truth, JSON and plot outputs, and the
// errors (bad lines, no associated stamps, bad options) with a non-zero exit.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/apps/run_strux.hpp"
#include "tests/io/fixtures.hpp"

namespace strux {
namespace {

namespace fs = std::filesystem;
using strux::testing::RunResult;
using strux::testing::RunStrux;
using strux::testing::Slurp;
using strux::testing::TempDir;
using strux::testing::WriteText;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Camera-to-world pose of the test path at time t (s): a 3D curve with a slow turn.
Eigen::Isometry3d PathPose(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d(0.1, 1.0, 0.2).normalized()).matrix();
  T.translation() = Eigen::Vector3d(std::cos(0.5 * t), 0.5 * std::sin(0.8 * t), 0.2 * t);
  return T;
}

std::string TumLine(double t, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", t,
                T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(),
                q.w());
  return buf;
}

/// Ground truth at 30 Hz for `n` frames, pausing on each pair of frames, and an estimate moved
/// rigidly by `T_est_gt` whose frame 2k is `offset_m` along gt x off and frame 2k+1 the opposite:
/// the alignment stays exact and the ATE RMSE is offset_m.
void WriteOffsetPair(const std::string& gt_path, const std::string& est_path, int n,
                     double offset_m, double est_time_shift_s = 0.0) {
  Eigen::Isometry3d T_est_gt = Eigen::Isometry3d::Identity();
  T_est_gt.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).matrix();
  T_est_gt.translation() = Eigen::Vector3d(1.0, 2.0, -0.5);
  std::string gt = "# ground truth\n# timestamp tx ty tz qx qy qz qw\n", est = "# estimate\n";
  for (int i = 0; i < n; ++i) {
    const double t = 100.0 + i / 30.0;
    const Eigen::Isometry3d T_gt = PathPose(100.0 + (i / 2) * 2 / 30.0);
    Eigen::Isometry3d T_off = T_gt;
    T_off.translation().x() += (i % 2 == 0 ? offset_m : -offset_m);
    gt += TumLine(t, T_gt);
    est += TumLine(t + est_time_shift_s, T_est_gt * T_off);
  }
  WriteText(gt_path, gt);
  WriteText(est_path, est);
}

TEST(CmdEvalAte, ReportsTheKnownErrorAndWritesJsonAndPlots) {
  TempDir tmp("eval_ate");
  const std::string gt = tmp.str() + "/groundtruth.txt", est = tmp.str() + "/trajectory.txt";
  WriteOffsetPair(gt, est, 120, 0.025);
  const std::string json = tmp.str() + "/out/ate.json";
  const RunResult r = RunStrux(tmp, "eval ate --gt '" + gt + "' --est '" + est + "' --json '" +
                                        json + "' --plot '" + tmp.str() + "/out/top.png'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "ATE RMSE [m]")) << r.out;
  EXPECT_TRUE(Contains(r.out, "0.0250")) << r.out;
  EXPECT_TRUE(Contains(r.out, "100.0 %")) << r.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(json));
  EXPECT_NEAR(j.at("ate_m").at("rmse").get<double>(), 0.025, 1e-6);
  EXPECT_EQ(j.at("pairs").get<int>(), 120);
  EXPECT_NEAR(j.at("tracked_share").get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(fs::file_size(tmp.str() + "/out/top.png") > 1000);
  EXPECT_FALSE(fs::exists(json + ".partial"));
  const RunResult svg = RunStrux(tmp, "eval ate --gt '" + gt + "' --est '" + est + "' --plot '" +
                                          tmp.str() + "/top.svg' --scale");
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_TRUE(Contains(Slurp(tmp.str() + "/top.svg"), "<svg"));
  EXPECT_TRUE(Contains(svg.out, "sim(3)")) << svg.out;
}

TEST(CmdEvalAte, SevenScenesFolderIsTheGroundTruth) {
  TempDir tmp("eval_ate");
  const std::string dir = tmp.Sub("seq-01");
  std::string est = "# strux slam\n";
  for (int i = 0; i < 60; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/frame-%06d.pose.txt", i);
    strux::testing::WritePoseMatrix(dir + name, PathPose(i / 30.0).matrix());
    if (i < 45) est += TumLine(i / 30.0, PathPose(i / 30.0));  // lost after frame 44
  }
  WriteText(tmp.str() + "/slam/trajectory.txt", est);
  const std::string json = tmp.str() + "/ate.json";
  // --est may name the strux slam --out folder.
  const RunResult r = RunStrux(
      tmp, "eval ate --gt '" + dir + "' --est '" + tmp.str() + "/slam' --json '" + json + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "75.0 %")) << r.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(j.at("gt_poses").get<int>(), 60);
  EXPECT_EQ(j.at("pairs").get<int>(), 45);
  EXPECT_LT(j.at("ate_m").at("rmse").get<double>(), 1e-6);
}

TEST(CmdEvalAte, BadLinesAndUnmatchedStampsAreErrorsNamingTheFile) {
  TempDir tmp("eval_ate");
  const std::string gt = tmp.str() + "/gt.txt", est = tmp.str() + "/est.txt";
  WriteOffsetPair(gt, est, 30, 0.01);
  const std::string bad = tmp.str() + "/bad.txt";
  WriteText(bad, "# header\n100.0 0 0 0 0 0 0 1\n100.1 0 0 zero 0 0 0 1\n");
  RunResult r = RunStrux(tmp, "eval ate --gt '" + gt + "' --est '" + bad + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, bad) && Contains(r.err, "line 3")) << r.err;
  r = RunStrux(tmp, "eval ate --gt '" + bad + "' --est '" + est + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, bad) && Contains(r.err, "line 3")) << r.err;

  const std::string late = tmp.str() + "/late.txt";
  WriteOffsetPair(tmp.str() + "/gt2.txt", late, 30, 0.01, 50.0);
  r = RunStrux(tmp, "eval ate --gt '" + gt + "' --est '" + late + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, "0 estimated pose(s)") && Contains(r.err, "30 stamps, 150.000"))
      << r.err;

  r = RunStrux(tmp, "eval ate --gt '" + gt + "' --est '" + est + "' --max-time-diff-s 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, "max_time_diff_s")) << r.err;

  r = RunStrux(tmp, "eval ate --gt '" + gt + "' --est '" + est + "' --json '" + tmp.str() +
                        "/no.json' --plot '" + tmp.str() + "/top.jpg'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, ".png or .svg")) << r.err;
  EXPECT_FALSE(fs::exists(tmp.str() + "/no.json"));

  const std::string dir = tmp.Sub("7scenes");
  WriteText(dir + "/frame-000000.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 inf\n");
  r = RunStrux(tmp, "eval ate --gt '" + dir + "' --est '" + est + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, dir + "/frame-000000.pose.txt")) << r.err;
}

}  // namespace
}  // namespace strux
