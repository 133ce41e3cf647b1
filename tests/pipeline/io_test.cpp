/// Pipeline tests that need strux::io: the components writer, masks, the pipeline YAML and the
/// real 7-Scenes redkitchen sample (skipped when ../shared/data is absent).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/components_writer.hpp"
#include "io/config_yaml.hpp"
#include "io/dataset.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "tests/semantics/labelled_scene.hpp"

namespace strux::pipeline {
namespace {

namespace fs = std::filesystem;

TEST(PipelineConfigYaml, RoundTripsEveryField) {
  PipelineConfig c;
  c.semantic.sample_angle_deg = 0.5;
  c.fusion.min_overlap = 0.45;
  c.validation.step_height_m = 0.3;
  c.validation.merge.walls = false;
  c.keyframes.mode = KeyframeMode::kMotion;
  c.keyframes.every_n = 4;
  const std::string text = io::ConfigToYaml(c);
  const auto back = io::ConfigFromYaml<PipelineConfig>(YAML::Load(text), "test");
  EXPECT_EQ(io::ConfigToYaml(back), text);
  EXPECT_EQ(back.semantic.sample_angle_deg, 0.5);
  EXPECT_EQ(back.keyframes.mode, KeyframeMode::kMotion);
  EXPECT_FALSE(back.validation.merge.walls);
  EXPECT_THROW(io::ConfigFromYaml<PipelineConfig>(YAML::Load("fusion: {min_overlap: 2}"), "t"),
               io::InputError);
}

// The pipeline YAML has one `sensor:` section (nested depth_noise included) that round-trips;
// the per-stage keys it replaced are unknown keys, named with their path.
TEST(PipelineConfigYaml, SensorSectionRoundTripsAndOldStageKeysAreRejected) {
  PipelineConfig c;
  c.sensor.max_depth_m = 8.0;
  c.sensor.depth_noise.quadratic_per_m = 0.0031;
  const std::string text = io::ConfigToYaml(c);
  EXPECT_EQ(text.rfind("sensor:\n  depth_noise:\n", 0), 0u) << text;  // the first section
  const auto back = io::ConfigFromYaml<PipelineConfig>(YAML::Load(text), "test");
  EXPECT_EQ(back.sensor.max_depth_m, 8.0);
  EXPECT_EQ(back.sensor.depth_noise.quadratic_per_m, 0.0031);
  EXPECT_EQ(io::ConfigToYaml(back), text);
  const auto only_z0 =
      io::ConfigFromYaml<PipelineConfig>(YAML::Load("sensor: {depth_noise: {z0_m: 0.6}}"), "test");
  EXPECT_EQ(only_z0.sensor.depth_noise.z0_m, 0.6);
  EXPECT_EQ(only_z0.sensor.max_depth_m, SensorConfig{}.max_depth_m);
  for (const std::string key :
       {"detector.organized.noise_a_m", "detector.ransac.noise_z0_m",
        "detector.preprocess.max_depth_m", "semantic.max_depth_m", "semantic.noise_sigma0_m",
        "completion.max_depth_m", "completion.noise_quadratic_per_m"}) {
    // "a.b.c" as nested flow maps: {a: {b: {c: 1}}}.
    std::string yaml = "1", rest = key;
    std::vector<std::string> parts;
    for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) {
      parts.push_back(rest.substr(0, dot));
    }
    parts.push_back(rest);
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) yaml = "{" + *it + ": " + yaml + "}";
    try {
      io::ConfigFromYaml<PipelineConfig>(YAML::Load(yaml), "cfg.yaml");
      ADD_FAILURE() << key << " accepted";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cfg.yaml: key '" + key + "': unknown key"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(ComponentsWriter, RecordAndMaskDescribeTheComponents) {
  const auto cam = PinholeCamera{}.Scaled(320, 240);
  const auto lf = testing::RenderLabelled(testing::KitchenScene(), cam, testing::KitchenPose());
  Pipeline p(PipelineConfig{}, semantics::ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
  const FrameResult r = p.ProcessFrame(lf.frame, lf.labels);
  ASSERT_FALSE(r.components.empty());
  const auto j = io::ComponentsRecordJson(r);
  EXPECT_EQ(j["frame"], 0);
  ASSERT_EQ(j["components"].size(), r.components.size());
  EXPECT_EQ(j["rejected"].size(), r.rejected.size());
  for (size_t i = 0; i < r.components.size(); ++i) {
    const auto& jc = j["components"][i];
    EXPECT_EQ(jc["label"], ToString(r.components[i].label));
    EXPECT_TRUE(jc.contains("normal_world"));  // posed frame
    EXPECT_DOUBLE_EQ(jc["d"].get<double>(), r.components[i].plane_cam.d);
  }
  for (const auto& jr : j["rejected"])
    EXPECT_NO_THROW(FromString<components::RejectReason>(jr["reason"]));
  // Mask: every component's inliers carry its id + 1, with stride blocks filled.
  const auto mask = io::ComponentMask(r);
  ASSERT_EQ(mask.width, cam.width);
  const auto& c0 = r.components[0];
  const int32_t px = r.planes[static_cast<size_t>(c0.plane_indices[0])].inlier_pixels[0];
  EXPECT_EQ(mask.data[static_cast<size_t>(px)], 1);
  size_t labelled = 0;
  for (const auto v : mask.data) labelled += v > 0;
  size_t inliers = 0;
  for (const auto& c : r.components) inliers += static_cast<size_t>(c.inliers);
  EXPECT_GT(labelled, inliers);  // blocks, not single samples
  const std::string dir =
      (fs::temp_directory_path() / ("strux_mask_" + std::to_string(::getpid()))).string();
  const std::string path = io::ComponentMaskPath(dir, 7);
  EXPECT_EQ(fs::path(path).filename(), "000007.png");
  io::WriteComponentMask(path, mask);
  EXPECT_EQ(io::ReadComponentMask(path).data, mask.data);
  fs::remove_all(dir);
}

/// Real data (7-Scenes redkitchen, 50 frames), geometry only (--segmenter none): the floor is a
/// floor in every frame, and nothing at table (0.75 m) or counter (0.9 m) height is a floor.
TEST(RedKitchen, GeometryOnlyNeverCallsTableOrCounterFloor) {
  const std::string dir = std::string(STRUX_SHARED_DATA_DIR) + "/redkitchen-150-199";
  if (!fs::exists(dir)) GTEST_SKIP() << "no shared data at " << dir;
  io::DatasetOptions opt;
  opt.load_color = false;
  const auto ds = io::OpenDataset("7scenes:" + dir, opt);
  ASSERT_TRUE(ds->GravityWorld().has_value());
  Pipeline p(PipelineConfig{}, semantics::ClassMap::Preset("nyu40"), ds->GravityWorld());
  const Eigen::Vector3d up_world = -ds->GravityWorld()->normalized();
  std::vector<double> floor_heights;
  size_t frames_with_floor = 0, above_floor_rejections = 0;
  for (size_t i = 0; i < ds->size(); ++i) {
    const RgbdFrame f = ds->Read(i);
    const FrameResult r = p.ProcessFrame(f, semantics::LabelMap{});
    bool has_floor = false;
    for (const auto& c : r.components) {
      if (c.label != semantics::SemanticClass::kFloor) continue;
      has_floor = true;
      ASSERT_TRUE(c.plane_world.has_value());
      // Height of the floor under the camera (world up coordinate).
      const Eigen::Vector3d foot = *f.T_world_camera * (-c.plane_cam.d * c.plane_cam.normal);
      floor_heights.push_back(up_world.dot(foot));
    }
    frames_with_floor += has_floor;
    // The table top and the counter: above the floor, or too close below the camera for the
    // camera height prior (the check that comes first).
    for (const auto& rj : r.rejected)
      above_floor_rejections += rj.reason == components::RejectReason::kAboveFloor ||
                                rj.reason == components::RejectReason::kFloorNotBelowCamera;
  }
  EXPECT_EQ(frames_with_floor, ds->size());  // the floor is seen in every frame of this clip
  const double lowest = *std::min_element(floor_heights.begin(), floor_heights.end());
  for (const double h : floor_heights)
    EXPECT_LT(h - lowest, 0.30) << "a floor " << h - lowest << " m up";
  EXPECT_GE(above_floor_rejections, ds->size());  // table top / counter rejected as above floor
}

}  // namespace
}  // namespace strux::pipeline
