// apps/config_loading.hpp: --config as a pipeline YAML or a legacy detector-only file.
#include "apps/config_loading.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "io/config_yaml.hpp"
#include "io/errors.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::apps {
namespace {

using strux::testing::TempDir;
using strux::testing::WriteText;

/// The message of the io::InputError that LoadPipelineConfig(path) throws ("" if none).
std::string ErrorOf(const std::string& path) {
  try {
    LoadPipelineConfig(path);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PipelineSections, AreThePipelineConfigFields) {
  const std::vector<std::string> s = PipelineSections();
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.front(), "sensor");
  for (const char* k : {"detector", "semantic", "fusion", "validation", "keyframes"})
    EXPECT_NE(std::find(s.begin(), s.end(), k), s.end()) << k;
}

TEST(LoadPipelineConfig, EmptyPathGivesTheDefaults) {
  EXPECT_EQ(io::ConfigToYaml(LoadPipelineConfig("")), io::ConfigToYaml(pipeline::PipelineConfig{}));
}

TEST(LoadPipelineConfig, AnySectionMakesAPipelineFileElseDetectorFields) {
  TempDir tmp{"apps"};
  const std::string path = tmp.str() + "/cfg.yaml";
  // No detector: section: still a pipeline config.
  WriteText(path, "validation:\n  min_area_m2: 777\nkeyframes: {mode: every_n, every_n: 3}\n");
  pipeline::PipelineConfig cfg = LoadPipelineConfig(path);
  EXPECT_EQ(cfg.validation.min_area_m2, 777);
  EXPECT_EQ(cfg.keyframes.mode, pipeline::KeyframeMode::kEveryN);
  EXPECT_EQ(cfg.keyframes.every_n, 3);
  EXPECT_EQ(cfg.detector.method, pipeline::PipelineConfig{}.detector.method);
  // Detector fields at the top level: a legacy file.
  WriteText(path, "method: ransac\n");
  cfg = LoadPipelineConfig(path);
  EXPECT_EQ(cfg.detector.method, detection::Method::kRansac);
  EXPECT_EQ(io::ConfigToYaml(cfg.validation), io::ConfigToYaml(components::ValidationConfig{}));
  // What a run saves reads back to the same config.
  WriteText(path, io::ConfigToYaml(cfg));
  EXPECT_EQ(io::ConfigToYaml(LoadPipelineConfig(path)), io::ConfigToYaml(cfg));
}

TEST(LoadPipelineConfig, ErrorsNameTheFileAndTheKeyPath) {
  TempDir tmp{"apps"};
  const std::string path = tmp.str() + "/cfg.yaml";
  WriteText(path, "validation:\n  min_inlier: 5\n");
  EXPECT_NE(ErrorOf(path).find(path + ": key 'validation.min_inlier': unknown key"),
            std::string::npos)
      << ErrorOf(path);
  WriteText(path, "bogus: 1\n");  // neither a section nor a detector field
  EXPECT_NE(ErrorOf(path).find(path + ": key 'bogus': unknown key"), std::string::npos)
      << ErrorOf(path);
  const std::string missing = tmp.str() + "/missing.yaml";
  EXPECT_NE(ErrorOf(missing).find(missing), std::string::npos) << ErrorOf(missing);
}

}  // namespace
}  // namespace strux::apps
