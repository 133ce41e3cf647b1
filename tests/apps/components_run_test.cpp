// apps/components_run.hpp: the whole pipeline over an in-memory dataset, on the runtime.
#include "apps/components_run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/config_loading.hpp"
#include "io/config_yaml.hpp"
#include "tests/apps/fake_dataset.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;
using strux::testing::FakeRoomDataset;
using strux::testing::TempDir;

/// Collects the frame indices it receives.
struct IndexSink final : pipeline::ResultSink {
  std::vector<size_t> frames;
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult&) override {
    frames.push_back(frame.index);
  }
};

/// The records of a JSON-lines file without the keys that hold times.
std::vector<nlohmann::json> ReadWithoutTimes(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    for (const char* k : {"time_ms", "segment_ms", "stage_ms"}) j.erase(k);
    lines.push_back(std::move(j));
  }
  return lines;
}

std::vector<size_t> All(const io::Dataset& d) {
  std::vector<size_t> v(d.size());
  for (size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

TEST(RunComponentsDetect, WritesEveryOutputAndFeedsTheExtraSinksInOrder) {
  TempDir tmp{"apps"};
  const FakeRoomDataset dataset(6, {2});
  SegmenterOptions o;
  o.segmenter = "none";
  o.camera_height_m = 1.4;
  const std::string out = tmp.str() + "/out";
  IndexSink extra;
  const ComponentsRunSummary sum = RunComponentsDetect(dataset, All(dataset), {}, o, out,
                                                       /*quiet=*/true, {&extra});
  EXPECT_EQ(sum.frames, 5u);
  EXPECT_EQ(sum.skipped, 1u);
  EXPECT_EQ(extra.frames, (std::vector<size_t>{0, 1, 3, 4, 5}));
  EXPECT_GT(sum.walls + sum.floors, 0u);
  EXPECT_EQ(sum.planes_path, out + "/planes.jsonl");
  EXPECT_EQ(sum.components_path, out + "/components.jsonl");
  EXPECT_EQ(sum.config_path, out + "/pipeline_config.yaml");
  EXPECT_EQ(ReadWithoutTimes(sum.planes_path).size(), 5u);
  const auto comps = ReadWithoutTimes(sum.components_path);
  ASSERT_EQ(comps.size(), 5u);
  size_t written = 0;
  for (const auto& j : comps) written += j["components"].size();
  EXPECT_EQ(written, sum.walls + sum.floors);
  EXPECT_TRUE(fs::exists(out + "/masks/000003.png"));
  EXPECT_FALSE(fs::exists(out + "/masks/000002.png"));
  for (const char* f : {"planes.jsonl", "components.jsonl", "pipeline_config.yaml"})
    EXPECT_FALSE(fs::exists(out + "/" + f + ".partial")) << f;
  // The saved config has the --camera-height override and reads back as it was run.
  pipeline::PipelineConfig run_cfg;
  run_cfg.validation.camera_height_m = 1.4;
  EXPECT_EQ(io::ConfigToYaml(LoadPipelineConfig(sum.config_path)), io::ConfigToYaml(run_cfg));
}

TEST(RunComponentsDetect, SyncGivesTheSameOutputWithoutMasks) {
  TempDir tmp{"apps"};
  const FakeRoomDataset dataset(4);
  SegmenterOptions o;
  o.segmenter = "none";
  const auto threaded = RunComponentsDetect(dataset, All(dataset), {}, o, tmp.str() + "/a", true);
  o.sync = true;
  o.no_masks = true;
  const auto sync = RunComponentsDetect(dataset, All(dataset), {}, o, tmp.str() + "/b", true);
  EXPECT_EQ(ReadWithoutTimes(threaded.components_path), ReadWithoutTimes(sync.components_path));
  EXPECT_EQ(ReadWithoutTimes(threaded.planes_path), ReadWithoutTimes(sync.planes_path));
  EXPECT_TRUE(fs::exists(tmp.str() + "/a/masks"));
  EXPECT_FALSE(fs::exists(tmp.str() + "/b/masks"));
}

TEST(RunComponentsDetect, NoReadableFrameFailsAndLeavesNoOutput) {
  TempDir tmp{"apps"};
  const FakeRoomDataset dataset(2, {0, 1});
  SegmenterOptions o;
  o.segmenter = "none";
  const std::string out = tmp.str() + "/out";
  try {
    RunComponentsDetect(dataset, All(dataset), {}, o, out, true);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "no frame of fake:room (2 frames) could be processed");
  }
  for (const char* f : {"planes.jsonl", "components.jsonl", "pipeline_config.yaml"}) {
    EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
    EXPECT_FALSE(fs::exists(out + "/" + f + ".partial")) << f;
  }
}

TEST(RunComponentsDetect, BadOptionsFailBeforeAnyOutput) {
  TempDir tmp{"apps"};
  const FakeRoomDataset dataset(1);
  const std::string out = tmp.str() + "/out";
  SegmenterOptions o;
  o.segmenter = "none";
  o.gravity = "0,0";
  EXPECT_THROW(RunComponentsDetect(dataset, All(dataset), {}, o, out, true), std::runtime_error);
  o.gravity.clear();
  o.model = "m.onnx";
  EXPECT_THROW(RunComponentsDetect(dataset, All(dataset), {}, o, out, true), std::runtime_error);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace strux::apps
