#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "backends/onnx/onnx_segmenter.hpp"
#include "io/errors.hpp"

namespace strux::onnx {
namespace {

namespace fs = std::filesystem;

const char* kScript = STRUX_SOURCE_DIR "/tests/onnx/make_tiny_model.py";

/// Builds the tiny models once per test binary with /usr/bin/python3 (python3-onnx).
class TinyModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("strux_onnx_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    if (std::system("/usr/bin/python3 -c 'import onnx' > /dev/null 2>&1") != 0) {
      skip_ = "python3-onnx is not installed (apt-get install python3-onnx)";
      return;
    }
    const std::string cmd =
        std::string("/usr/bin/python3 ") + kScript + " " + dir_.string() + " > /dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) skip_ = "make_tiny_model.py failed";
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
  }
  static void WriteYaml(const fs::path& model, const std::string& extra,
                        const std::string& output = "logits", int num_classes = 4) {
    std::ofstream(ModelYamlPath(model.string()))
        << "input_width: 8\ninput_height: 8\nmean: [0, 0, 0]\nstd: [255, 255, 255]\n"
        << "output: " << output << "\nnum_classes: " << num_classes << "\nclasses: tiny.yaml\n"
        << extra;
    std::ofstream(model.parent_path() / "tiny.yaml")
        << "name: tiny\nnum_classes: " << num_classes << "\nwall: [0]\nfloor: [1]\n";
  }
  /// A 32 x 24 frame: red left-top, green right-top, blue left-bottom, black right-bottom.
  static RgbdFrame Quadrants() {
    RgbdFrame f;
    f.color = ColorImage(32, 24, 3, 0);
    for (int v = 0; v < 24; ++v)
      for (int u = 0; u < 32; ++u) {
        const int q = (u >= 16) + 2 * (v >= 12);
        if (q < 3) f.color.at(u, v, q) = 255;
      }
    return f;
  }
  static fs::path dir_;
  static std::string skip_;
};
fs::path TinyModel::dir_;
std::string TinyModel::skip_;

int LabelAt(const semantics::LabelMap& m, int u, int v) { return m.labels.at(u, v); }

TEST_F(TinyModel, LogitsModelGivesTheColourClasses) {
  const fs::path model = dir_ / "tiny_logits.onnx";
  WriteYaml(model, "confidence: softmax\n");
  OnnxSegmenter seg(model.string());
  EXPECT_EQ(seg.class_map().name, "tiny");
  const auto m = seg.Segment(Quadrants());
  ASSERT_EQ(m.labels.width, 32);
  ASSERT_EQ(m.labels.height, 24);
  // Quadrant interiors (away from the bilinear seams).
  EXPECT_EQ(LabelAt(m, 4, 4), 0);    // red
  EXPECT_EQ(LabelAt(m, 27, 4), 1);   // green
  EXPECT_EQ(LabelAt(m, 4, 19), 2);   // blue
  EXPECT_EQ(LabelAt(m, 27, 19), 3);  // black -> bias class
  // Softmax confidence of red: logits (8, -7, -7, 1) -> p = e^8 / (e^8 + 2e^-7 + e^1).
  const double p_red = std::exp(8.0) / (std::exp(8.0) + 2 * std::exp(-7.0) + std::exp(1.0));
  EXPECT_NEAR(m.confidence.at(4, 4), p_red, 1e-4);
}

TEST_F(TinyModel, EntropyConfidenceAndBgrOrder) {
  const fs::path model = dir_ / "tiny_logits.onnx";
  WriteYaml(model, "confidence: entropy\nchannel_order: bgr\n");
  OnnxSegmenter seg(model.string());
  const auto m = seg.Segment(Quadrants());
  // The network now sees red as its third channel: red pixels -> class 2, blue -> class 0.
  EXPECT_EQ(LabelAt(m, 4, 4), 2);
  EXPECT_EQ(LabelAt(m, 4, 19), 0);
  EXPECT_EQ(LabelAt(m, 27, 4), 1);
  const float c = m.confidence.at(4, 4);
  EXPECT_GT(c, 0.9f);  // nearly one-hot
  EXPECT_LE(c, 1.0f);
  EXPECT_LT(m.confidence.at(27, 19), c);  // the dark class is less certain
}

TEST_F(TinyModel, LabelsModelOutput) {
  const fs::path model = dir_ / "tiny_labels.onnx";
  WriteYaml(model, "", "labels");
  try {
    OnnxSegmenter seg(model.string());
    const auto m = seg.Segment(Quadrants());
    EXPECT_EQ(LabelAt(m, 4, 4), 0);
    EXPECT_EQ(LabelAt(m, 27, 4), 1);
    EXPECT_EQ(LabelAt(m, 4, 19), 2);
    EXPECT_EQ(LabelAt(m, 27, 19), 3);
    EXPECT_EQ(m.confidence.at(4, 4), 1.0f);
  } catch (const io::InputError& e) {
    FAIL() << e.what();
  }
}

TEST_F(TinyModel, OutputShapeNotMatchingTheYamlIsAClearError) {
  const fs::path model = dir_ / "tiny_logits.onnx";
  WriteYaml(model, "", "logits", 5);
  try {
    OnnxSegmenter seg(model.string());
    FAIL() << "no error for 5 classes vs a 4-channel output";
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("[1,4,8,8]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("tiny_logits.yaml"), std::string::npos) << msg;
  }
  WriteYaml(model, "", "labels", 4);  // logits model described as labels
  EXPECT_THROW(OnnxSegmenter{model.string()}, io::InputError);
}

TEST_F(TinyModel, CorruptOrMissingModelIsAClearError) {
  const fs::path bad = dir_ / "corrupt.onnx";
  std::ofstream(bad) << "this is not a protobuf";
  WriteYaml(bad, "");
  try {
    OnnxSegmenter seg(bad.string());
    FAIL() << "corrupt model loaded";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), bad.string());
  }
  try {
    OnnxSegmenter seg((dir_ / "missing.onnx").string());
    FAIL() << "missing model loaded";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such ONNX model"), std::string::npos);
  }
  const fs::path no_yaml = dir_ / "no_yaml.onnx";
  fs::copy_file(dir_ / "tiny_logits.onnx", no_yaml, fs::copy_options::overwrite_existing);
  EXPECT_THROW(OnnxSegmenter{no_yaml.string()}, io::InputError);
}

TEST_F(TinyModel, BadYamlValuesAreClearErrors) {
  const fs::path model = dir_ / "tiny_logits.onnx";
  WriteYaml(model, "channel_order: rbg\n");
  EXPECT_THROW(OnnxSegmenter{model.string()}, io::InputError);
  WriteYaml(model, "colour_order: rgb\n");  // unknown key
  EXPECT_THROW(OnnxSegmenter{model.string()}, io::InputError);
}

TEST(OnnxEnums, NamesRoundTrip) {
  for (const auto& [v, n] : EnumNames<OutputKind>::kTable) EXPECT_EQ(FromString<OutputKind>(n), v);
  for (const auto& [v, n] : EnumNames<ConfidenceKind>::kTable)
    EXPECT_EQ(FromString<ConfidenceKind>(n), v);
}

}  // namespace
}  // namespace strux::onnx
