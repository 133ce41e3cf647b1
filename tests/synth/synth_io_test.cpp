#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/dataset.hpp"
#include "io/errors.hpp"
#include "synth/ground_truth_io.hpp"
#include "synth/presets.hpp"
#include "synth/scene_io.hpp"
#include "synth/sequence.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) { return testing::TempDir("synth_io_test", name); }

using testing::Slurp;

TEST(SynthSceneIo, PresetDescriptionsRoundTrip) {
  for (const auto& name : PresetNames()) {
    SCOPED_TRACE(name);
    const SceneDescription d = MakePreset(name, 2);
    const std::string yaml = DumpSceneDescription(d);
    const SceneDescription back = ParseSceneDescription(yaml, name + ".yaml");
    EXPECT_EQ(DumpSceneDescription(back), yaml);
    const SceneModel a = BuildScene(d), b = BuildScene(back);
    ASSERT_EQ(a.surfaces.size(), b.surfaces.size());
    for (size_t i = 0; i < a.surfaces.size(); ++i) {
      ASSERT_EQ(a.surfaces[i].gt.polygon_world.size(), b.surfaces[i].gt.polygon_world.size());
      for (size_t k = 0; k < a.surfaces[i].gt.polygon_world.size(); ++k) {
        EXPECT_LT((a.surfaces[i].gt.polygon_world[k] - b.surfaces[i].gt.polygon_world[k]).norm(),
                  1e-9);
      }
    }
  }
}

void ExpectInputError(const std::string& text, const std::string& phrase) {
  try {
    ParseSceneDescription(text, "my_scene.yaml");
    FAIL() << "expected an error containing '" << phrase << "'";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), "my_scene.yaml");
    EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
  }
}

TEST(SynthSceneIo, BadFilesNameTheProblem) {
  const std::string room = "rooms:\n  - {name: r, floor: [[0, 0], [4, 0], [4, 3], [0, 3]]}\n";
  EXPECT_NO_THROW(ParseSceneDescription(room, "ok.yaml"));
  ExpectInputError("rooms: [ {name: r, floor: [[0, 0], [4, 0]", "malformed YAML/JSON");
  ExpectInputError(room + "wals: []\n", "unknown key 'wals'");
  ExpectInputError(room + "ceiling_height_m: high\n", "ceiling_height_m must be a number");
  ExpectInputError(room + "walls:\n  - {from: [1, 1], to: [1, 1]}\n", "has zero length");
  ExpectInputError(room + "walls:\n  - {from: [1, 1]}\n", "line 4: walls[0] needs from and to");
  ExpectInputError(room + "boxes:\n  - {class: sofa, center: [1, 1, 0.5], size: [1, 1, 1]}\n",
                   "unknown value 'sofa'");
  ExpectInputError(room + "rooms_extra: 1\n", "unknown key");
  ExpectInputError("", "empty scene description");
  ExpectInputError(room + "waypoints: [[9, 9]]\n", "outside the building");
  // JSON is accepted too.
  EXPECT_NO_THROW(ParseSceneDescription(
      R"({"rooms": [{"name": "r", "floor": [[0, 0], [4, 0], [4, 3], [0, 3]]}]})", "s.json"));
  try {
    LoadSceneDescription("/no/such/scene.yaml");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/scene.yaml"), std::string::npos);
  }
}

TEST(SynthSceneJson, RoundTripAndErrors) {
  const SceneModel m = BuildScene(MakePreset("apartment", 1));
  const std::string text = GroundTruthSceneToJson(m.ground_truth);
  const GroundTruthScene back = GroundTruthSceneFromJson(text, "scene.json");
  EXPECT_EQ(GroundTruthSceneToJson(back), text);
  ASSERT_EQ(back.surfaces.size(), m.ground_truth.surfaces.size());
  EXPECT_EQ(back.components.size(), m.ground_truth.components.size());
  EXPECT_EQ(back.rooms[2].type, "corridor");
  EXPECT_THROW(GroundTruthSceneFromJson("{", "x.json"), io::InputError);
  EXPECT_THROW(GroundTruthSceneFromJson(R"({"format": "other"})", "x.json"), io::InputError);
  EXPECT_THROW(LoadGroundTruthScene("/no/such/scene.json"), io::InputError);
  EXPECT_EQ(GroundTruthImagePath("/d", "instance", "rgb/1000.000000.png"),
            "/d/instance/1000.000000.png");
}

/// Arc facets are marked "curved" in scene.json (and read back); straight walls are not.
TEST(SynthSceneJson, CurvedFacetsAreMarked) {
  const SceneModel m = BuildScene(MakePreset("curved", 1));
  const GroundTruthScene back =
      GroundTruthSceneFromJson(GroundTruthSceneToJson(m.ground_truth), "scene.json");
  int curved = 0, straight_walls = 0;
  for (const auto& c : back.components) {
    curved += c.curved;
    straight_walls += c.type == "wall" && !c.curved;
    if (c.curved) {
      EXPECT_EQ(c.type, "wall");
    }
  }
  EXPECT_EQ(curved, 24);  // the preset's arc has 24 segments, each one facet
  EXPECT_GE(straight_walls, 4);
  for (const auto& c : BuildScene(MakePreset("apartment", 1)).ground_truth.components)
    EXPECT_FALSE(c.curved);
}

SynthConfig SmallSequence(uint64_t seed) {
  SynthConfig c;
  c.seed = seed;
  c.trajectory.frames = 3;
  return c;
}

TEST(SynthSequence, ReadsBackWithTumConventions) {
  const fs::path dir = TempDir("tum");
  SynthConfig cfg = SmallSequence(1);
  cfg.render.noise.enabled = false;  // exact depth: the files must match the planes exactly
  const SceneDescription desc = MakePreset("room", 1);
  const SynthSummary s = WriteSynthSequence(desc, cfg, dir.string());
  ASSERT_EQ(s.frames, 3u);
  for (const char* f : {"rgb.txt", "depth.txt", "associations.txt", "groundtruth.txt",
                        "odometry.txt", "gravity.txt", "scene.json", "scene.yaml"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  EXPECT_EQ(Slurp(dir / "gravity.txt"), "0 0 -1\n");
  const auto ds = io::OpenDataset("tum:" + dir.string());
  ASSERT_EQ(ds->size(), 3u);
  ASSERT_TRUE(ds->GravityWorld().has_value());
  EXPECT_TRUE(ds->GravityWorld()->isApprox(Eigen::Vector3d(0, 0, -1)));
  const GroundTruthScene gt = LoadGroundTruthScene((dir / "scene.json").string());
  const PinholeCamera cam = ds->Camera();
  for (size_t i = 0; i < ds->size(); ++i) {
    const RgbdFrame f = ds->Read(i);
    EXPECT_DOUBLE_EQ(f.depth.depth_scale, 5000.0);
    ASSERT_TRUE(f.T_world_camera.has_value());
    EXPECT_TRUE(f.T_world_camera->isApprox(s.trajectory.T_world_camera[i], 1e-5));
    EXPECT_NEAR(f.timestamp, s.trajectory.timestamps_s[i], 1e-6);
    const auto inst =
        ReadInstanceImage(GroundTruthImagePath(dir.string(), "instance", f.color_name));
    const auto label = ReadLabelImage(GroundTruthImagePath(dir.string(), "label", f.color_name));
    EXPECT_NO_THROW(ReadLabelImage(GroundTruthImagePath(dir.string(), "label_pred", f.color_name)));
    EXPECT_NO_THROW(ReadLabelImage(GroundTruthImagePath(dir.string(), "confidence", f.color_name)));
    ASSERT_EQ(inst.width, f.depth.width());
    const Eigen::Isometry3d T_cw = f.T_world_camera->inverse();
    size_t valid = 0;
    for (int v = 0; v < f.depth.height(); v += 3) {
      for (int u = 0; u < f.depth.width(); u += 3) {
        const size_t k = static_cast<size_t>(v) * f.depth.width() + u;
        const float z = f.depth.MetresAt(k);
        ASSERT_EQ(z == 0.0f, label.data[k] == 0);
        if (z == 0.0f) continue;
        const GtSurface* surf = gt.Surface(inst.data[k]);
        ASSERT_NE(surf, nullptr);
        const Plane p = surf->plane_world.Transformed(T_cw);
        const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
        // Pose precision in groundtruth.txt (1 um, 1e-9 quaternion) bounds the agreement.
        EXPECT_NEAR(z, -p.d / p.normal.dot(ray), 0.5 / 5000.0 + 2e-4);
        ++valid;
      }
    }
    EXPECT_GT(valid, 10000u);
  }
  fs::remove_all(dir);
}

TEST(SynthSequence, SameBytesForASeedDifferentAcrossSeeds) {
  const fs::path a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  const SceneDescription desc = MakePreset("apartment", 1);
  WriteSynthSequence(desc, SmallSequence(4), a.string());
  WriteSynthSequence(desc, SmallSequence(4), b.string());
  WriteSynthSequence(desc, SmallSequence(5), c.string());
  for (const char* f : {"groundtruth.txt", "scene.json", "associations.txt"}) {
    EXPECT_EQ(Slurp(a / f), Slurp(b / f)) << f;
  }
  for (const char* sub : {"rgb", "depth", "label", "instance", "label_pred", "confidence"}) {
    const fs::path name = fs::path(sub) / "1000.033333.png";
    EXPECT_EQ(Slurp(a / name), Slurp(b / name)) << name;
  }
  EXPECT_NE(Slurp(a / "groundtruth.txt"), Slurp(c / "groundtruth.txt"));
  EXPECT_NE(Slurp(a / "depth/1000.033333.png"), Slurp(c / "depth/1000.033333.png"));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

}  // namespace
}  // namespace strux::synth
