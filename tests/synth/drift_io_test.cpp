/// The drifted view DIR/drifted/ that `strux synth` writes with pose drift, the configuration
/// round trip of the new options, and scene.json with the new furniture classes.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "io/config_yaml.hpp"
#include "io/dataset.hpp"
#include "synth/ground_truth_io.hpp"
#include "synth/presets.hpp"
#include "synth/sequence.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) { return testing::TempDir("drift_io_test", name); }

using testing::Slurp;

/// Relative paths of all regular files under `dir`.
std::set<std::string> Files(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), dir).string());
  }
  return out;
}

SynthConfig Small(int frames) {
  SynthConfig c;
  c.render = testing::SmallConfig();
  c.trajectory.frames = frames;
  return c;
}

/// With pose drift every file of the plain sequence is written byte for byte as without it (so
/// the ground truth that eval frames / eval floor read stays exact) and DIR/drifted/ is added: a
/// TUM view of the same frames whose poses are the drifted ones. A later run without drift
/// removes the view.
TEST(SynthDriftedView, KeepsTheExactGroundTruthAndAddsDriftedPoses) {
  const fs::path plain = TempDir("plain"), drifted = TempDir("drifted");
  const SceneDescription desc = MakePreset("room", 1);
  WriteSynthSequence(desc, Small(30), plain.string());
  SynthConfig cfg = Small(30);
  cfg.pose_drift.trans_cm_per_m = 3.0;
  cfg.pose_drift.yaw_deg_per_m = 1.0;
  cfg.pose_drift.tilt_deg_per_m = 0.5;
  const SynthSummary s = WriteSynthSequence(desc, cfg, drifted.string());
  const std::set<std::string> plain_files = Files(plain), drifted_files = Files(drifted);
  for (const auto& f : plain_files) {
    ASSERT_TRUE(drifted_files.count(f)) << f;
    EXPECT_EQ(Slurp(plain / f), Slurp(drifted / f)) << f;
  }
  const std::set<std::string> view{"drifted/rgb.txt",          "drifted/depth.txt",
                                   "drifted/associations.txt", "drifted/groundtruth.txt",
                                   "drifted/gravity.txt",      "drifted/intrinsics.txt"};
  EXPECT_EQ(drifted_files.size(), plain_files.size() + view.size());
  for (const auto& f : view) EXPECT_TRUE(drifted_files.count(f)) << f;
  EXPECT_FALSE(fs::exists(drifted / "drifted" / "scene.json"));  // eval reads DIR's only
  // The view reads back as a dataset: same frames and depth as DIR, the drifted poses.
  const auto exact = io::OpenDataset("tum:" + drifted.string());
  const auto view_ds = io::OpenDataset("tum:" + (drifted / "drifted").string());
  ASSERT_EQ(view_ds->size(), exact->size());
  ASSERT_EQ(s.drifted.T_world_camera.size(), exact->size());
  EXPECT_EQ(view_ds->Camera().fx, exact->Camera().fx);
  for (size_t i = 0; i < view_ds->size(); i += 7) {
    const RgbdFrame a = exact->Read(i), b = view_ds->Read(i);
    EXPECT_EQ(a.color_name, b.color_name);
    EXPECT_EQ(a.depth.raw.data, b.depth.raw.data);
    ASSERT_TRUE(a.T_world_camera && b.T_world_camera);
    EXPECT_TRUE(a.T_world_camera->isApprox(s.trajectory.T_world_camera[i], 1e-5));
    EXPECT_TRUE(b.T_world_camera->isApprox(s.drifted.T_world_camera[i], 1e-5));
  }
  const RgbdFrame last = view_ds->Read(view_ds->size() - 1);
  const double err =
      (last.T_world_camera->translation() - s.trajectory.T_world_camera.back().translation())
          .norm();
  EXPECT_GT(err, 1e-3);
  EXPECT_LE(err, 0.03 * s.drifted.walked_m.back() + 1e-5);
  // Written again without drift: the stale view is gone.
  WriteSynthSequence(desc, Small(30), drifted.string());
  EXPECT_FALSE(fs::exists(drifted / "drifted"));
  EXPECT_EQ(Files(drifted), plain_files);
  fs::remove_all(plain);
  fs::remove_all(drifted);
}

/// The new trajectory and drift options read back from YAML (config_yaml), with their names.
TEST(SynthConfigYaml, TiltAndDriftOptionsRoundTrip) {
  SynthConfig c;
  c.trajectory.max_roll_deg = 45.0;
  c.trajectory.max_pitch_deg = 60.0;
  c.pose_drift.trans_cm_per_m = 1.5;
  c.pose_drift.yaw_deg_per_m = 0.25;
  c.pose_drift.tilt_deg_per_m = 0.125;
  c.pose_drift.wander_per_sqrt_m = 0.5;
  const std::string text = io::ConfigToYaml(c);
  for (const char* key : {"max_roll_deg", "max_pitch_deg", "pose_drift", "trans_cm_per_m",
                          "yaw_deg_per_m", "tilt_deg_per_m", "wander_per_sqrt_m"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  const SynthConfig back = io::ConfigFromYaml<SynthConfig>(YAML::Load(text), "test");
  EXPECT_EQ(back.trajectory.max_roll_deg, 45.0);
  EXPECT_EQ(back.trajectory.max_pitch_deg, 60.0);
  EXPECT_EQ(back.pose_drift.trans_cm_per_m, 1.5);
  EXPECT_EQ(back.pose_drift.yaw_deg_per_m, 0.25);
  EXPECT_EQ(back.pose_drift.tilt_deg_per_m, 0.125);
  EXPECT_EQ(back.pose_drift.wander_per_sqrt_m, 0.5);
  EXPECT_EQ(io::ConfigToYaml(back), text);
  EXPECT_THROW(io::ConfigFromYaml<SynthConfig>(YAML::Load("trajectory: {max_roll_deg: 100}"), "t"),
               std::exception);
  EXPECT_THROW(io::ConfigFromYaml<SynthConfig>(YAML::Load("pose_drift: {yaw_deg_per_m: -1}"), "t"),
               std::exception);
}

/// scene.json keeps the classes of the new furniture (counter, shelves) through a round trip.
TEST(SynthSceneJson, NewFurnitureClassesRoundTrip) {
  for (const char* name : {"kitchen", "furnished"}) {
    SCOPED_TRACE(name);
    const GroundTruthScene gt = BuildScene(MakePreset(name, 1)).ground_truth;
    const GroundTruthScene back = GroundTruthSceneFromJson(GroundTruthSceneToJson(gt), name);
    ASSERT_EQ(back.surfaces.size(), gt.surfaces.size());
    std::set<SemanticClass> classes;
    for (size_t i = 0; i < gt.surfaces.size(); ++i) {
      EXPECT_EQ(back.surfaces[i].cls, gt.surfaces[i].cls);
      EXPECT_EQ(back.surfaces[i].component_id, gt.surfaces[i].component_id);
      classes.insert(back.surfaces[i].cls);
    }
    EXPECT_TRUE(classes.count(std::string(name) == "kitchen" ? SemanticClass::kCounter
                                                             : SemanticClass::kShelves));
  }
  EXPECT_EQ(ToString(SemanticClass::kCounter), "counter");
  EXPECT_EQ(FromString<SemanticClass>("shelves"), SemanticClass::kShelves);
  EXPECT_EQ(static_cast<int>(SemanticClass::kCounter), 12);  // NYU40 ids
  EXPECT_EQ(static_cast<int>(SemanticClass::kShelves), 15);
}

}  // namespace
}  // namespace strux::synth
