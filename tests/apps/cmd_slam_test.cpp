// `strux slam` and `strux map --poses slam` as a user runs them: on a short rendered walk the
// three text files appear, the trajectory has one TUM line per tracked frame and `strux eval
// ate` reads the output folder; bad options are errors naming the option.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "synth/presets.hpp"
#include "synth/sequence.hpp"
#include "tests/apps/run_strux.hpp"

namespace strux::testing {
namespace {

namespace fs = std::filesystem;

/// Non-comment lines of `path`.
std::vector<std::string> DataLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  return lines;
}

TEST(SlamCommand, WritesTrajectoryKeyframesAndTrackingThenTheMap) {
  TempDir tmp;
  const std::string seq = tmp.str() + "/seq";
  synth::SynthConfig cfg;
  cfg.seed = 2;
  cfg.trajectory.frames = 60;
  cfg.write_seg = false;
  synth::WriteSynthSequence(synth::MakePreset("loop", 2), cfg, seq);
  const std::string out = tmp.str() + "/out";
  const RunResult r = RunStrux(tmp, "slam --dataset tum:" + seq + " --out " + out + " --sync");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("strux slam: 60 frames"), std::string::npos) << r.out;
  const auto trajectory = DataLines(out + "/trajectory.txt");
  const auto tracking = DataLines(out + "/tracking.txt");
  ASSERT_EQ(tracking.size(), 60u);
  int tracked = 0;
  for (const std::string& line : tracking) tracked += line.find(" lost ") == std::string::npos;
  EXPECT_EQ(static_cast<int>(trajectory.size()), tracked);
  for (const std::string& line : trajectory) {
    std::istringstream fields(line);
    int n = 0;
    for (double v; fields >> v;) ++n;
    EXPECT_EQ(n, 8) << line;
  }
  EXPECT_GE(DataLines(out + "/keyframes.txt").size(), 2u);
  EXPECT_TRUE(fs::exists(out + "/scene_graph.json"));
  const RunResult ate = RunStrux(tmp, "eval ate --gt " + seq + "/groundtruth.txt --est " + out);
  ASSERT_EQ(ate.exit_code, 0) << ate.err;
  EXPECT_NE(ate.out.find("ATE RMSE"), std::string::npos) << ate.out;
}

TEST(SlamCommand, BadOptionsAreErrorsNamingTheOption) {
  TempDir tmp;
  const RunResult r = RunStrux(
      tmp, "slam --dataset tum:" + tmp.str() + " --out " + tmp.str() + "/o --constraints maybe");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--constraints"), std::string::npos) << r.err;
  std::ofstream(tmp.str() + "/bad.yaml") << "slam:\n  tracking:\n    min_inliers: 2\n";
  const RunResult c = RunStrux(tmp, "slam --dataset tum:" + tmp.str() + " --out " + tmp.str() +
                                        "/o --config " + tmp.str() + "/bad.yaml");
  EXPECT_NE(c.exit_code, 0);
  EXPECT_NE(c.err.find("min_inliers"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(tmp.str() + "/o/trajectory.txt"));
}

}  // namespace
}  // namespace strux::testing
