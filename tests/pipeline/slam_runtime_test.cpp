// The SLAM system end to end on a rendered strux synth sequence: tracking accuracy against the
// ground truth, a lost stretch (black, depthless frames) recovered from, and determinism of the
// synchronous mode.
#include "strux/pipeline/slam_runtime.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "backends/orb/orb_extractor.hpp"
#include "io/dataset.hpp"
#include "synth/presets.hpp"
#include "synth/sequence.hpp"

namespace strux::pipeline {
namespace {

namespace fs = std::filesystem;

/// A rendered room walk, made once for all tests of this file.
class SlamRuntimeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("strux_slam_runtime_" + std::to_string(::getpid())));
    synth::SynthConfig cfg;
    cfg.seed = 2;
    // The first 120 frames of this 300-frame walk see textured walls and furniture throughout
    // (later ones face a plain wall, where no visual SLAM can track).
    cfg.trajectory.frames = 300;
    cfg.write_seg = false;
    synth::WriteSynthSequence(synth::MakePreset("room", 2), cfg, dir_->string());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  /// Runs the SLAM (synchronous) over the sequence; `damage` may edit each frame first.
  static std::vector<SlamPose> Run(bool constraints, std::vector<SlamFrameReport>* reports,
                                   const std::function<void(RgbdFrame&)>& damage = {},
                                   const fs::path* dir = nullptr, size_t frames = kFrames,
                                   const std::function<void(SlamConfig&)>& configure = {}) {
    const auto dataset = io::OpenDataset("tum:" + (dir ? *dir : *dir_).string());
    PipelineConfig pipeline_cfg;
    SlamConfig cfg;
    cfg.local_mapping.constraints.enabled = constraints;
    if (configure) configure(cfg);
    auto pipe = std::make_shared<Pipeline>(pipeline_cfg, semantics::ClassMap::Preset("nyu40"));
    const SensorConfig sensor = pipeline_cfg.sensor;
    SlamRuntime rt(
        cfg, sensor, pipeline_cfg.map,
        [sensor](const RgbdFrame& f) { return orb::ExtractOrbFeatures(f, {}, sensor); },
        [pipe](const RgbdFrame& f) { return pipe->ProcessFrame(f, {}); }, /*threaded=*/false);
    for (size_t i = 0; i < std::min(frames, dataset->size()); ++i) {
      RgbdFrame frame = dataset->Read(i);
      frame.T_world_camera.reset();  // the SLAM must not see the ground truth
      if (damage) damage(frame);
      reports->push_back(rt.Step(frame));
    }
    rt.Finish();
    return rt.Trajectory();
  }

  /// Translation errors of `poses` against the ground truth, both expressed relative to the
  /// first frame (the SLAM's world is its first camera).
  static std::vector<double> Errors(const std::vector<SlamPose>& poses,
                                    const fs::path* dir = nullptr) {
    const auto dataset = io::OpenDataset("tum:" + (dir ? *dir : *dir_).string());
    const Eigen::Isometry3d T0 = *dataset->Read(0).T_world_camera;
    std::vector<double> errors;
    for (const SlamPose& p : poses) {
      const Eigen::Isometry3d gt = T0.inverse() * *dataset->Read(p.frame_index).T_world_camera;
      errors.push_back((gt.translation() - p.T_world_camera.translation()).norm());
    }
    return errors;
  }

  static constexpr size_t kFrames = 120;
  static fs::path* dir_;
};
fs::path* SlamRuntimeTest::dir_ = nullptr;

double Rmse(const std::vector<double>& errors) {
  double sum2 = 0;
  for (double e : errors) sum2 += e * e;
  return std::sqrt(sum2 / static_cast<double>(std::max<size_t>(1, errors.size())));
}

TEST_F(SlamRuntimeTest, TracksAShortSyntheticWalkWithinTwoCentimetres) {
  std::vector<SlamFrameReport> reports;
  const std::vector<SlamPose> poses = Run(/*constraints=*/true, &reports);
  ASSERT_EQ(poses.size(), reports.size()) << "every frame should be tracked";
  const std::vector<double> errors = Errors(poses);
  double sum2 = 0, worst = 0;
  for (double e : errors) {
    sum2 += e * e;
    worst = std::max(worst, e);
  }
  EXPECT_LT(std::sqrt(sum2 / errors.size()), 0.02);
  EXPECT_LT(worst, 0.04);
  int keyframes = 0;
  for (const auto& r : reports) keyframes += r.keyframe;
  EXPECT_GE(keyframes, 3);
}

// The synchronous mode gives the same result on every run, so a solver's wall-time limit (which
// stops it wherever the machine's load lets it get) does not bind there: a limit of a microsecond,
// which would stop every bundle adjustment before its first iteration, changes nothing.
TEST_F(SlamRuntimeTest, TheSynchronousModeIgnoresTheSolversWallTimeLimits) {
  std::vector<SlamFrameReport> reports, limited_reports;
  const std::vector<SlamPose> poses = Run(true, &reports, {}, nullptr, 60);
  const std::vector<SlamPose> limited =
      Run(true, &limited_reports, {}, nullptr, 60, [](SlamConfig& cfg) {
        cfg.local_mapping.ba.max_solver_time_s = 1e-6;
        cfg.loop_closing.pose_graph.max_solver_time_s = 1e-6;
        cfg.tracking.motion_only.max_solver_time_s = 1e-6;
      });
  ASSERT_EQ(poses.size(), limited.size());
  ASSERT_GE(poses.size(), 50u);
  for (size_t k = 0; k < poses.size(); ++k) {
    EXPECT_TRUE(poses[k].T_world_camera.isApprox(limited[k].T_world_camera, 1e-12))
        << "frame " << poses[k].frame_index;
  }
}

TEST_F(SlamRuntimeTest, ALostStretchIsReportedAndRecoveredFrom) {
  std::vector<SlamFrameReport> reports;
  const std::vector<SlamPose> poses = Run(true, &reports, [](RgbdFrame& f) {
    if (f.index < 50 || f.index >= 60) return;
    std::fill(f.color.data.begin(), f.color.data.end(), 0);
    std::fill(f.depth.raw.data.begin(), f.depth.raw.data.end(), 0);
  });
  ASSERT_EQ(reports.size(), 120u);
  for (size_t i = 50; i < 60; ++i)
    EXPECT_STREQ(slam::TrackingStateName(reports[i].state), "lost") << "frame " << i;
  int tracked_after = 0;
  for (size_t i = 60; i < 120; ++i) tracked_after += reports[i].T_world_camera.has_value();
  EXPECT_GE(tracked_after, 50) << "tracking should resume after the black frames";
  const std::vector<double> errors = Errors(poses);
  for (size_t k = 0; k < poses.size(); ++k) {
    if (poses[k].frame_index >= 60) {
      EXPECT_LT(errors[k], 0.05) << "frame " << poses[k].frame_index;
    }
  }
}

// The loop preset's first metres: rooms with few close features, where the walls and floor
// (plane observations, points on planes, structural priors) hold the drift that points alone
// accumulate. Fixed seed: the difference is deterministic in the synchronous mode.
TEST_F(SlamRuntimeTest, RemovingTheBuildingConstraintsWorsensTheTrajectory) {
  const fs::path dir = *dir_ / "loop";
  synth::SynthConfig cfg;
  cfg.seed = 2;
  cfg.trajectory.frames = 120;
  cfg.write_seg = false;
  synth::WriteSynthSequence(synth::MakePreset("loop", 2), cfg, dir.string());
  std::vector<SlamFrameReport> on_reports, off_reports;
  const double on = Rmse(Errors(Run(true, &on_reports, {}, &dir, 120), &dir));
  const double off = Rmse(Errors(Run(false, &off_reports, {}, &dir, 120), &dir));
  EXPECT_LT(on, 0.75 * off) << "with constraints " << on << " m, without " << off << " m";
}

}  // namespace
}  // namespace strux::pipeline
