// `strux detect --overlay`, DIR/contact.png, `strux eval frames --plot` and the one-frame input
// (`strux detect --color/--depth`) as processes: on a small strux synth sequence, on a frame of
// an analytic box room written here, and on the shared single-frame samples (skipped when
// /work/shared/data is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "eval/synth_eval.hpp"
#include "io/components_writer.hpp"
#include "io/dataset.hpp"
#include "io/image_io.hpp"
#include "io/overlay.hpp"
#include "strux/scene_graph/scene_graph.hpp"
#include "synth/presets.hpp"
#include "synth/sequence.hpp"
#include "tests/apps/run_strux.hpp"
#include "tests/common/analytic_scene.hpp"
#include "tests/io/fixtures.hpp"

namespace strux {
namespace {

namespace fs = std::filesystem;
using strux::testing::RunResult;
using strux::testing::RunStrux;
using strux::testing::TempDir;

std::vector<nlohmann::json> ReadJsonl(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

/// The labels of the components of the one record of `path`.
std::vector<std::string> Labels(const std::string& path) {
  std::vector<std::string> labels;
  const auto lines = ReadJsonl(path);
  if (lines.size() != 1) return labels;
  for (const auto& c : lines[0]["components"]) labels.push_back(c["label"].get<std::string>());
  return labels;
}

long Count(const std::vector<std::string>& v, const std::string& s) {
  return std::count(v.begin(), v.end(), s);
}

/// A 10-frame walk through the synth "room" at 640 x 480, rendered once per test process.
class PicturesCommand : public ::testing::Test {
 protected:
  static void TearDownTestSuite() { tmp_.reset(); }
  void SetUp() override { ASSERT_TRUE(fs::exists(std::string(STRUX_BINARY_DIR) + "/bin/strux")); }
  static TempDir& Tmp() {
    if (!tmp_) tmp_ = std::make_unique<TempDir>("pictures");
    return *tmp_;
  }
  static const std::string& Sequence() {
    static const std::string dir = [] {
      const std::string d = Tmp().str() + "/room";
      synth::SynthConfig cfg;
      cfg.seed = 1;
      cfg.trajectory.frames = 10;
      cfg.trajectory.rate_hz = 5.0;
      cfg.write_seg = true;
      synth::WriteSynthSequence(synth::MakePreset("room", 1), cfg, d);
      return d;
    }();
    return dir;
  }
  /// `strux detect --segmenter labels` on the sequence into `out` (extra options appended).
  static RunResult Detect(const std::string& out, const std::string& extra) {
    const std::string& s = Sequence();
    return RunStrux(Tmp(), "detect --dataset tum:" + s + " --segmenter labels --labels " + s +
                               "/label_pred --confidence " + s + "/confidence --out " + out + " " +
                               extra);
  }
  static std::unique_ptr<TempDir> tmp_;
};
std::unique_ptr<TempDir> PicturesCommand::tmp_;

TEST_F(PicturesCommand, OverlayFillsEachComponentInItsClassColour) {
  const std::string out = Tmp().str() + "/out_overlay";
  const RunResult r = Detect(out, "--overlay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto records = ReadJsonl(out + "/components.jsonl");
  ASSERT_FALSE(records.empty());
  const auto dataset = io::OpenDataset("tum:" + Sequence());
  size_t checked = 0;
  for (const auto& rec : records) {
    const size_t frame = rec["frame"].get<size_t>();
    const cv::Mat overlay = cv::imread(io::OverlayPath(out, frame), cv::IMREAD_COLOR);
    ASSERT_FALSE(overlay.empty()) << frame;
    EXPECT_EQ(overlay.cols, 640);
    EXPECT_EQ(overlay.rows, 480);
    if (rec["components"].empty()) continue;
    const Image<uint16_t> mask = io::ReadComponentMask(io::ComponentMaskPath(out, frame));
    // The colour image the overlay was drawn on, as the reader decodes it (RGB).
    const ColorImage rgb = dataset->Read(frame).color;
    ASSERT_EQ(rgb.width, 640);
    for (const auto& c : rec["components"]) {
      const int id = c["id"].get<int>() + 1;
      const auto want = scene_graph::ClassColor(
          FromString<semantics::SemanticClass>(c["label"].get<std::string>()));
      // Pixels deep inside the component (a 9 x 9 block of its id), outside the legend (the top
      // left 210 x 104 px): blend of image and colour.
      long inside = 0, matching = 0;
      for (int v = 4; v < 476; v += 3)
        for (int u = 4; u < 636; u += 3) {
          if (u < 210 && v < 104) continue;
          bool deep = true;
          for (int dv = -4; dv <= 4 && deep; ++dv)
            for (int du = -4; du <= 4 && deep; ++du) deep = mask.at(u + du, v + dv) == id;
          if (!deep) continue;
          ++inside;
          const cv::Vec3b o = overlay.at<cv::Vec3b>(v, u);
          const uint8_t* b = &rgb.data[3 * (static_cast<size_t>(v) * 640 + u)];
          const double e[3] = {0.5 * b[2] + 0.5 * want.b, 0.5 * b[1] + 0.5 * want.g,
                               0.5 * b[0] + 0.5 * want.r};
          matching += std::abs(o[0] - e[0]) <= 2 && std::abs(o[1] - e[1]) <= 2 &&
                      std::abs(o[2] - e[2]) <= 2;
        }
      if (inside < 2000) continue;
      // Its label (about 70 x 22 px) covers a few of them.
      EXPECT_GT(matching, 0.85 * inside) << "frame " << frame << " component " << id - 1;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5u);
  // The contact sheet: the 10 frames in rows of 4 thumbnails of 320 x 240.
  const cv::Mat sheet = cv::imread(out + "/contact.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(sheet.empty());
  EXPECT_EQ(sheet.cols, 8 + 4 * (320 + 8));
  EXPECT_EQ(sheet.rows, 36 + 3 * (240 + 26 + 8) + 8);
}

TEST_F(PicturesCommand, ContactSheetWithoutOverlayAndEvalPlots) {
  const std::string out = Tmp().str() + "/out_plain";
  const RunResult r = Detect(out, "");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out + "/overlay"));
  const cv::Mat sheet = cv::imread(out + "/contact.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(sheet.empty());
  EXPECT_GT(sheet.cols, 1000);
  // Component colours appear in the thumbnails (drawn on depth shading here: no colour read).
  // Walls are steel blue (80, 130, 200): blue well above red, as no depth shading is.
  const auto wall = scene_graph::ClassColor(semantics::SemanticClass::kWall);
  long bluish = 0;
  for (int v = 0; v < sheet.rows; ++v)
    for (int u = 0; u < sheet.cols; ++u) {
      const cv::Vec3b p = sheet.at<cv::Vec3b>(v, u);
      bluish += p[0] > p[2] + (wall.b - wall.r) / 4;
    }
  EXPECT_GT(bluish, 10000);

  const std::string plots = Tmp().str() + "/plots";
  const RunResult e =
      RunStrux(Tmp(), "eval frames --gt " + Sequence() + " --pred " + out + " --plot " + plots);
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const cv::Mat bars = cv::imread(plots + "/per_class.png", cv::IMREAD_COLOR);
  const cv::Mat timeline = cv::imread(plots + "/timeline.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(bars.empty());
  ASSERT_FALSE(timeline.empty());
  EXPECT_EQ(bars.cols, 800);
  EXPECT_EQ(timeline.cols, 1100);
  EXPECT_NE(e.out.find("per_class.png"), std::string::npos) << e.out;
  // What the charts show: per frame and per class counts that add up to the sequence's.
  const eval::SequenceResult res = eval::EvaluateSynthSequence(Sequence(), out, {});
  ASSERT_EQ(res.per_frame.size(), res.frames);
  eval::Counts frames_sum, classes_sum;
  for (const auto& f : res.per_frame) frames_sum += f.counts;
  for (const auto& [label, k] : res.per_class) classes_sum += k;
  EXPECT_EQ(res.per_class.size(), 2u);
  for (const eval::Counts& sum : {frames_sum, classes_sum}) {
    EXPECT_EQ(sum.tp, res.counts.tp);
    EXPECT_EQ(sum.fn, res.counts.fn);
    EXPECT_EQ(sum.fp, res.counts.fp);
  }
  EXPECT_GT(res.per_class.at("floor").tp, 0);
  EXPECT_GT(res.per_class.at("wall").tp, 0);
}

TEST_F(PicturesCommand, OneFrameWithLabelsAndIntrinsicsFile) {
  // The first pair of the sequence's associations.txt ("t rgb/N.png t depth/N.png").
  std::ifstream in(Sequence() + "/associations.txt");
  std::string line, t1, rgb, t2, depth;
  while (std::getline(in, line) && (line.empty() || line[0] == '#')) {
  }
  std::istringstream(line) >> t1 >> rgb >> t2 >> depth;
  ASSERT_FALSE(depth.empty()) << line;
  const std::string out = Tmp().str() + "/out_one";
  const RunResult r = RunStrux(Tmp(), "detect --color " + Sequence() + "/" + rgb + " --depth " +
                                          Sequence() + "/" + depth + " --intrinsics " + Sequence() +
                                          "/intrinsics.txt" + " --segmenter labels --labels " +
                                          Sequence() + "/label_pred --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The label image is found by the colour file's name; the room's floor and walls are seen.
  const auto labels = Labels(out + "/components.jsonl");
  EXPECT_EQ(Count(labels, "floor"), 1);
  EXPECT_GE(Count(labels, "wall"), 1);
}

// ---- One-frame input. ----

/// Writes one frame of the analytic box room (depth at TUM's scale, a grey colour image).
struct PairFiles {
  std::string depth, color;
};
PairFiles WriteBoxRoomPair(const TempDir& tmp) {
  const PinholeCamera cam{260.0, 260.0, 159.5, 119.5, 320, 240};
  const Eigen::Vector3d eye(2.5, 2.0, 1.4);
  const auto r = strux::testing::Render(
      strux::testing::BoxRoom(), cam,
      strux::testing::LookAt(eye, eye + Eigen::Vector3d(1, 0.3, -0.5)), true, 3);
  PairFiles f{tmp.str() + "/pair_depth.png", tmp.str() + "/pair_color.png"};
  io::WriteDepthPng(f.depth, r.depth);
  strux::testing::WriteImage(f.color, strux::testing::ColorMat(90, 90, 90, 320, 240));
  return f;
}

TEST(OneFrameInput, FindsTheFloorAndWallsOfOnePair) {
  const TempDir tmp("oneframe");
  const PairFiles f = WriteBoxRoomPair(tmp);
  const std::string pair = "detect --color " + f.color + " --depth " + f.depth +
                           " --intrinsics 260,260,159.5,119.5 --out ";
  // Planes only: one record; guessed TUM format (the raw median is 2-3 m at 5000 per metre).
  RunResult r = RunStrux(tmp, pair + tmp.str() + "/planes");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto planes = ReadJsonl(tmp.str() + "/planes/planes.jsonl");
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_GE(planes[0]["planes"].size(), 3u);
  // The geometry-only pipeline with the overlay.
  r = RunStrux(tmp, pair + tmp.str() + "/none --segmenter none --overlay --depth-format tum");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto labels = Labels(tmp.str() + "/none/components.jsonl");
  EXPECT_EQ(Count(labels, "floor"), 1);
  EXPECT_GE(Count(labels, "wall"), 1);
  const cv::Mat overlay = cv::imread(io::OverlayPath(tmp.str() + "/none", 0));
  EXPECT_EQ(overlay.cols, 320);
  EXPECT_TRUE(fs::exists(tmp.str() + "/none/contact.png"));
  // A wrong scale (a median of over 100 m) is caught by the plausibility check, naming the file.
  r = RunStrux(tmp, pair + tmp.str() + "/bad --depth-format raw --depth-scale 100");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(f.depth), std::string::npos) << r.err;
}

TEST(OneFrameInput, ClearErrorsForConflictingOrMissingOptions) {
  const TempDir tmp("oneframe");
  const PairFiles f = WriteBoxRoomPair(tmp);
  const std::string out = " --out " + tmp.str() + "/o";
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"--dataset tum:" + tmp.str() + " --depth " + f.depth + " --intrinsics 1,1,1,1",
       "mutually exclusive"},
      {"--depth " + f.depth, "needs --intrinsics"},
      {"--color " + f.color + " --intrinsics 260,260,159.5,119.5", "needs --depth"},
      {"", "give --dataset"},
      {"--depth " + f.depth + " --intrinsics 260,260,159.5,119.5 --depth-format kinect",
       "--depth-format 'kinect'"},
      {"--depth " + f.depth +
           " --intrinsics 260,260,159.5,119.5 --depth-format tum "
           "--depth-scale 1000",
       "--depth-scale applies to --depth-format raw"},
      {"--dataset tum:" + tmp.str() + " --depth-format tum", "--depth-format applies to --depth"},
  };
  for (const auto& c : cases) {
    const RunResult r = RunStrux(tmp, "detect " + c.args + out);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
}

/// The shared samples, geometry only: what each should show.
TEST(OneFrameInput, SharedSamples) {
  const std::string root = std::string(STRUX_SHARED_DATA_DIR) + "/single-frames";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " absent";
  const TempDir tmp("oneframe");
  const std::string tum_k = "525,525,319.5,239.5";
  // RTAB-Map's camera is 0.43 m above the floor (calib local_transform): below the default
  // floor-below-camera prior of a handheld camera.
  const std::string low_camera = tmp.str() + "/low_camera.yaml";
  strux::testing::WriteText(low_camera, "validation:\n  min_floor_below_camera_m: 0.3\n");
  struct Sample {
    std::string name, color, depth, intrinsics;
    long min_walls, min_floors;
    std::string extra;
  } samples[] = {
      // A room with a large wall and the floor.
      {"rtabmap", "rtabmap/rgb/17.jpg", "rtabmap/depth/17.png", root + "/rtabmap/calib/17.yaml", 1,
       1, " --config " + low_camera},
      // A tiled tunnel: a floor (its wall is curved).
      {"cape", "cape/rgb_0.png", "cape/depth_0.png", root + "/cape/calib_params.xml", 0, 1, ""},
      // Indoor views with floor and walls in sight.
      {"tum", "tum/TUM_color.png", "tum/TUM_depth.png", tum_k, 1, 1, ""},
      {"sun", "sun/SUN_color.jpg", "sun/SUN_depth.png", tum_k, 1, 1, ""},
      {"nyu", "nyu/NYU_color.ppm", "nyu/NYU_depth.pgm", "518.86,519.47,325.58,253.74", 1, 1, ""},
  };
  for (const auto& s : samples) {
    if (!fs::exists(root + "/" + s.depth)) continue;
    const std::string out = tmp.str() + "/" + s.name;
    const RunResult r = RunStrux(tmp, "detect --color " + root + "/" + s.color + " --depth " +
                                          root + "/" + s.depth + " --intrinsics " + s.intrinsics +
                                          " --segmenter none --overlay --out " + out + s.extra);
    ASSERT_EQ(r.exit_code, 0) << s.name << ": " << r.err;
    const auto labels = Labels(out + "/components.jsonl");
    EXPECT_GE(Count(labels, "wall"), s.min_walls) << s.name;
    EXPECT_GE(Count(labels, "floor"), s.min_floors) << s.name;
    EXPECT_FALSE(cv::imread(io::OverlayPath(out, 0)).empty()) << s.name;
    std::printf("%s: %ld walls, %ld floors\n", s.name.c_str(), Count(labels, "wall"),
                Count(labels, "floor"));
  }
}

}  // namespace
}  // namespace strux
