/// Strongly tilted hand-held walks (TrajectoryConfig::max_roll_deg / max_pitch_deg) and drifted
/// poses (ApplyPoseDrift).
#include <gtest/gtest.h>

#include <cmath>

#include "synth/pose_drift.hpp"
#include "synth/presets.hpp"
#include "synth/trajectory.hpp"

namespace strux::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Pitch (up positive) and roll of a camera-to-world pose, degrees (PoseFromYawPitchRoll's
/// convention: camera z forward, roll about it from the horizontal x axis).
std::pair<double, double> PitchRollDeg(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d z = T.linear().col(2), x = T.linear().col(0);
  const Eigen::Vector3d x0 = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y0 = z.cross(x0);
  return {std::asin(z.z()) / kDeg, std::atan2(x.dot(y0), x.dot(x0)) / kDeg};
}

Trajectory Walk(const std::string& preset, double max_roll, double max_pitch, int frames = 900) {
  const SceneModel m = BuildScene(MakePreset(preset, 1));
  TrajectoryConfig cfg;
  cfg.frames = frames;
  cfg.max_roll_deg = max_roll;
  cfg.max_pitch_deg = max_pitch;
  return GenerateTrajectory(m, cfg, 1);
}

/// Over a 30 s walk the roll and pitch reach +-max (within the shake's 0.5 degrees), never
/// exceed it, and change smoothly (at most 2 degrees per frame at 30 Hz).
TEST(SynthTiltedWalk, RollAndPitchReachTheirMaximaAndStayWithin) {
  for (const auto& [roll_max, pitch_max] : {std::pair{45.0, 60.0}, std::pair{10.0, 20.0}}) {
    SCOPED_TRACE("max roll " + std::to_string(roll_max) + ", pitch " + std::to_string(pitch_max));
    for (const char* preset : {"room", "kitchen"}) {
      const Trajectory t = Walk(preset, roll_max, pitch_max);
      double roll_lo = 1e9, roll_hi = -1e9, pitch_lo = 1e9, pitch_hi = -1e9;
      std::pair<double, double> prev = PitchRollDeg(t.T_world_camera[0]);
      for (const auto& T : t.T_world_camera) {
        const auto [pitch, roll] = PitchRollDeg(T);
        ASSERT_LE(std::abs(roll), roll_max + 1e-9);
        ASSERT_LE(std::abs(pitch), pitch_max + 1e-9);
        EXPECT_LT(std::abs(roll - prev.second), 2.0);
        EXPECT_LT(std::abs(pitch - prev.first), 2.0);
        prev = {pitch, roll};
        roll_lo = std::min(roll_lo, roll);
        roll_hi = std::max(roll_hi, roll);
        pitch_lo = std::min(pitch_lo, pitch);
        pitch_hi = std::max(pitch_hi, pitch);
      }
      EXPECT_GT(roll_hi, roll_max - 0.5);
      EXPECT_LT(roll_lo, -roll_max + 0.5);
      EXPECT_GT(pitch_hi, pitch_max - 0.5);
      EXPECT_LT(pitch_lo, -pitch_max + 0.5);
    }
  }
}

/// The tilt changes only the angle it is set for: the path and the other angle are those of the
/// default walk (the default walk is the one without the options).
TEST(SynthTiltedWalk, OnlyTheTiltedAngleChanges) {
  const Trajectory base = Walk("room", 0.0, 0.0, 300), pitched = Walk("room", 0.0, 40.0, 300),
                   rolled = Walk("room", 30.0, 0.0, 300);
  double pitch_diff = 0.0, roll_diff = 0.0;
  for (size_t i = 0; i < base.T_world_camera.size(); ++i) {
    EXPECT_EQ(base.T_world_camera[i].translation(), pitched.T_world_camera[i].translation());
    EXPECT_EQ(base.T_world_camera[i].translation(), rolled.T_world_camera[i].translation());
    const auto b = PitchRollDeg(base.T_world_camera[i]),
               p = PitchRollDeg(pitched.T_world_camera[i]),
               r = PitchRollDeg(rolled.T_world_camera[i]);
    EXPECT_NEAR(b.second, p.second, 1e-9);  // roll kept when only the pitch sweeps
    EXPECT_NEAR(b.first, r.first, 1e-9);    // pitch kept when only the roll sweeps
    pitch_diff = std::max(pitch_diff, std::abs(b.first - p.first));
    roll_diff = std::max(roll_diff, std::abs(b.second - r.second));
  }
  EXPECT_GT(pitch_diff, 20.0);
  EXPECT_GT(roll_diff, 20.0);
}

/// A maximum below the shake amplitude (0.25 degrees) still bounds the angle.
TEST(SynthTiltedWalk, TinyMaximumStillBounds) {
  const Trajectory t = Walk("room", 0.1, 0.2, 300);
  for (const auto& T : t.T_world_camera) {
    const auto [pitch, roll] = PitchRollDeg(T);
    EXPECT_LE(std::abs(roll), 0.1 + 1e-9);
    EXPECT_LE(std::abs(pitch), 0.2 + 1e-9);
  }
}

TEST(SynthTiltedWalk, Validation) {
  TrajectoryConfig cfg;
  EXPECT_NO_THROW(cfg.Validate());
  for (const auto& [roll, pitch] :
       {std::pair{-1.0, 0.0}, std::pair{91.0, 0.0}, std::pair{0.0, -1.0}, std::pair{0.0, 81.0},
        std::pair{std::nan(""), 0.0}}) {
    cfg.max_roll_deg = roll;
    cfg.max_pitch_deg = pitch;
    EXPECT_THROW(cfg.Validate(), std::invalid_argument) << roll << " " << pitch;
  }
  cfg.max_roll_deg = 90.0;
  cfg.max_pitch_deg = 80.0;
  EXPECT_NO_THROW(cfg.Validate());
}

/// Drift starts at zero, stays within its rates times the distance walked, grows with the
/// distance, and its tilt is exactly the angle by which the drifted poses misplace gravity.
TEST(SynthPoseDrift, GrowsWithDistanceWithinItsRates) {
  const Trajectory t = Walk("corridors", 0.0, 0.0, 900);
  PoseDriftConfig cfg;
  cfg.trans_cm_per_m = 2.0;
  cfg.yaw_deg_per_m = 0.5;
  cfg.tilt_deg_per_m = 0.3;
  const DriftedPoses d = ApplyPoseDrift(t.T_world_camera, cfg, 1);
  const auto& gt = t.T_world_camera;
  ASSERT_EQ(d.T_world_camera.size(), gt.size());
  EXPECT_EQ(d.T_world_camera[0].matrix(), gt[0].matrix());
  double walked = 0.0;
  const Eigen::Vector3d g(0, 0, -1);
  for (size_t i = 0; i < gt.size(); ++i) {
    if (i > 0) walked += (gt[i].translation() - gt[i - 1].translation()).norm();
    ASSERT_NEAR(d.walked_m[i], walked, 1e-9);
    const Eigen::Vector3d e = d.T_world_camera[i].translation() - gt[i].translation();
    EXPECT_LT((e - d.trans_error_m[i]).norm(), 1e-12);
    EXPECT_LE(e.norm(), 0.02 * walked + 1e-12);
    EXPECT_LE(std::abs(d.yaw_error_rad[i]), 0.5 * kDeg * walked + 1e-12);
    EXPECT_LE(d.tilt_error_rad[i], 0.3 * kDeg * walked + 1e-12);
    const Eigen::Vector3d g_true = gt[i].linear().transpose() * g;
    const Eigen::Vector3d g_drift = d.T_world_camera[i].linear().transpose() * g;
    EXPECT_NEAR(std::acos(std::clamp(g_true.dot(g_drift), -1.0, 1.0)), d.tilt_error_rad[i], 1e-6);
    const double rot =
        Eigen::AngleAxisd(d.T_world_camera[i].linear() * gt[i].linear().transpose()).angle();
    EXPECT_LE(rot, std::abs(d.yaw_error_rad[i]) + d.tilt_error_rad[i] + 1e-9);
  }
  ASSERT_GT(walked, 5.0);
  // Grows with the distance: a quarter of the way it is smaller than at the end, which is a
  // good part of the largest possible drift.
  size_t quarter = 0;
  while (d.walked_m[quarter] < 0.25 * walked) ++quarter;
  EXPECT_LT(d.trans_error_m[quarter].norm(), d.trans_error_m.back().norm());
  EXPECT_GT(d.trans_error_m.back().norm(), 0.3 * 0.02 * walked);
  EXPECT_GT(d.tilt_error_rad.back(), 0.3 * 0.3 * kDeg * walked);
  EXPECT_GT(d.tilt_error_rad.back(), d.tilt_error_rad[quarter]);
  EXPECT_GT(std::abs(d.yaw_error_rad.back()), 0.0);
}

TEST(SynthPoseDrift, OffIsIdentityAndSeedsAreDeterministic) {
  const Trajectory t = Walk("room", 0.0, 0.0, 120);
  PoseDriftConfig off;
  EXPECT_FALSE(off.Enabled());
  const DriftedPoses same = ApplyPoseDrift(t.T_world_camera, off, 1);
  for (size_t i = 0; i < t.T_world_camera.size(); ++i)
    EXPECT_EQ(same.T_world_camera[i].matrix(), t.T_world_camera[i].matrix());
  PoseDriftConfig on;
  on.trans_cm_per_m = 3.0;
  EXPECT_TRUE(on.Enabled());
  const DriftedPoses a = ApplyPoseDrift(t.T_world_camera, on, 4),
                     b = ApplyPoseDrift(t.T_world_camera, on, 4),
                     c = ApplyPoseDrift(t.T_world_camera, on, 5);
  EXPECT_EQ(a.T_world_camera.back().matrix(), b.T_world_camera.back().matrix());
  EXPECT_NE(a.T_world_camera.back().translation(), c.T_world_camera.back().translation());
  // Translation drift only: the rotations stay exact.
  for (size_t i = 0; i < t.T_world_camera.size(); ++i)
    EXPECT_EQ(a.T_world_camera[i].linear(), t.T_world_camera[i].linear());
  EXPECT_TRUE(ApplyPoseDrift({}, on, 1).T_world_camera.empty());
}

TEST(SynthPoseDrift, Validation) {
  PoseDriftConfig cfg;
  EXPECT_NO_THROW(cfg.Validate());
  cfg.yaw_deg_per_m = -0.1;
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
  cfg.yaw_deg_per_m = 0.0;
  cfg.trans_cm_per_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
  cfg.trans_cm_per_m = 1.0;
  cfg.wander_per_sqrt_m = -1.0;
  EXPECT_THROW(ApplyPoseDrift({Eigen::Isometry3d::Identity()}, cfg, 1), std::invalid_argument);
}

}  // namespace
}  // namespace strux::synth
