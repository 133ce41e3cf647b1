// apps/detect_io.hpp: the dataset source, the all-or-nothing text file, RunToEnd and MedianOf.
#include "apps/detect_io.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/run_interrupt.hpp"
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

/// A segmenter whose input is bad for the frames in `bad` (io::BadFrameError, as the labels
/// backend throws for a corrupt label image) and that fails outright on `fatal`.
class FlakySegmenter final : public semantics::Segmenter {
 public:
  FlakySegmenter(std::set<size_t> bad, std::set<size_t> fatal = {})
      : bad_(std::move(bad)), fatal_(std::move(fatal)) {}
  semantics::LabelMap Segment(const RgbdFrame& frame) override {
    if (bad_.count(frame.index))
      throw io::BadFrameError("labels/" + std::to_string(frame.index) + ".png", "cannot decode");
    if (fatal_.count(frame.index)) throw std::runtime_error("the network is gone");
    return {};
  }
  std::string Name() const override { return "flaky"; }

 private:
  std::set<size_t> bad_, fatal_;
};

/// Collects the frame indices it receives.
struct IndexSink final : pipeline::ResultSink {
  std::vector<size_t> frames;
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult&) override {
    frames.push_back(frame.index);
  }
};

TEST(SkipBadFrames, BadSegmenterInputSkipsItsFrameThreadedAndSynchronous) {
  const FakeRoomDataset dataset(5);
  for (const bool sync : {false, true}) {
    pipeline::PipelineConfig cfg;
    cfg.keyframes = pipeline::KeyframeConfig{};  // every frame
    pipeline::Pipeline pipe(cfg, semantics::ClassMap::Preset("nyu40"));
    FlakySegmenter seg({1, 3});
    IndexSink sink;
    std::vector<std::string> warnings;
    const auto warn = [&](const std::string& w) { warnings.push_back(w); };
    DatasetSource source(dataset, {0, 1, 2, 3, 4}, warn);
    pipeline::Runtime runtime(pipe, &seg, {&sink}, {}, SkipBadFrames(warn));
    RunToEnd(runtime, source, sync);
    EXPECT_EQ(sink.frames, (std::vector<size_t>{0, 2, 4})) << "sync " << sync;
    EXPECT_EQ(runtime.skipped(), 2u);
    EXPECT_EQ(warnings,
              (std::vector<std::string>{
                  "strux detect: warning: skipping frame 1: labels/1.png: cannot decode",
                  "strux detect: warning: skipping frame 3: labels/3.png: cannot decode"}))
        << "sync " << sync;
  }
}

TEST(SkipBadFrames, OtherSegmenterErrorsStillFailTheRun) {
  const FakeRoomDataset dataset(4);
  for (const bool sync : {false, true}) {
    pipeline::PipelineConfig cfg;
    cfg.keyframes = pipeline::KeyframeConfig{};
    pipeline::Pipeline pipe(cfg, semantics::ClassMap::Preset("nyu40"));
    FlakySegmenter seg({}, {2});
    IndexSink sink;
    DatasetSource source(dataset, {0, 1, 2, 3}, [](const std::string&) {});
    pipeline::Runtime runtime(pipe, &seg, {&sink}, {}, SkipBadFrames([](const std::string&) {}));
    EXPECT_THROW(RunToEnd(runtime, source, sync), std::runtime_error) << "sync " << sync;
  }
}

TEST(DatasetSource, EndsEarlyOnARecordedSignalAndRunToEndReportsIt) {
  const FakeRoomDataset dataset(4);
  DatasetSource source(dataset, {0, 1, 2, 3}, [](const std::string&) {});
  ASSERT_TRUE(source.Next());
  RequestInterrupt(SIGTERM);
  EXPECT_FALSE(source.Next());
  pipeline::Pipeline pipe(pipeline::PipelineConfig{}, semantics::ClassMap::Preset("nyu40"));
  pipeline::Runtime runtime(pipe, nullptr, {});
  try {
    RunToEnd(runtime, source, /*sync=*/true);
    ADD_FAILURE() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signo(), SIGTERM);
    EXPECT_STREQ(e.what(), "interrupted by SIGTERM");
  }
  ClearInterrupt();
  EXPECT_TRUE(source.Next());  // the source resumes: nothing was consumed by the stop
}

}  // namespace
}  // namespace strux::apps
