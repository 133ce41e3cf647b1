// strux eval floor: the fitted reference floor, the per-frame floor test and a whole sequence
// (a small strux synth walk written in the test, with planes.jsonl / components.jsonl written
// here too).
#include "eval/floor_eval.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/errors.hpp"
#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/scene.hpp"
#include "synth/sequence.hpp"
#include "synth/trajectory.hpp"

namespace strux::eval {
namespace {

namespace fs = std::filesystem;

const Plane kFloorWorld{Eigen::Vector3d::UnitZ(), 0.0};  // strux synth: floor at z = 0, up

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("strux_floor_eval_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// A walk through the `room` preset rendered in memory as posed frames.
std::vector<RgbdFrame> RenderWalk(int frames, const synth::DepthBiasConfig& bias) {
  const synth::SceneModel scene = synth::BuildScene(synth::MakePreset("room", 3));
  synth::TrajectoryConfig tc;
  tc.frames = frames * 10;
  const synth::Trajectory traj = synth::GenerateTrajectory(scene, tc, 3);
  synth::RenderConfig rc;
  rc.SetHorizontalFov(320, 240, 2.0 * std::atan(320.0 / 525.0) * 180.0 / M_PI);
  rc.render_color = false;
  rc.depth_bias = bias;
  synth::Renderer renderer(scene, rc);
  std::vector<RgbdFrame> out;
  for (int i = 0; i < frames; ++i) {
    RgbdFrame f;
    f.index = static_cast<size_t>(i);
    f.T_world_camera = traj.T_world_camera[static_cast<size_t>(i) * 10];
    f.depth = renderer.Render(*f.T_world_camera, 100 + static_cast<uint64_t>(i)).depth;
    f.camera = rc.Camera();
    out.push_back(std::move(f));
  }
  return out;
}

// The walk sees the floor, the table top (0.75 m) and cupboard tops: the fit is the floor layer.
// It is 0.8 deg / 1 cm off on this small furnished room (wall and furniture points within the
// final 5 cm band, see FitReferenceFloorWorld), so the bounds are 1.2 deg and 1.5 cm.
TEST(ReferenceFloor, FitFindsTheFloorNotTheTable) {
  const std::vector<RgbdFrame> frames = RenderWalk(12, {});
  const Plane fit = FitReferenceFloorWorld(frames);
  EXPECT_LT(fit.AngleDeg(kFloorWorld), 1.2);
  EXPECT_LT(std::abs(fit.d), 0.015);
}

// Frames that see almost no floor (the last ones of the walk face a wall) do not tilt the fit
// more than the frames that see it: the same walk with those frames repeated five times.
TEST(ReferenceFloor, FramesWithLittleFloorDoNotTiltTheFit) {
  std::vector<RgbdFrame> frames = RenderWalk(12, {});
  const Plane base = FitReferenceFloorWorld(frames);
  for (int rep = 0; rep < 4; ++rep)
    for (size_t i = 8; i < 12; ++i) frames.push_back(frames[i]);
  const Plane more = FitReferenceFloorWorld(frames);
  EXPECT_LT(more.AngleDeg(kFloorWorld), 1.2);
  EXPECT_LT(std::abs(more.d), 0.02);
  EXPECT_LT(more.AngleDeg(base), 0.3);  // equal frame weights alone: 2.6 deg / 6 cm off
}

TEST(ReferenceFloor, FitWithoutPosesThrows) {
  std::vector<RgbdFrame> frames = RenderWalk(2, {});
  for (auto& f : frames) f.T_world_camera.reset();
  EXPECT_THROW(FitReferenceFloorWorld(frames), std::runtime_error);
}

TEST(ReferenceFloor, BestPlaneMatchUsesBothTolerances) {
  const Plane ref{{0, -1, 0}, 1.4};
  const Eigen::Vector3d tilted =
      Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * Eigen::Vector3d(0, -1, 0);
  const std::vector<Plane> planes{{{0, 0, -1}, 3.0},    // a wall
                                  {{0, -1, 0}, 1.44},   // floor 4 cm too far
                                  {tilted, 1.4},        // floor 3 deg off
                                  {{0, 1, 0}, -1.41}};  // the floor, other orientation
  const PlaneMatch m = BestPlaneMatch(planes, ref, 2.0, 0.03);
  EXPECT_EQ(m.index, 3);
  EXPECT_TRUE(m.within);
  EXPECT_NEAR(m.offset_m, 0.01, 1e-12);
  const PlaneMatch miss = BestPlaneMatch({planes[1], planes[2]}, ref, 2.0, 0.03);
  EXPECT_FALSE(miss.within);
  EXPECT_EQ(miss.index, 0);  // 4 cm = 1.33 x tolerance beats 3 deg = 1.5 x
  EXPECT_NEAR(miss.offset_m, 0.04, 1e-12);
  EXPECT_EQ(BestPlaneMatch({}, ref, 2.0, 0.03).index, -1);
}

TEST(FloorEval, FrameSeesTheFloorAndFindsItWithinTolerance) {
  const std::vector<RgbdFrame> frames = RenderWalk(1, {});
  const RgbdFrame& f = frames[0];
  const Plane floor_cam =
      kFloorWorld.Transformed(f.T_world_camera->inverse()).OrientedToward(Eigen::Vector3d::Zero());
  FloorEvalConfig cfg;
  const Plane shifted{floor_cam.normal, floor_cam.d + 0.05};
  const FloorFrameResult hit =
      EvaluateFloorFrame(f.depth, f.camera, {floor_cam}, {shifted, floor_cam}, std::nullopt, cfg);
  EXPECT_TRUE(hit.visible);
  EXPECT_GT(hit.floor_fraction, 0.05);
  EXPECT_TRUE(hit.planes.within);
  EXPECT_EQ(hit.planes.index, 1);
  EXPECT_FALSE(hit.has_components);
  const FloorFrameResult miss = EvaluateFloorFrame(f.depth, f.camera, {floor_cam}, {shifted},
                                                   std::vector<Plane>{floor_cam}, cfg);
  EXPECT_FALSE(miss.planes.within);
  EXPECT_NEAR(miss.planes.offset_m, 0.05, 1e-9);
  EXPECT_TRUE(miss.has_components);
  EXPECT_TRUE(miss.components.within);
  // A plane 1 m under the floor is not seen by any pixel: the frame does not count.
  const Plane below{floor_cam.normal, floor_cam.d + 1.0};
  EXPECT_FALSE(EvaluateFloorFrame(f.depth, f.camera, {below}, {}, std::nullopt, cfg).visible);
  // The visibility threshold is a fraction of the image.
  cfg.min_visible_fraction = std::min(1.0, hit.floor_fraction + 0.01);
  EXPECT_FALSE(EvaluateFloorFrame(f.depth, f.camera, {floor_cam}, {}, std::nullopt, cfg).visible);
}

// A reference that a pose error moved 2.5 deg and 4 cm off the floor the frame sees is refitted
// to the frame's own floor pixels; one that no floor pixel supports is not.
TEST(FloorEval, FrameRefitRemovesThePoseErrorOfTheReference) {
  const std::vector<RgbdFrame> frames = RenderWalk(1, {});
  const RgbdFrame& f = frames[0];
  const Plane floor_cam =
      kFloorWorld.Transformed(f.T_world_camera->inverse()).OrientedToward(Eigen::Vector3d::Zero());
  const Eigen::Vector3d n_off =
      Eigen::AngleAxisd(2.5 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * floor_cam.normal;
  const Plane off{n_off, floor_cam.d + 0.04};
  const auto own = RefitFloorToFrame(f.depth, f.camera, off, 0.10, 100);
  ASSERT_TRUE(own.has_value());
  EXPECT_LT(own->AngleDeg(floor_cam), 0.2);
  EXPECT_LT(std::abs(own->d - floor_cam.d), 0.005);
  const Plane far_below{floor_cam.normal, floor_cam.d + 1.0};
  EXPECT_FALSE(RefitFloorToFrame(f.depth, f.camera, far_below, 0.10, 100).has_value());

  // Scored against the refit, the true floor is found; against the moved reference it is not.
  FloorEvalConfig cfg;
  cfg.visible_band_m = 0.10;  // the moved reference must still see the frame's floor
  EXPECT_FALSE(
      EvaluateFloorFrame(f.depth, f.camera, {off}, {floor_cam}, std::nullopt, cfg).planes.within);
  cfg.frame_refit_band_m = 0.10;
  const FloorFrameResult r =
      EvaluateFloorFrame(f.depth, f.camera, {off}, {floor_cam}, std::nullopt, cfg);
  EXPECT_TRUE(r.frame_refit);
  EXPECT_TRUE(r.planes.within);
}

TEST(FloorEval, SummaryCountsOnlyFramesThatSeeTheFloor) {
  std::vector<FloorFrameResult> frames(4);
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i].frame = 10 + i;
    frames[i].visible = i != 3;
    frames[i].planes = {0, 0.5 + i, 0.01 * (i + 1), i != 1};
    frames[i].has_components = true;
    frames[i].components = {0, 1.0, -0.02, i == 0};
  }
  const FloorSummary s = SummarizeFloor(frames);
  EXPECT_EQ(s.frames, 4u);
  EXPECT_EQ(s.visible, 3u);
  EXPECT_EQ(s.in_planes, 2u);  // frames 10 and 12 (13 is found but does not see the floor)
  EXPECT_EQ(s.in_components, 1u);
  EXPECT_EQ(s.first_frame, 10u);
  EXPECT_EQ(s.last_frame, 13u);
  EXPECT_NEAR(s.median_angle_deg, 0.5 * (0.5 + 2.5), 1e-12);
  EXPECT_NEAR(s.median_offset_m, 0.02, 1e-12);
  EXPECT_NEAR(s.median_comp_abs_offset_m, 0.02, 1e-12);
}

/// Writes a planes.jsonl line with the given camera-frame planes.
std::string PlanesLine(size_t frame, const std::string& key, const std::vector<Plane>& planes,
                       const std::string& label = "") {
  std::string s = "{\"frame\": " + std::to_string(frame) + ", \"" + key + "\": [";
  for (size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector3d& n = planes[i].normal;
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "%s{\"id\": %zu, %s\"normal\": [%.9f, %.9f, %.9f], \"d\": %.9f}", i ? ", " : "",
                  i, label.empty() ? "" : ("\"label\": \"" + label + "\", ").c_str(), n.x(), n.y(),
                  n.z(), planes[i].d);
    s += buf;
  }
  return s + "]}\n";
}

TEST(FloorEval, SynthSequenceAgainstGroundTruthAndFit) {
  const fs::path dir = TempDir("seq"), pred = TempDir("pred");
  synth::SynthConfig cfg;
  cfg.seed = 3;
  cfg.trajectory.frames = 12;
  cfg.trajectory.rate_hz = 3.0;  // 4 s of walking (the floor fit needs views of the floor)
  cfg.write_seg = false;
  cfg.render.SetHorizontalFov(320, 240, 2.0 * std::atan(320.0 / 525.0) * 180.0 / M_PI);
  const synth::SynthSummary s =
      synth::WriteSynthSequence(synth::MakePreset("room", 3), cfg, dir.string());
  ASSERT_EQ(s.frames, 12u);
  // Frames 0..7 predicted (every frame); even frames hold the true floor, odd a 5 cm shift;
  // components.jsonl labels the floor "floor" in frames 0..3 only.
  std::ofstream planes(pred / "planes.jsonl"), comps(pred / "components.jsonl");
  for (size_t i = 0; i < 8; ++i) {
    Plane f = kFloorWorld.Transformed(s.trajectory.T_world_camera[i].inverse())
                  .OrientedToward(Eigen::Vector3d::Zero());
    if (i % 2) f.d += 0.05;
    planes << PlanesLine(i, "planes", {Plane{{0, 0, -1}, 2.0}, f});
    comps << PlanesLine(i, "components", {f}, i < 4 ? "floor" : "wall");
  }
  planes.close();
  comps.close();
  FloorEvalConfig ecfg;
  ecfg.block_frames = 4;
  const FloorSequenceResult gt = EvaluateFloorSequence("tum:" + dir.string(), pred.string(), ecfg);
  ASSERT_EQ(gt.frames.size(), 8u);
  EXPECT_TRUE(gt.fits.empty());
  EXPECT_NE(gt.reference.find("ground truth"), std::string::npos);
  for (const auto& f : gt.frames) {
    if (!f.visible) continue;
    EXPECT_EQ(f.planes.within, f.frame % 2 == 0) << "frame " << f.frame;
    EXPECT_EQ(f.components.within, f.frame % 2 == 0 && f.frame < 4) << "frame " << f.frame;
  }
  const FloorSummary all = SummarizeFloor(gt.frames);
  EXPECT_GE(all.visible, 6u);
  EXPECT_EQ(all.with_components, all.visible);
  const std::string table = FormatFloorTable({gt}, ecfg);
  EXPECT_NE(table.find("| 0-3 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 4-7 |"), std::string::npos) << table;
  EXPECT_NE(FormatFloorJson({gt}, ecfg).find("\"in_planes\""), std::string::npos);
  // The fitted reference on the same walk lies on the true floor.
  ecfg.reference = FloorReference::kFit;
  const FloorSequenceResult fit = EvaluateFloorSequence("tum:" + dir.string(), pred.string(), ecfg);
  ASSERT_EQ(fit.fits.size(), 1u);
  EXPECT_EQ(fit.fits[0].frames, 12u);
  EXPECT_LT(fit.fits[0].floor_world.AngleDeg(kFloorWorld), 1.2);
  EXPECT_LT(std::abs(fit.fits[0].floor_world.d), 0.015);
  // The true floor planes (even frames) are found against the fitted reference too.
  for (const auto& f : fit.frames) {
    if (f.visible && f.frame % 2 == 0) {
      EXPECT_TRUE(f.planes.within) << "frame " << f.frame;
    }
  }
  EXPECT_GE(SummarizeFloor(fit.frames).in_planes, all.in_planes);
  // One fit per block of 6 frame indices: frames 0-5 and 6-11.
  ecfg.fit_block_frames = 6;
  const FloorSequenceResult blocks =
      EvaluateFloorSequence("tum:" + dir.string(), pred.string(), ecfg);
  ASSERT_EQ(blocks.fits.size(), 2u);
  EXPECT_EQ(blocks.fits[1].first_frame, 6u);
  EXPECT_EQ(blocks.fits[1].last_frame, 11u);
  EXPECT_EQ(blocks.fits[0].frames, 6u);
  EXPECT_EQ(blocks.frames.size(), 8u);
  fs::remove_all(dir);
  fs::remove_all(pred);
}

TEST(FloorEval, MalformedPredictionNamesTheFileAndLine) {
  const fs::path dir = TempDir("bad"), pred = TempDir("badpred");
  synth::SynthConfig cfg;
  cfg.trajectory.frames = 3;
  cfg.write_seg = false;
  synth::WriteSynthSequence(synth::MakePreset("room", 1), cfg, dir.string());
  FloorEvalConfig ecfg;
  EXPECT_THROW(EvaluateFloorSequence("tum:" + dir.string(), pred.string(), ecfg), io::InputError);
  std::ofstream(pred / "planes.jsonl") << PlanesLine(0, "planes", {}) << "{\"frame\": 1, oops\n";
  try {
    EvaluateFloorSequence("tum:" + dir.string(), pred.string(), ecfg);
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("planes.jsonl:2"), std::string::npos) << e.what();
  }
  std::ofstream(pred / "planes.jsonl") << PlanesLine(7, "planes", {});
  EXPECT_THROW(EvaluateFloorSequence("tum:" + dir.string(), pred.string(), ecfg), io::InputError);
  ecfg.offset_tol_m = 0.0;
  EXPECT_THROW(ecfg.Validate(), std::invalid_argument);
  fs::remove_all(dir);
  fs::remove_all(pred);
}

}  // namespace
}  // namespace strux::eval
