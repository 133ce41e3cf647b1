// `strux map` (and `strux eval map` on its output) as a process on a small strux synth sequence
// of the "room" preset rendered by the test.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/scene_graph_io.hpp"
#include "synth/presets.hpp"
#include "synth/sequence.hpp"
#include "tests/apps/run_strux.hpp"
#include "tests/io/fixtures.hpp"

namespace strux {
namespace {

namespace fs = std::filesystem;
using strux::testing::RunResult;
using strux::testing::RunStrux;
using strux::testing::Slurp;
using strux::testing::TempDir;
using strux::testing::WriteText;

constexpr int kFrames = 90;      // the sequence that is mapped
constexpr int kSmallFrames = 8;  // the sequence of the bad-input runs

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Files ending in ".partial" anywhere under `dir`.
std::vector<std::string> PartialFiles(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string p = e.path().string();
    if (p.size() > 8 && p.compare(p.size() - 8, 8, ".partial") == 0) out.push_back(p);
  }
  return out;
}

int CountLabel(const io::SceneGraphFile& g, semantics::SemanticClass label) {
  int n = 0;
  for (const auto& c : g.components) n += c.label == label;
  return n;
}

int CountRooms(const io::SceneGraphFile& g) {
  int n = 0;
  for (const auto& r : g.rooms) n += r.type == mapping::SpaceType::kRoom;
  return n;
}

/// The data lines of a TUM trajectory (comments dropped) and the comment lines before them.
struct TrajectoryText {
  std::vector<std::string> header, lines;
};
TrajectoryText ReadTrajectoryText(const std::string& path) {
  TrajectoryText t;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') {
      EXPECT_TRUE(t.lines.empty()) << "comment after data in " << path;
      t.header.push_back(line);
    } else if (!line.empty()) {
      t.lines.push_back(line);
    }
  }
  return t;
}

/// Renders the "room" preset at `width` x `height` (label_pred/ included) into `dir`.
void RenderRoom(const std::string& dir, int frames, double rate_hz, int width, int height) {
  synth::SynthConfig cfg;
  cfg.seed = 1;
  cfg.render.SetHorizontalFov(width, height, 62.7264);
  cfg.trajectory.frames = frames;
  cfg.trajectory.rate_hz = rate_hz;
  cfg.write_seg = true;
  synth::WriteSynthSequence(synth::MakePreset("room", 1), cfg, dir);
}

/// Sequences rendered at most once per test process (ctest runs every test in its own process:
/// each test renders only what it uses), in a folder removed at the end.
class MapCommand : public ::testing::Test {
 protected:
  static void TearDownTestSuite() { seq_tmp_.reset(); }

  void SetUp() override { ASSERT_TRUE(fs::exists(std::string(STRUX_BINARY_DIR) + "/bin/strux")); }

  /// A 90-frame walk (5 Hz, 18 s) through the room at 320 x 240: enough to map it.
  static const std::string& Sequence() {
    static const std::string dir = [] {
      const std::string d = Tmp().str() + "/room";
      RenderRoom(d, kFrames, 5.0, 320, 240);
      return d;
    }();
    return dir;
  }
  /// 8 frames at 160 x 120, for the runs that fail or map nothing.
  static const std::string& SmallSequence() {
    static const std::string dir = [] {
      const std::string d = Tmp().str() + "/small";
      RenderRoom(d, kSmallFrames, 30.0, 160, 120);
      return d;
    }();
    return dir;
  }
  static std::string Map(const std::string& seq, const std::string& out) {
    return "map --dataset tum:" + seq + " --out " + out;
  }

  /// Checks the files of a successful run into `out` and returns its scene graph.
  static io::SceneGraphFile CheckOutputs(const std::string& out) {
    for (const char* f :
         {"scene_graph.json", "scene_graph.graphml", "map.ply", "viewer.html", "components.jsonl"})
      EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
    EXPECT_EQ(PartialFiles(out), std::vector<std::string>{});
    return io::ReadSceneGraphJson(out + "/scene_graph.json");
  }

  TempDir tmp_{"apps_map"};

 private:
  static const TempDir& Tmp() {
    if (!seq_tmp_) seq_tmp_ = std::make_unique<TempDir>("apps_map_seq");
    return *seq_tmp_;
  }
  static std::unique_ptr<TempDir> seq_tmp_;
};
std::unique_ptr<TempDir> MapCommand::seq_tmp_;

TEST_F(MapCommand, MapsTheRoomEvalMapScoresItAndAPosesFileGivesTheSameMap) {
  const std::string& seq = Sequence();
  const std::string out = tmp_.str() + "/map";
  const RunResult r = RunStrux(tmp_, Map(seq, out) + " --segmenter none");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const io::SceneGraphFile g = CheckOutputs(out);
  const int walls = CountLabel(g, semantics::SemanticClass::kWall);
  EXPECT_GE(walls, 3);
  EXPECT_EQ(CountLabel(g, semantics::SemanticClass::kFloor), 1);
  EXPECT_GE(CountRooms(g), 1);
  EXPECT_FALSE(g.keyframes.empty());
  EXPECT_TRUE(g.up_world.isApprox(Eigen::Vector3d::UnitZ(), 1e-6)) << g.up_world.transpose();
  // The summary on stdout agrees with the file.
  EXPECT_TRUE(Contains(r.out, std::to_string(kFrames) + " frames mapped (0 without pose")) << r.out;
  EXPECT_TRUE(Contains(r.out, std::to_string(walls) + " walls + 1 floors")) << r.out;
  EXPECT_TRUE(Contains(r.out, std::to_string(CountRooms(g)) + " rooms")) << r.out;
  EXPECT_TRUE(Contains(r.out, out + "/viewer.html")) << r.out;
  EXPECT_EQ(r.err, "");  // not a terminal: no progress bar, and no warning

  // `strux eval map` on it: the JSON has the documented keys and the room's planes are found.
  const std::string json_path = tmp_.str() + "/eval.json";
  const RunResult e =
      RunStrux(tmp_, "eval map --gt " + seq + " --pred " + out + " --json " + json_path);
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  EXPECT_TRUE(Contains(e.out, "Total")) << e.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(json_path));
  ASSERT_TRUE(j.contains("sequences") && j.contains("total")) << j.dump(2);
  ASSERT_EQ(j["sequences"].size(), 1u);
  const auto& s = j["sequences"][0];
  for (const char* k :
       {"sequence", "required_planes", "map_components", "components", "rooms", "corridors"})
    EXPECT_TRUE(s.contains(k)) << k;
  for (const char* kind : {"components", "rooms", "corridors"})
    for (const char* k : {"tp", "fp", "fn", "ignored", "precision", "recall", "f1"})
      EXPECT_TRUE(s[kind].contains(k) && j["total"][kind].contains(k)) << kind << "." << k;
  EXPECT_EQ(s["sequence"], "room");
  EXPECT_EQ(s["map_components"].get<int>(), static_cast<int>(g.components.size()));
  EXPECT_GE(s["required_planes"].get<int>(), 4);  // at least 3 walls and the floor were seen
  EXPECT_GT(s["components"]["recall"].get<double>(), 0.5) << s.dump(2);
  EXPECT_GT(s["components"]["precision"].get<double>(), 0.5) << s.dump(2);
  EXPECT_EQ(s["components"]["tp"].get<int>() + s["components"]["fp"].get<int>() +
                s["components"]["ignored"].get<int>(),
            static_cast<int>(g.components.size()));
  EXPECT_EQ(s["rooms"]["tp"].get<int>(), 1) << s.dump(2);  // the room was walked in and found

  // The same poses from a file (--poses FILE: a copy of the ground truth) give the same map.
  const std::string poses = tmp_.str() + "/estimated.txt";
  fs::copy_file(seq + "/groundtruth.txt", poses);
  const std::string out_file = tmp_.str() + "/map_file";
  const RunResult b = RunStrux(tmp_, Map(seq, out_file) + " --quiet --poses " + poses);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(b.out, "");  // --quiet
  const io::SceneGraphFile gb = CheckOutputs(out_file);
  EXPECT_EQ(gb.components.size(), g.components.size());
  EXPECT_EQ(CountLabel(gb, semantics::SemanticClass::kWall), walls);
  EXPECT_EQ(gb.rooms.size(), g.rooms.size());
  EXPECT_EQ(gb.keyframes.size(), g.keyframes.size());
}

TEST_F(MapCommand, LabelsSegmenterMapsTheRoom) {
  const std::string& seq = Sequence();
  const std::string out = tmp_.str() + "/map";
  const RunResult r =
      RunStrux(tmp_, Map(seq, out) + " --segmenter labels --labels " + seq + "/label_pred");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const io::SceneGraphFile g = CheckOutputs(out);
  EXPECT_GE(CountLabel(g, semantics::SemanticClass::kWall), 3);
  EXPECT_EQ(CountLabel(g, semantics::SemanticClass::kFloor), 1);
  EXPECT_TRUE(fs::is_directory(out + "/masks"));
  EXPECT_TRUE(Contains(r.out, "walls")) << r.out;
  EXPECT_TRUE(Contains(r.out, "rooms")) << r.out;
  const std::string json_path = tmp_.str() + "/eval.json";
  const RunResult e =
      RunStrux(tmp_, "eval map --gt " + seq + " --pred " + out + " --json " + json_path);
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const nlohmann::json j = nlohmann::json::parse(Slurp(json_path));
  EXPECT_GT(j["total"]["components"]["recall"].get<double>(), 0.5) << j.dump(2);
}

TEST_F(MapCommand, BadPosesFilesFailNamingTheFile) {
  const std::string& seq = SmallSequence();
  const TrajectoryText gt = ReadTrajectoryText(seq + "/groundtruth.txt");
  ASSERT_EQ(gt.lines.size(), static_cast<size_t>(kSmallFrames));
  std::string head;
  for (const auto& h : gt.header) head += h + "\n";

  // Fewer poses than frames.
  const std::string short_path = tmp_.str() + "/short.txt";
  std::string text = head;
  for (int i = 0; i < kSmallFrames / 2; ++i) text += gt.lines[static_cast<size_t>(i)] + "\n";
  WriteText(short_path, text);
  RunResult r = RunStrux(tmp_, Map(seq, tmp_.str() + "/short") + " --poses " + short_path);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, short_path)) << r.err;
  EXPECT_TRUE(Contains(r.err, std::to_string(kSmallFrames / 2) + " poses")) << r.err;
  EXPECT_FALSE(fs::exists(tmp_.str() + "/short/scene_graph.json"));

  // A NaN in the 5th pose: the message names the file and its line.
  const std::string nan_path = tmp_.str() + "/nan.txt";
  text = head;
  for (size_t i = 0; i < gt.lines.size(); ++i) {
    std::string line = gt.lines[i];
    if (i == 4) {
      std::istringstream ss(line);
      std::string t, x;
      ss >> t >> x;
      line = t + " nan" + line.substr(t.size() + 1 + x.size());
    }
    text += line + "\n";
  }
  WriteText(nan_path, text);
  const size_t nan_line = gt.header.size() + 5;
  r = RunStrux(tmp_, Map(seq, tmp_.str() + "/nan") + " --poses " + nan_path);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, nan_path)) << r.err;
  EXPECT_TRUE(Contains(r.err, "line " + std::to_string(nan_line) + ":")) << r.err;
  EXPECT_FALSE(fs::exists(tmp_.str() + "/nan/scene_graph.json"));

  // A missing file.
  const std::string missing = tmp_.str() + "/no_such_poses.txt";
  r = RunStrux(tmp_, Map(seq, tmp_.str() + "/missing") + " --poses " + missing);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, missing)) << r.err;
}

TEST_F(MapCommand, SequenceWithoutPosesGivesAnEmptyValidMap) {
  // The same frames without groundtruth.txt (images shared through symlinks).
  const std::string& seq = SmallSequence();
  const std::string dir = tmp_.Sub("unposed");
  for (const char* f : {"rgb.txt", "depth.txt", "associations.txt", "intrinsics.txt"})
    fs::copy_file(seq + "/" + f, dir + "/" + f);
  for (const char* d : {"rgb", "depth"}) fs::create_directory_symlink(seq + "/" + d, dir + "/" + d);
  const std::string out = tmp_.str() + "/map";
  const RunResult r = RunStrux(tmp_, Map(dir, out));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(Contains(r.err, "warning")) << r.err;
  EXPECT_TRUE(Contains(r.err, "no pose")) << r.err;
  EXPECT_TRUE(Contains(r.out, "0 frames mapped (" + std::to_string(kSmallFrames) + " without pose"))
      << r.out;
  const io::SceneGraphFile g = CheckOutputs(out);
  EXPECT_EQ(g.components.size(), 0u);
  EXPECT_EQ(g.rooms.size(), 0u);
  EXPECT_EQ(g.doors.size(), 0u);
  EXPECT_EQ(g.keyframes.size(), 0u);
  // The per-frame pipeline still ran on every frame.
  std::ifstream in(out + "/components.jsonl");
  size_t lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty();
  EXPECT_EQ(lines, static_cast<size_t>(kSmallFrames));
}

TEST_F(MapCommand, BadOptionsNameTheOption) {
  const std::string& seq = SmallSequence();
  RunResult r = RunStrux(tmp_, Map(seq, tmp_.str() + "/a") + " --stride 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, "--stride")) << r.err;
  r = RunStrux(tmp_, Map(seq, tmp_.str() + "/b") + " --poses ''");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, "--poses")) << r.err;
  r = RunStrux(tmp_, "map --dataset tum:" + seq);  // no --out
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.err, "--out")) << r.err;
  for (const char* d : {"a", "b"})
    EXPECT_FALSE(fs::exists(tmp_.str() + "/" + d + "/scene_graph.json")) << d;
}

}  // namespace
}  // namespace strux
