/// Tests of io/single_frame.hpp: the depth formats decoded from files written here, the format
/// guess and its refusals, calibration files, and the shared single-frame samples (skipped when
/// /work/shared/data is absent).
#include "io/single_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "io/image_io.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

/// A 64 x 48 16-bit image of depths (metres) `z0 + 0.007 (u + v)` (7 mm steps: millimetres of
/// every residue), encoded by `encode`.
template <class Encode>
cv::Mat DepthOf(double z0, Encode encode) {
  cv::Mat m(48, 64, CV_16UC1);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) m.at<uint16_t>(v, u) = encode(z0 + 0.007 * (u + v));
  return m;
}

uint16_t Mm(double z) { return static_cast<uint16_t>(std::lround(z * 1000)); }
uint16_t Tum(double z) { return static_cast<uint16_t>(5 * std::lround(z * 1000)); }
uint16_t Sun(double z) {
  const uint16_t mm = Mm(z);
  return static_cast<uint16_t>((mm << 3) | (mm >> 13));  // the inverse of SUN's decoding
}
uint16_t NyuRaw(double z) { return static_cast<uint16_t>(std::lround(1092.5 - 351.3 / z)); }
// NYU's own raw dumps hold little-endian words in the (big-endian) PGM.
uint16_t NyuSwapped(double z) {
  const uint16_t r = NyuRaw(z);
  return static_cast<uint16_t>((r >> 8) | (r << 8));
}

std::string Write(const TempDir& tmp, const std::string& name, const cv::Mat& m) {
  const std::string path = tmp.str() + "/" + name;
  EXPECT_TRUE(cv::imwrite(path, m)) << path;
  return path;
}

double Median(const DepthImage& d) { return MedianDepthM(d).value_or(-1.0); }

TEST(SingleFrame, DecodesEachFormat) {
  const TempDir tmp("single");
  struct Case {
    const char* name;
    cv::Mat image;
    DepthFormat format;
    double tol_m;
  } cases[] = {
      {"mm.png", DepthOf(1.6, Mm), DepthFormat::kMillimetres, 0.002},
      {"tum.png", DepthOf(1.6, Tum), DepthFormat::kTum, 0.002},
      {"sun.png", DepthOf(1.6, Sun), DepthFormat::kSun, 0.002},
      {"nyu.pgm", DepthOf(1.6, NyuRaw), DepthFormat::kNyuPgm, 0.01},  // disparity steps
      {"nyu_le.pgm", DepthOf(1.6, NyuSwapped), DepthFormat::kNyuPgm, 0.01},
  };
  for (const auto& c : cases) {
    const std::string path = Write(tmp, c.name, c.image);
    for (const DepthFormat asked : {c.format, DepthFormat::kAuto}) {
      DepthFormat used = DepthFormat::kRaw;
      const DepthImage d = ReadDepthAs(path, asked, std::nullopt, &used);
      EXPECT_EQ(used, c.format) << c.name;
      // Median of 1.6 + 0.007 (u + v) over the image: 1.6 + 0.007 * 55 = 1.985 m.
      EXPECT_NEAR(Median(d), 1.985, c.tol_m) << c.name;
      EXPECT_NEAR(d.MetresAt(0), 1.6, c.tol_m) << c.name;
    }
  }
}

TEST(SingleFrame, RawNeedsAScaleAndFixedFormatsRefuseOne) {
  const TempDir tmp("single");
  const std::string path = Write(tmp, "d.png", DepthOf(1.0, Mm));
  const DepthImage d = ReadDepthAs(path, DepthFormat::kRaw, 2000.0);
  EXPECT_NEAR(d.MetresAt(0), 0.5, 1e-9);
  // A scale alone means raw units.
  DepthFormat used = DepthFormat::kAuto;
  EXPECT_NEAR(ReadDepthAs(path, DepthFormat::kAuto, 500.0, &used).MetresAt(0), 2.0, 1e-9);
  EXPECT_EQ(used, DepthFormat::kRaw);
  try {
    ReadDepthAs(path, DepthFormat::kRaw, std::nullopt);
    FAIL() << "raw without a scale";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--depth-scale"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadDepthAs(path, DepthFormat::kTum, 1000.0), InputError);
}

TEST(SingleFrame, GuessRefusesAmbiguousDepth) {
  // Median 4885 raw, odd: 4.9 m in millimetres or 0.98 m at TUM's scale.
  const TempDir tmp("single");
  const std::string path = Write(tmp, "amb.png", DepthOf(4.5, [](double z) {
                                   return static_cast<uint16_t>(std::lround(z * 1000) | 1);
                                 }));
  try {
    ReadDepthAs(path, DepthFormat::kAuto, std::nullopt);
    FAIL() << "guessed an ambiguous format";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("--depth-format"), std::string::npos) << msg;
  }
  // An empty image is refused, naming the file.
  const std::string zero = Write(tmp, "zero.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(0)));
  EXPECT_THROW(ReadDepthAs(zero, DepthFormat::kAuto, std::nullopt), InputError);
}

TEST(SingleFrame, ParsesFormatNames) {
  EXPECT_EQ(ParseDepthFormat("nyu-pgm"), DepthFormat::kNyuPgm);
  EXPECT_EQ(ParseDepthFormat("sun"), DepthFormat::kSun);
  EXPECT_STREQ(DepthFormatName(DepthFormat::kTum), "tum");
  try {
    ParseDepthFormat("kinect");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mm, tum, nyu-pgm"), std::string::npos) << e.what();
  }
}

TEST(SingleFrame, ReadsIntrinsicsFromCalibrationFiles) {
  const TempDir tmp("single");
  // RTAB-Map style: no matrix type tag.
  testing::WriteText(tmp.str() + "/rtabmap.yaml",
                     "%YAML:1.0\n---\ncamera_name: \"17\"\nimage_width: 640\nimage_height: 480\n"
                     "camera_matrix:\n   rows: 3\n   cols: 3\n   data: [ 520., 0., 318.5, 0., "
                     "521., 240.5, 0., 0., 1. ]\n");
  EXPECT_TRUE(ReadIntrinsicsFile(tmp.str() + "/rtabmap.yaml")
                  .isApprox(Eigen::Vector4d(520, 521, 318.5, 240.5)));
  // CAPE style: OpenCV XML matrices; the depth is in the IR camera.
  cv::FileStorage fs(tmp.str() + "/calib.xml", cv::FileStorage::WRITE);
  fs << "RGB_intrinsic_params" << (cv::Mat_<double>(3, 3) << 500, 0, 300, 0, 501, 200, 0, 0, 1);
  fs << "IR_intrinsic_params" << (cv::Mat_<double>(3, 3) << 570, 0, 310, 0, 571, 230, 0, 0, 1);
  fs.release();
  EXPECT_TRUE(
      ReadIntrinsicsFile(tmp.str() + "/calib.xml").isApprox(Eigen::Vector4d(570, 571, 310, 230)));
  // strux synth's intrinsics.txt.
  testing::WriteText(tmp.str() + "/intrinsics.txt",
                     "# fx fy cx cy width height (pixels)\n500 502 320.5 240.5 640 480\n");
  EXPECT_TRUE(ReadIntrinsicsFile(tmp.str() + "/intrinsics.txt")
                  .isApprox(Eigen::Vector4d(500, 502, 320.5, 240.5)));
  testing::WriteText(tmp.str() + "/none.yaml", "%YAML:1.0\n---\nfoo: 1\n");
  EXPECT_THROW(ReadIntrinsicsFile(tmp.str() + "/none.yaml"), InputError);
  EXPECT_THROW(ReadIntrinsicsFile(tmp.str() + "/missing.yaml"), InputError);
}

TEST(SingleFrame, OpensAPairAsOneFrame) {
  const TempDir tmp("single");
  const std::string depth = Write(tmp, "d.png", DepthOf(1.6, Mm));
  const std::string color = Write(tmp, "c.png", cv::Mat(96, 128, CV_8UC3, cv::Scalar(10, 20, 30)));
  SingleFrameOptions o;
  o.depth_path = depth;
  o.color_path = color;
  o.intrinsics = {60, 61, 31.5, 23.5};
  const auto ds = OpenSingleFrame(o);
  ASSERT_EQ(ds->size(), 1u);
  const RgbdFrame f = ds->Read(0);
  EXPECT_EQ(f.camera.width, 64);
  EXPECT_EQ(f.camera.fy, 61);
  EXPECT_EQ(f.color.width, 64);    // resized to the depth
  EXPECT_EQ(f.color.data[0], 30);  // RGB from OpenCV's BGR
  EXPECT_FALSE(f.T_world_camera.has_value());
  EXPECT_THROW(ds->Read(1), BadFrameError);
  EXPECT_NE(ds->Describe().find("mm"), std::string::npos);
  o.intrinsics = {0, 61, 31.5, 23.5};
  EXPECT_THROW(OpenSingleFrame(o), InputError);
}

// ---- The shared samples (single-frames/, README section "single-frames"). ----

struct Sample {
  const char* depth;
  DepthFormat format;
};

TEST(SingleFrameSamples, EachFormatIsGuessedWithAPlausibleMedian) {
  const std::string root = std::string(STRUX_SHARED_DATA_DIR) + "/single-frames";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " absent";
  const Sample samples[] = {{"tum/TUM_depth.png", DepthFormat::kTum},
                            {"sun/SUN_depth.png", DepthFormat::kSun},
                            {"nyu/NYU_depth.pgm", DepthFormat::kNyuPgm},
                            {"rtabmap/depth/17.png", DepthFormat::kMillimetres},
                            {"rtabmap/depth/154.png", DepthFormat::kMillimetres},
                            {"cape/depth_0.png", DepthFormat::kMillimetres}};
  for (const auto& s : samples) {
    const std::string path = root + "/" + s.depth;
    if (!fs::exists(path)) continue;
    DepthFormat used = DepthFormat::kAuto;
    const DepthImage d = ReadDepthAs(path, DepthFormat::kAuto, std::nullopt, &used);
    EXPECT_EQ(used, s.format) << path;
    const double median = Median(d);
    // Indoor scenes from a handheld RGB-D camera.
    EXPECT_GT(median, 0.5) << path;
    EXPECT_LT(median, 6.0) << path;
    std::printf("%s: %s, median %.3f m\n", s.depth, DepthFormatName(used), median);
  }
}

TEST(SingleFrameSamples, CalibrationFilesGiveTheReadmeIntrinsics) {
  const std::string root = std::string(STRUX_SHARED_DATA_DIR) + "/single-frames";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " absent";
  EXPECT_TRUE(ReadIntrinsicsFile(root + "/rtabmap/calib/17.yaml")
                  .isApprox(Eigen::Vector4d(525, 525, 319.5, 239.5)));
  const Eigen::Vector4d cape = ReadIntrinsicsFile(root + "/cape/calib_params.xml");
  EXPECT_NEAR(cape[0], 575.9, 0.1);  // IR_intrinsic_params
  EXPECT_NEAR(cape[3], 230.6, 0.1);
}

}  // namespace
}  // namespace strux::io
