#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "backends/labels/class_map_yaml.hpp"
#include "backends/labels/labels_segmenter.hpp"
#include "io/errors.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("strux_labels_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

using ClassMapYaml = TempDir;

TEST_F(ClassMapYaml, EveryPresetRoundTripsThroughYaml) {
  for (const auto& name : semantics::ClassMap::PresetNames()) {
    const auto preset = LoadClassMap(name);
    EXPECT_EQ(preset, semantics::ClassMap::Preset(name));
    const std::string path = (dir_ / (name + ".yaml")).string();
    SaveClassMap(preset, path);
    EXPECT_EQ(LoadClassMap(path), preset) << ClassMapToYaml(preset);
  }
}

TEST_F(ClassMapYaml, UserFileIsReadAndRoundTrips) {
  const std::string path = (dir_ / "mine.yaml").string();
  std::ofstream(path) << "num_classes: 20\nwall: [4, 5]\nfloor: 7\nignore: [19]\n";
  const auto m = LoadClassMap(path);
  EXPECT_EQ(m.name, "mine.yaml");
  EXPECT_EQ(m.num_classes, 20);
  EXPECT_EQ(m.wall, (std::vector<int>{4, 5}));
  EXPECT_EQ(m.floor, (std::vector<int>{7}));
  EXPECT_TRUE(m.ceiling.empty());
  EXPECT_EQ(m.Classify(19), semantics::SemanticClass::kNone);
  SaveClassMap(m, (dir_ / "again.yaml").string());
  EXPECT_EQ(LoadClassMap((dir_ / "again.yaml").string()), m);
}

TEST_F(ClassMapYaml, BadFilesNameTheFileAndProblem) {
  const std::string path = (dir_ / "bad.yaml").string();
  std::ofstream(path) << "num_classes: 5\nwall: [7]\n";
  try {
    LoadClassMap(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(e.problem().find("wall id 7"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "num_classes: 5\nwalls: [1]\n";
  EXPECT_THROW(LoadClassMap(path), InputError);  // unknown key
  std::ofstream(path) << "wall: [1]\n";
  EXPECT_THROW(LoadClassMap(path), InputError);  // no num_classes
  std::ofstream(path) << "num_classes: [5\n";
  EXPECT_THROW(LoadClassMap(path), InputError);      // malformed
  EXPECT_THROW(LoadClassMap("ade21k"), InputError);  // neither preset nor file
}

using LabelsBackend = TempDir;

RgbdFrame Frame(const std::string& color_name, int w = 16, int h = 12) {
  RgbdFrame f;
  f.color_name = color_name;
  f.depth.raw = Image<uint16_t>(w, h, 1, 1000);
  return f;
}

TEST_F(LabelsBackend, ReadsLabelsConfidenceAndInstancesByColourName) {
  fs::create_directories(dir_ / "label");
  fs::create_directories(dir_ / "conf");
  fs::create_directories(dir_ / "inst");
  cv::Mat lab(12, 16, CV_8U, cv::Scalar(1)), conf(12, 16, CV_8U, cv::Scalar(255)),
      inst(12, 16, CV_16U, cv::Scalar(300));
  lab.at<uint8_t>(3, 5) = 2;
  conf.at<uint8_t>(3, 5) = 51;
  inst.at<uint16_t>(3, 5) = 7;
  // ScanNet style: colour "000010.jpg" -> label "000010.png".
  cv::imwrite((dir_ / "label" / "000010.png").string(), lab);
  cv::imwrite((dir_ / "conf" / "000010.png").string(), conf);
  cv::imwrite((dir_ / "inst" / "000010.png").string(), inst);
  LabelsSegmenterConfig c;
  c.labels_dir = (dir_ / "label").string();
  c.confidence_dir = (dir_ / "conf").string();
  c.instances_dir = (dir_ / "inst").string();
  c.num_classes = 41;
  LabelsSegmenter seg(c);
  const auto m = seg.Segment(Frame("rgb/000010.jpg"));
  EXPECT_EQ(m.labels.at(0, 0), 1);
  EXPECT_EQ(m.labels.at(5, 3), 2);
  EXPECT_FLOAT_EQ(m.confidence.at(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(m.confidence.at(5, 3), 0.2f);
  EXPECT_EQ(m.instances.at(0, 0), 300);
  EXPECT_EQ(m.instances.at(5, 3), 7);
  // synth style: the label image has exactly the colour file's name.
  cv::imwrite((dir_ / "label" / "1.500000.png").string(), lab);
  LabelsSegmenterConfig c2;
  c2.labels_dir = c.labels_dir;
  EXPECT_EQ(LabelsSegmenter(c2).Segment(Frame("1.500000.png")).labels.at(5, 3), 2);
}

TEST_F(LabelsBackend, WrongSizeUnknownIdAndMissingFileAreClearErrors) {
  fs::create_directories(dir_ / "label");
  cv::imwrite((dir_ / "label" / "a.png").string(), cv::Mat(6, 8, CV_8U, cv::Scalar(1)));
  cv::Mat big_id(12, 16, CV_16U, cv::Scalar(1));
  big_id.at<uint16_t>(2, 3) = 99;
  cv::imwrite((dir_ / "label" / "b.png").string(), big_id);
  LabelsSegmenterConfig c;
  c.labels_dir = (dir_ / "label").string();
  c.num_classes = 41;
  c.class_map_name = "nyu40";
  LabelsSegmenter seg(c);
  try {
    seg.Segment(Frame("a.png"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("8x6 but the frame is 16x12"), std::string::npos) << e.what();
  }
  try {
    seg.Segment(Frame("b.png"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("class id 99 at pixel (3, 2)"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("nyu40"), std::string::npos) << e.what();
  }
  EXPECT_THROW(seg.Segment(Frame("c.png")), InputError);
  EXPECT_THROW(seg.Segment(Frame("")), InputError);
  // Resizing on request instead of failing.
  c.resize_nearest = true;
  EXPECT_EQ(LabelsSegmenter(c).Segment(Frame("a.png")).labels.width, 16);
  // Corrupt file.
  std::ofstream(dir_ / "label" / "d.png") << "not a png";
  EXPECT_THROW(seg.Segment(Frame("d.png")), InputError);
  LabelsSegmenterConfig missing;
  missing.labels_dir = (dir_ / "nope").string();
  EXPECT_THROW(LabelsSegmenter{missing}, InputError);
}

}  // namespace
}  // namespace strux::io
