// io::WithTrajectory (`strux map --poses FILE`) over a small TUM fixture sequence.
#include "io/posed_dataset.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "io/dataset.hpp"
#include "io/trajectory.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

using strux::testing::FixturePose;
using strux::testing::TempDir;
using strux::testing::Times;
using strux::testing::WriteText;

constexpr int kFrames = 6;  // WriteSimpleTum: depth at t = 1.0 s + i / 30

StampedPose Sample(double t, const Eigen::Isometry3d& T) {
  StampedPose p;
  p.timestamp = t;
  p.t_world_camera = T.translation();
  p.q_world_camera = Eigen::Quaterniond(T.linear());
  return p;
}

/// The fixture sequence with ground truth that is NOT the trajectory under test (identity
/// poses) and a gravity.txt, so that both must be replaced by the wrapper.
std::string WriteSequence(const TempDir& tmp) {
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, kFrames);
  WriteText(dir + "/groundtruth.txt", "0.5 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 1\n");
  WriteText(dir + "/gravity.txt", "0 0 -9.81\n");
  return dir;
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const BadDatasetError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

TEST(WithTrajectory, PosesAtFrameTimestampsAreTheFilesPoses) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  std::vector<StampedPose> samples;
  for (int i = 0; i < kFrames; ++i) samples.push_back(Sample(Times(kFrames)[i], FixturePose(i)));
  const std::string traj = tmp.str() + "/est.txt";
  WriteTumTrajectory(traj, samples);
  auto base = OpenDataset("tum:" + dir);
  const PinholeCamera cam = base->Camera();
  const auto ds = WithTrajectory(std::move(base), traj);
  ASSERT_EQ(ds->size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(ds->Camera().fx, cam.fx);
  EXPECT_NE(ds->Describe().find(traj), std::string::npos) << ds->Describe();
  for (int i = 0; i < kFrames; ++i) {
    const RgbdFrame f = ds->Read(static_cast<size_t>(i));
    ASSERT_TRUE(f.T_world_camera.has_value()) << i;
    EXPECT_TRUE(f.T_world_camera->matrix().isApprox(FixturePose(i).matrix(), 1e-5))
        << i << "\n"
        << f.T_world_camera->matrix();
    EXPECT_EQ(f.depth.width(), strux::testing::kW);  // the base frame's images are kept
  }
}

TEST(WithTrajectory, InterpolatesBetweenSamples) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  // Samples at 15 Hz from t = 1.0: frame i (30 Hz) is sample i / 2, odd frames halfway.
  std::vector<StampedPose> samples;
  for (int k = 0; k < kFrames; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.2 * k, 0.0, 1.0);
    T.linear() = Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ()).matrix();
    samples.push_back(Sample(1.0 + k / 15.0, T));
  }
  const std::string traj = tmp.str() + "/est.txt";
  WriteTumTrajectory(traj, samples);
  const auto ds = WithTrajectory(OpenDataset("tum:" + dir), traj);
  for (int i = 0; i < kFrames; ++i) {
    const RgbdFrame f = ds->Read(static_cast<size_t>(i));
    ASSERT_TRUE(f.T_world_camera.has_value()) << i;
    const double k = i / 2.0;
    EXPECT_TRUE(f.T_world_camera->translation().isApprox(Eigen::Vector3d(0.2 * k, 0.0, 1.0), 1e-5))
        << i << ": " << f.T_world_camera->translation().transpose();
    EXPECT_NEAR(Eigen::AngleAxisd(f.T_world_camera->linear()).angle(), 0.1 * k, 1e-5) << i;
  }
}

TEST(WithTrajectory, FewerPosesThanFramesIsABadDatasetNamingTheFile) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  std::vector<StampedPose> samples;
  for (int i = 0; i < kFrames - 1; ++i)
    samples.push_back(Sample(Times(kFrames)[i], FixturePose(i)));
  const std::string traj = tmp.str() + "/short.txt";
  WriteTumTrajectory(traj, samples);
  const auto posed = WithTrajectory(OpenDataset("tum:" + dir), traj);
  const std::string msg = Message([&] { CheckPoseCount(*posed, kFrames); });
  EXPECT_NE(msg.find(traj), std::string::npos) << msg;
  EXPECT_NE(msg.find("5 poses"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("wrong exception type"), std::string::npos) << msg;
  // A run over fewer frames than the trajectory has poses is fine (--frames A:B).
  EXPECT_NO_THROW(CheckPoseCount(*posed, kFrames - 1));
  EXPECT_NO_THROW(CheckPoseCount(*OpenDataset("tum:" + dir), 1000));  // not a trajectory
}

TEST(WithTrajectory, NonFinitePoseNamesFileAndLine) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  for (int i = 0; i < kFrames; ++i) {
    const std::string tx = i == 2 ? "nan" : "0.1";
    text += strux::testing::Stamp(Times(kFrames)[i]) + " " + tx + " 0 1 0 0 0 1\n";
  }
  const std::string traj = tmp.str() + "/nan.txt";
  WriteText(traj, text);
  const std::string msg = Message([&] { WithTrajectory(OpenDataset("tum:" + dir), traj); });
  EXPECT_NE(msg.find(traj), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 4"), std::string::npos) << msg;  // the comment is line 1
  EXPECT_EQ(msg.find("wrong exception type"), std::string::npos) << msg;
}

TEST(WithTrajectory, MissingFileIsABadDatasetNamingIt) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  const std::string traj = tmp.str() + "/none.txt";
  const std::string msg = Message([&] { WithTrajectory(OpenDataset("tum:" + dir), traj); });
  EXPECT_NE(msg.find(traj), std::string::npos) << msg;
  EXPECT_EQ(msg.find("wrong exception type"), std::string::npos) << msg;
}

TEST(WithTrajectory, FramesPastTheEndBeyondMaxGapHaveNoPose) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  // kFrames samples at 60 Hz from t = 1.0 + 1/30 to 1.0 + 1/30 + 5/60 (1.117 s); the frames are
  // at 1.0 + i / 30 (1.0 ... 1.167 s), enough poses but not covering the sequence's ends.
  std::vector<StampedPose> samples;
  for (int k = 0; k < kFrames; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1.0, 0.0, 0.1 * k);
    samples.push_back(Sample(1.0 + 1.0 / 30 + k / 60.0, T));
  }
  const std::string traj = tmp.str() + "/est.txt";
  WriteTumTrajectory(traj, samples);
  const double t_first = samples.front().timestamp, t_last = samples.back().timestamp;
  const auto ds = WithTrajectory(OpenDataset("tum:" + dir), traj, /*max_gap_s=*/0.01);
  for (int i = 0; i < kFrames; ++i) {
    const RgbdFrame f = ds->Read(static_cast<size_t>(i));
    const double gap = std::max(t_first - f.timestamp, f.timestamp - t_last);
    if (gap > 0.01) {
      EXPECT_FALSE(f.T_world_camera.has_value()) << i << " gap " << gap;
    } else {
      ASSERT_TRUE(f.T_world_camera.has_value()) << i << " gap " << gap;
    }
  }
  // Frame 0 is 1/30 s before the first sample, frames 4 and 5 are 1/60 and 1/20 s past the end.
  EXPECT_FALSE(ds->Read(0).T_world_camera.has_value());
  EXPECT_TRUE(ds->Read(1).T_world_camera.has_value());  // the first sample
  EXPECT_TRUE(ds->Read(3).T_world_camera.has_value());
  EXPECT_FALSE(ds->Read(4).T_world_camera.has_value());
  EXPECT_FALSE(ds->Read(5).T_world_camera.has_value());
  // Within max_gap_s a frame just outside takes the end pose.
  const auto loose = WithTrajectory(OpenDataset("tum:" + dir), traj, /*max_gap_s=*/0.04);
  const RgbdFrame f0 = loose->Read(0), f4 = loose->Read(4);
  ASSERT_TRUE(f0.T_world_camera.has_value());
  ASSERT_TRUE(f4.T_world_camera.has_value());
  EXPECT_TRUE(f0.T_world_camera->translation().isApprox(samples.front().t_world_camera, 1e-9));
  EXPECT_TRUE(f4.T_world_camera->translation().isApprox(samples.back().t_world_camera, 1e-9));
  EXPECT_FALSE(loose->Read(5).T_world_camera.has_value());
}

TEST(WithTrajectory, DropsTheDatasetsGravity) {
  TempDir tmp;
  const std::string dir = WriteSequence(tmp);
  std::vector<StampedPose> samples;
  for (int i = 0; i < kFrames; ++i) samples.push_back(Sample(Times(kFrames)[i], FixturePose(i)));
  const std::string traj = tmp.str() + "/est.txt";
  WriteTumTrajectory(traj, samples);
  auto base = OpenDataset("tum:" + dir);
  ASSERT_TRUE(base->GravityWorld().has_value());  // gravity.txt
  const auto ds = WithTrajectory(std::move(base), traj);
  EXPECT_FALSE(ds->GravityWorld().has_value());
}

}  // namespace
}  // namespace strux::io
