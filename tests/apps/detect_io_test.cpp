// apps/detect_io.hpp: the dataset source, the all-or-nothing text file, RunToEnd and MedianOf.
#include "apps/detect_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/apps/fake_dataset.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;
using strux::testing::FakeRoomDataset;
using strux::testing::TempDir;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(DatasetSource, ReadsTheSelectionInOrderAndWarnsAboutBadFrames) {
  const FakeRoomDataset dataset(6, {2, 5});
  std::vector<std::string> warnings;
  DatasetSource source(dataset, {0, 2, 3, 5},
                       [&](const std::string& line) { warnings.push_back(line); });
  std::vector<size_t> read;
  while (auto f = source.Next()) read.push_back(f->index);
  EXPECT_EQ(read, (std::vector<size_t>{0, 3}));
  EXPECT_EQ(source.skipped(), 2u);
  EXPECT_EQ(warnings, (std::vector<std::string>{
                          "strux detect: warning: skipping frame 2: " + FakeRoomDataset::Path(2) +
                              ": cannot decode image",
                          "strux detect: warning: skipping frame 5: " + FakeRoomDataset::Path(5) +
                              ": cannot decode image"}));
  EXPECT_FALSE(source.Next());  // stays at the end
}

TEST(PendingTextFile, AppearsWithItsTextOnlyWhenCommitted) {
  TempDir tmp{"apps"};
  const std::string dir = tmp.str() + "/out/sub";  // created
  const std::string text = "# header\nsensor:\n  max_depth_m: 4\n";
  {
    PendingTextFile f(dir, "cfg.yaml", text);
    EXPECT_TRUE(fs::exists(dir + "/cfg.yaml.partial"));
    EXPECT_FALSE(fs::exists(dir + "/cfg.yaml"));
    EXPECT_EQ(f.Commit(), dir + "/cfg.yaml");
  }
  EXPECT_EQ(Slurp(dir + "/cfg.yaml"), text);
  EXPECT_FALSE(fs::exists(dir + "/cfg.yaml.partial"));
  {
    // A new run removes the stale file at once; uncommitted, it leaves nothing behind.
    PendingTextFile f(dir, "cfg.yaml", "other");
    EXPECT_FALSE(fs::exists(dir + "/cfg.yaml"));
  }
  EXPECT_FALSE(fs::exists(dir + "/cfg.yaml"));
  EXPECT_FALSE(fs::exists(dir + "/cfg.yaml.partial"));
}

TEST(PendingTextFile, UnwritableFolderIsNamed) {
  TempDir tmp{"apps"};
  const std::string file = tmp.str() + "/a_file";
  strux::testing::WriteText(file, "x");
  try {
    PendingTextFile f(file, "cfg.yaml", "text");
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

TEST(MedianOf, UpperMedianAndZeroForNothing) {
  EXPECT_EQ(MedianOf({}), 0.0);
  EXPECT_EQ(MedianOf({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(MedianOf({4.0, 1.0, 3.0, 2.0}), 3.0);
}

/// planes.jsonl of a planes-only runtime run over `dataset`, without the timing field.
std::vector<nlohmann::json> PlanesRun(const io::Dataset& dataset, const std::string& dir,
                                      bool sync) {
  pipeline::Pipeline pipe(pipeline::PipelineConfig{}, semantics::ClassMap::Preset("nyu40"));
  PlanesSink planes(dir);
  std::vector<size_t> all(dataset.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  DatasetSource source(dataset, all, [](const std::string&) {});
  pipeline::Runtime runtime(pipe, nullptr, {&planes});
  RunToEnd(runtime, source, sync);
  EXPECT_EQ(planes.detect_ms().size(), dataset.size() - source.skipped());
  std::ifstream in(planes.Commit());
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(nlohmann::json::parse(line));
    lines.back().erase("time_ms");
  }
  return lines;
}

TEST(RunToEnd, ThreadedAndSynchronousWriteTheSamePlanes) {
  TempDir tmp{"apps"};
  const FakeRoomDataset dataset(4, {1});
  const auto threaded = PlanesRun(dataset, tmp.str() + "/threaded", false);
  const auto sync = PlanesRun(dataset, tmp.str() + "/sync", true);
  ASSERT_EQ(threaded.size(), 3u);
  EXPECT_EQ(threaded, sync);
  EXPECT_EQ(threaded[1]["frame"], 2);
  EXPECT_FALSE(threaded[0]["planes"].empty());
}

}  // namespace
}  // namespace strux::apps
