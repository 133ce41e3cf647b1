// `strux detect` as a process on a fixture TUM sequence of an analytic box room.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/dataset.hpp"
#include "io/image_io.hpp"
#include "io/scene_graph_io.hpp"
#include "io/trajectory.hpp"
#include "tests/apps/run_strux.hpp"
#include "tests/common/analytic_scene.hpp"
#include "tests/io/fixtures.hpp"

namespace strux {
namespace {

namespace fs = std::filesystem;
using strux::testing::RunResult;
using strux::testing::RunStrux;
using strux::testing::Slurp;
using strux::testing::Stamp;
using strux::testing::TempDir;
using strux::testing::WriteText;

constexpr int kFrames = 6;
const PinholeCamera kCam{260.0, 260.0, 159.5, 119.5, 320, 240};
const char* kIntrinsics = "260,260,159.5,119.5";

/// Writes a TUM sequence of a 5 x 4 x 2.7 m box room seen from a camera turning on the spot,
/// with ground truth. Returns the folder.
std::string WriteRoomSequence(const TempDir& tmp) {
  const std::string dir = tmp.Sub("room");
  const auto scene = strux::testing::BoxRoom();
  std::string depth_txt, rgb_txt;
  std::vector<io::StampedPose> gt;
  for (int i = 0; i < kFrames; ++i) {
    const double t = 1.0 + i / 30.0;
    const double yaw = 0.3 * i;
    const Eigen::Vector3d eye(2.5, 2.0, 1.4);
    const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), -0.4);
    const Eigen::Isometry3d T = strux::testing::LookAt(eye, target);
    const auto r = strux::testing::Render(scene, kCam, T, true, 10 + i);
    const std::string name = Stamp(t) + ".png";
    fs::create_directories(dir + "/depth");
    io::WriteDepthPng(dir + "/depth/" + name, r.depth);
    strux::testing::WriteImage(dir + "/rgb/" + name,
                               strux::testing::ColorMat(90, 90, 90, kCam.width, kCam.height));
    depth_txt += Stamp(t) + " depth/" + name + "\n";
    rgb_txt += Stamp(t) + " rgb/" + name + "\n";
    io::StampedPose p;
    p.timestamp = t;
    p.t_world_camera = T.translation();
    p.q_world_camera = Eigen::Quaterniond(T.linear());
    gt.push_back(p);
  }
  WriteText(dir + "/depth.txt", depth_txt);
  WriteText(dir + "/rgb.txt", rgb_txt);
  io::WriteTumTrajectory(dir + "/groundtruth.txt", gt);
  return dir;
}

std::vector<nlohmann::json> ReadJsonl(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

std::vector<size_t> FrameIndices(const std::vector<nlohmann::json>& lines) {
  std::vector<size_t> idx;
  for (const auto& j : lines) idx.push_back(j["frame"].get<size_t>());
  return idx;
}

class DetectCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(std::string(STRUX_BINARY_DIR) + "/bin/strux"));
    seq_ = WriteRoomSequence(tmp_);
    out_ = tmp_.str() + "/out";
  }
  std::string Base() const {
    return "detect --dataset tum:" + seq_ + " --intrinsics " + kIntrinsics + " --out " + out_;
  }
  TempDir tmp_{"apps"};
  std::string seq_;
  std::string out_;
};

TEST_F(DetectCommand, WritesOneRecordPerFrameWithWorldPlanes) {
  const RunResult r = RunStrux(tmp_, Base());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // stderr is not a terminal: no progress output
  EXPECT_NE(r.out.find("6 frames processed, 0 skipped"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(out_ + "/planes.jsonl"));
  EXPECT_FALSE(fs::exists(out_ + "/planes.jsonl.partial"));
  const auto lines = ReadJsonl(out_ + "/planes.jsonl");
  ASSERT_EQ(lines.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(FrameIndices(lines), (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  for (const auto& j : lines) {
    EXPECT_GE(j["time_ms"].get<double>(), 0.0);
    ASSERT_FALSE(j["planes"].empty()) << j.dump();
    // The room's walls and floor: every plane is axis-aligned in the world, and a floor
    // (normal +z, d_world = 0) is seen in every frame since the camera looks down.
    bool floor = false;
    for (const auto& p : j["planes"]) {
      ASSERT_TRUE(p.contains("normal_world"));
      const double nz = p["normal_world"][2].get<double>();
      if (nz > 0.99 && std::abs(p["d_world"].get<double>()) < 0.05) floor = true;
      EXPECT_GT(p["d"].get<double>(), 0.0);
      EXPECT_GT(p["inliers"].get<int>(), 0);
    }
    EXPECT_TRUE(floor) << j.dump();
  }
  // The effective config is saved and accepted again by --config.
  ASSERT_TRUE(fs::exists(out_ + "/detect_config.yaml"));
  const RunResult again =
      RunStrux(tmp_, Base() + " --quiet --config " + out_ + "/detect_config.yaml");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, "");  // --quiet: no summary
  EXPECT_EQ(ReadJsonl(out_ + "/planes.jsonl").size(), static_cast<size_t>(kFrames));
}

TEST_F(DetectCommand, ProgressBarOnlyOnATerminal) {
  // util-linux `script` runs the command on a pseudo-terminal.
  if (!fs::exists("/usr/bin/script")) GTEST_SKIP() << "no /usr/bin/script";
  const std::string log = tmp_.str() + "/tty.txt";
  auto run = [&](const std::string& extra) {
    const std::string cmd = "/usr/bin/script -qec \"'" + std::string(STRUX_BINARY_DIR) +
                            "/bin/strux' " + Base() + extra + "\" /dev/null >'" + log +
                            "' 2>&1 </dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return Slurp(log);
  };
  const std::string tty = run("");
  EXPECT_NE(tty.find("frames/s"), std::string::npos) << tty;
  EXPECT_NE(tty.find("6/6"), std::string::npos) << tty;
  const std::string quiet = run(" --quiet");
  EXPECT_EQ(quiet.find("frames/s"), std::string::npos) << quiet;
}

TEST_F(DetectCommand, FramesAndStrideSelectSequenceIndices) {
  RunResult r = RunStrux(tmp_, Base() + " --frames 1:5 --stride 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(FrameIndices(ReadJsonl(out_ + "/planes.jsonl")), (std::vector<size_t>{1, 3}));
  r = RunStrux(tmp_, Base() + " --frames 4:");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(FrameIndices(ReadJsonl(out_ + "/planes.jsonl")), (std::vector<size_t>{4, 5}));
  r = RunStrux(tmp_, Base() + " --frames 3:100 --stride 2 --method ransac");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(FrameIndices(ReadJsonl(out_ + "/planes.jsonl")), (std::vector<size_t>{3, 5}));
  r = RunStrux(tmp_, Base() + " --frames 6:");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("selects no frame"), std::string::npos) << r.err;
  r = RunStrux(tmp_, Base() + " --frames 2");
  EXPECT_NE(r.exit_code, 0);
  r = RunStrux(tmp_, Base() + " --stride 0");
  EXPECT_NE(r.exit_code, 0);
}

TEST_F(DetectCommand, BadFrameIsWarnedAndSkipped) {
  const std::string bad = seq_ + "/depth/" + Stamp(1.0 + 2 / 30.0) + ".png";
  WriteText(bad, "corrupt");
  const RunResult r = RunStrux(tmp_, Base());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot decode"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("5 frames processed, 1 skipped"), std::string::npos) << r.out;
  EXPECT_EQ(FrameIndices(ReadJsonl(out_ + "/planes.jsonl")), (std::vector<size_t>{0, 1, 3, 4, 5}));
}

TEST_F(DetectCommand, WrongDepthScaleIsReportedPerFrame) {
  const RunResult r = RunStrux(tmp_, Base() + " --depth-scale 100");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("depth scale looks wrong"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pass --depth-scale"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out_ + "/planes.jsonl"));
}

TEST_F(DetectCommand, EveryFrameBadFailsAndLeavesNoOutput) {
  fs::remove_all(seq_ + "/depth");
  const RunResult r = RunStrux(tmp_, Base());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no frame"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("file not found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out_ + "/planes.jsonl"));
  EXPECT_FALSE(fs::exists(out_ + "/planes.jsonl.partial"));
  // Nor a config presented as the config of a complete run.
  EXPECT_FALSE(fs::exists(out_ + "/detect_config.yaml"));
  EXPECT_FALSE(fs::exists(out_ + "/detect_config.yaml.partial"));
}

// Outputs are all or nothing (docs/cli.md, "Outputs"): a failed run leaves the earlier ones as
// they were (tests/apps/cmd_outputs_test.cpp has the rest).
TEST_F(DetectCommand, FailedRunKeepsTheEarlierOutputs) {
  ASSERT_EQ(RunStrux(tmp_, Base() + " --quiet").exit_code, 0);
  const std::string config = Slurp(out_ + "/detect_config.yaml");
  const std::string planes = Slurp(out_ + "/planes.jsonl");
  fs::remove_all(seq_ + "/depth");
  EXPECT_NE(RunStrux(tmp_, Base()).exit_code, 0);
  EXPECT_EQ(Slurp(out_ + "/detect_config.yaml"), config);
  EXPECT_EQ(Slurp(out_ + "/planes.jsonl"), planes);
  EXPECT_NE(RunStrux(tmp_, Base() + " --segmenter none").exit_code, 0);
  EXPECT_EQ(Slurp(out_ + "/planes.jsonl"), planes);
  EXPECT_FALSE(fs::exists(out_ + "/pipeline_config.yaml"));
  EXPECT_FALSE(fs::exists(out_ + "/pipeline_config.yaml.partial"));
  EXPECT_FALSE(fs::exists(out_ + "/components.jsonl"));
}

TEST_F(DetectCommand, PipelineConfigSetsEveryStage) {
  const std::string cfg = tmp_.str() + "/pipeline.yaml";
  // No detector: section at all: still a pipeline config (it used to be read as detector fields).
  WriteText(cfg,
            "semantic:\n  ransac_iterations: 33\nvalidation:\n  min_area_m2: 777\n"
            "fusion: {}\n");
  RunResult r = RunStrux(tmp_, Base() + " --quiet --segmenter none --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string saved = Slurp(out_ + "/pipeline_config.yaml");
  EXPECT_NE(saved.find("ransac_iterations: 33"), std::string::npos) << saved;
  EXPECT_NE(saved.find("min_area_m2: 777"), std::string::npos) << saved;
  EXPECT_FALSE(fs::exists(out_ + "/pipeline_config.yaml.partial"));
  // The saved config is accepted again, with and without --segmenter.
  r = RunStrux(tmp_,
               Base() + " --quiet --segmenter none --config " + out_ + "/pipeline_config.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(Slurp(out_ + "/pipeline_config.yaml").find("min_area_m2: 777"), std::string::npos);
  r = RunStrux(tmp_, Base() + " --quiet --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Errors in any section name the file and the key path.
  WriteText(cfg, "validation:\n  min_inlier: 5\n");
  r = RunStrux(tmp_, Base() + " --segmenter none --config " + cfg);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(cfg + ": key 'validation.min_inlier': unknown key"), std::string::npos)
      << r.err;
  // A legacy file with detector fields at the top level still works.
  WriteText(cfg, "method: ransac\n");
  r = RunStrux(tmp_, Base() + " --quiet --segmenter none --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(Slurp(out_ + "/pipeline_config.yaml").find("method: ransac"), std::string::npos);
}

// The `sensor:` section reaches the geometry-only detector: a range that ends before the room's
// walls leaves every frame without planes, and the saved config (sensor + detector) carries it.
// The old per-stage keys fail with their key path.
TEST_F(DetectCommand, SensorSectionSetsTheRangeAndOldKeysFail) {
  const std::string cfg = tmp_.str() + "/sensor.yaml";
  WriteText(cfg, "sensor:\n  max_depth_m: 0.5\n  depth_noise: {sigma0_m: 0.0015}\n");
  RunResult r = RunStrux(tmp_, Base() + " --quiet --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = ReadJsonl(out_ + "/planes.jsonl");
  ASSERT_EQ(lines.size(), static_cast<size_t>(kFrames));
  for (const auto& j : lines) EXPECT_TRUE(j["planes"].empty()) << j.dump();
  const std::string saved = Slurp(out_ + "/detect_config.yaml");
  EXPECT_NE(saved.find("sensor:\n"), std::string::npos) << saved;
  EXPECT_NE(saved.find("max_depth_m: 0.5\n"), std::string::npos) << saved;
  EXPECT_NE(saved.find("sigma0_m: 0.0015\n"), std::string::npos) << saved;
  EXPECT_NE(saved.find("detector:\n"), std::string::npos) << saved;
  // The saved config runs again with the same range.
  r = RunStrux(tmp_, Base() + " --quiet --config " + out_ + "/detect_config.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& j : ReadJsonl(out_ + "/planes.jsonl")) EXPECT_TRUE(j["planes"].empty());
  WriteText(cfg, "detector:\n  organized: {noise_a_m: 0.002}\n");
  r = RunStrux(tmp_, Base() + " --config " + cfg);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(cfg + ": key 'detector.organized.noise_a_m': unknown key"),
            std::string::npos)
      << r.err;
  WriteText(cfg, "sensor:\n  max_depth_m: 0.1\n");  // below min_depth_m
  r = RunStrux(tmp_, Base() + " --config " + cfg);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("sensor.max_depth_m"), std::string::npos) << r.err;
}

TEST(DemoCommand, RunsTheWholePipelineAndScoresIt) {
  TempDir tmp{"apps"};
  ASSERT_TRUE(fs::exists(std::string(STRUX_BINARY_DIR) + "/bin/strux"));
  const std::string keep = tmp.str() + "/demo";
  const RunResult r = RunStrux(tmp, "demo --frames 8 --out " + keep);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // The summary: components kept vs rejected, per-class P/R/F1, per-stage times.
  for (const char* s : {"summary: 8 frames", "rejected by reason", "walls ", "floors ", "total ",
                        "median ms/frame: detect"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  }
  // Sane numbers: the total line is "total P x R y F1 z".
  const auto at = r.out.find("  total ");
  ASSERT_NE(at, std::string::npos) << r.out;
  double p = -1, rec = -1, f1 = -1;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, " total P %lf R %lf F1 %lf", &p, &rec, &f1), 3)
      << r.out.substr(at);
  EXPECT_GT(rec, 0.5) << r.out;
  EXPECT_GT(p, 0.5) << r.out;
  EXPECT_LE(p, 1.0);
  EXPECT_LE(rec, 1.0);
  // It ran `strux detect --segmenter labels` on the rendered sequence: its output is there and
  // `strux eval frames` on it agrees with the demo's total.
  EXPECT_EQ(ReadJsonl(keep + "/pred/components.jsonl").size(), 8u);
  const RunResult e = RunStrux(tmp, "eval frames --gt " + keep + " --pred " + keep + "/pred");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  char recall[16];
  std::snprintf(recall, sizeof(recall), "%.3f", rec);
  EXPECT_NE(e.out.find(recall), std::string::npos) << recall << "\n" << e.out;
  // It mapped the same frames as `strux map` does: the scene graph and its exports are in
  // OUT/map, the summary gives the map against the ground truth and the viewer's path, and
  // `strux eval map` on OUT/map agrees with it.
  for (const char* f :
       {"scene_graph.json", "scene_graph.graphml", "map.ply", "viewer.html", "components.jsonl"})
    EXPECT_TRUE(fs::exists(keep + "/map/" + f)) << f;
  EXPECT_NE(r.out.find("8 frames mapped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(keep + "/map/viewer.html"), std::string::npos) << r.out;
  const io::SceneGraphFile g = io::ReadSceneGraphJson(keep + "/map/scene_graph.json");
  EXPECT_FALSE(g.components.empty());
  const auto map_at = r.out.find("  components: ");
  ASSERT_NE(map_at, std::string::npos) << r.out;
  int comps = -1;
  ASSERT_EQ(std::sscanf(r.out.c_str() + map_at, " components: %d", &comps), 1);
  EXPECT_EQ(comps, static_cast<int>(g.components.size()));
  const auto prf = r.out.find("P ", map_at);
  ASSERT_NE(prf, std::string::npos);
  double mp = -1, mr = -1, mf = -1;
  ASSERT_EQ(std::sscanf(r.out.c_str() + prf, "P %lf R %lf F1 %lf", &mp, &mr, &mf), 3)
      << r.out.substr(map_at);
  EXPECT_GT(mr, 0.0) << r.out;
  EXPECT_NE(r.out.find("  spaces: "), std::string::npos) << r.out;
  const RunResult em = RunStrux(tmp, "eval map --gt " + keep + " --pred " + keep + "/map");
  ASSERT_EQ(em.exit_code, 0) << em.err;
  char map_prf[64];
  std::snprintf(map_prf, sizeof(map_prf), "%6.3f %6.3f %6.3f", mp, mr, mf);
  EXPECT_NE(em.out.find(map_prf), std::string::npos) << map_prf << "\n" << em.out;
}

TEST(DemoCommand, WithoutOutTheViewerIsNotPromised) {
  TempDir tmp{"apps"};
  const RunResult r = RunStrux(tmp, "demo --frames 3 --no-per-frame");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("3 frames mapped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--keep or --out"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("kept in"), std::string::npos) << r.out;
}

TEST(SynthCommand, TumReaderTakesTheIntrinsicsItWrites) {
  TempDir tmp{"apps"};
  const std::string dir = tmp.str() + "/fr1_synth";  // the folder name alone would say fr1
  const RunResult r = RunStrux(tmp,
                               "synth --preset room --frames 2 --quiet --fx 301.5 --fy 302.25 "
                               "--cx 150.5 --cy 118.75 --width 320 --height 240 --out " +
                                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PinholeCamera cam = io::OpenDataset("tum:" + dir)->Camera();
  EXPECT_DOUBLE_EQ(cam.fx, 301.5);
  EXPECT_DOUBLE_EQ(cam.fy, 302.25);
  EXPECT_DOUBLE_EQ(cam.cx, 150.5);
  EXPECT_DOUBLE_EQ(cam.cy, 118.75);
  EXPECT_EQ(cam.width, 320);
  EXPECT_EQ(cam.height, 240);
}

TEST(DemoCommand, FailsWhenThePipelineKeepsNothing) {
  TempDir tmp{"apps"};
  const std::string cfg = tmp.str() + "/strict.yaml";
  WriteText(cfg, "validation:\n  min_area_m2: 100000000\n");  // every plane is too small
  const RunResult r = RunStrux(tmp, "demo --frames 2 --no-per-frame --config " + cfg);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.err.find("no wall or floor component"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("too_small"), std::string::npos) << r.out;
}

TEST_F(DetectCommand, BadDatasetFailsWithMessage) {
  const std::string missing = tmp_.str() + "/nope";
  RunResult r = RunStrux(tmp_, "detect --dataset tum:" + missing + " --out " + out_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(missing + ": no such folder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out_ + "/planes.jsonl"));
  fs::remove(seq_ + "/depth.txt");
  r = RunStrux(tmp_, Base());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("depth.txt"), std::string::npos) << r.err;
  r = RunStrux(tmp_, "detect --dataset kinect:" + seq_ + " --out " + out_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("unknown dataset kind"), std::string::npos) << r.err;
}

TEST_F(DetectCommand, ConfigFileErrorsAndDetectorSection) {
  const std::string cfg = tmp_.str() + "/pipeline.yaml";
  WriteText(cfg, "detector:\n  method: ransac\n  preprocess: {sample_angle_deg: 0.5}\n");
  RunResult r = RunStrux(tmp_, Base() + " --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string saved = Slurp(out_ + "/detect_config.yaml");
  EXPECT_NE(saved.find("method: ransac"), std::string::npos) << saved;
  EXPECT_NE(saved.find("sample_angle_deg: 0.5"), std::string::npos) << saved;
  // --method overrides the file.
  r = RunStrux(tmp_, Base() + " --config " + cfg + " --method organized");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(Slurp(out_ + "/detect_config.yaml").find("method: organized"), std::string::npos);
  WriteText(cfg, "detector:\n  preprocess: {stride: 3}\n");
  r = RunStrux(tmp_, Base() + " --config " + cfg);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(cfg + ": key 'detector.preprocess.stride': unknown key"), std::string::npos)
      << r.err;
  r = RunStrux(tmp_, "detect --dataset tum:" + seq_ + " --intrinsics 1,2,3 --out " + out_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("fx,fy,cx,cy"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace strux
