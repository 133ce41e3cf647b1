// Hostile inputs of issue 12: non-regular files, lying image headers, odd first frames,
// timestamps that do not increase, duplicate YAML keys, impossible intrinsics. Every error must
// name the file (and line) and say what was expected and what was found.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/config_yaml.hpp"
#include "io/dataset.hpp"
#include "io/image_io.hpp"
#include "io/posed_dataset.hpp"
#include "io/seven_scenes_poses.hpp"
#include "io/trajectory.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;
using strux::testing::ExpectError;
using strux::testing::TempDir;
using strux::testing::WriteText;

std::vector<uint8_t> Encode(const cv::Mat& m, const char* ext = ".png") {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, m, bytes));
  return bytes;
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// A PNG of `m` whose IHDR then claims `w` x `h` (the CRC no longer matches, as a hand-edited
/// file's would not).
std::vector<uint8_t> LyingPng(const cv::Mat& m, uint32_t w, uint32_t h) {
  std::vector<uint8_t> b = Encode(m);
  for (int k = 0; k < 4; ++k) {
    b[16 + k] = static_cast<uint8_t>(w >> (24 - 8 * k));
    b[20 + k] = static_cast<uint8_t>(h >> (24 - 8 * k));
  }
  return b;
}

// --- Non-regular files are refused without being opened (opening a FIFO would block).

TEST(NonRegularFiles, FifoDepthImageIsNotARegularFile) {
  TempDir tmp;
  const std::string fifo = tmp.str() + "/depth.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExpectError<BadFrameError>([&] { ReadDepthImage(fifo, 1000.0); }, fifo,
                             {"not a regular file", "FIFO"});
  ExpectError<BadFrameError>([&] { ReadColorImage(fifo); }, fifo, {"not a regular file"});
  EXPECT_FALSE(ReadPngSize(fifo).has_value());
  EXPECT_FALSE(ReadImageHeaderSize(fifo).has_value());
}

TEST(NonRegularFiles, FifoPoseAndTrajectoryFiles) {
  TempDir tmp;
  const std::string fifo = tmp.str() + "/poses.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExpectError<BadDatasetError>([&] { ReadTumTrajectory(fifo); }, fifo, {"not a regular file"});
  ExpectError<BadFrameError>([&] { ReadPoseMatrix(fifo); }, fifo, {"not a regular file"});
  ExpectError<InputError>([&] { LoadYamlFile(fifo); }, fifo, {"not a regular file"});
  const std::string dev = "/dev/zero";
  ExpectError<BadFrameError>([&] { ReadDepthImage(dev, 1000.0); }, dev, {"a device"});
}

TEST(NonRegularFiles, FifoIndexFilesOfATumFolder) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 3);
  fs::remove(dir + "/depth.txt");
  ASSERT_EQ(::mkfifo((dir + "/depth.txt").c_str(), 0600), 0);
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/depth.txt",
                               {"not a regular file"});
}

TEST(NonRegularFiles, AssociationsFolderIsNamed) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 3);
  fs::create_directories(dir + "/associations.txt");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/associations.txt",
                               {"is a folder"});
}

TEST(NonRegularFiles, SymlinkLoopIsNamed) {
  TempDir tmp;
  const std::string a = tmp.str() + "/a", b = tmp.str() + "/b";
  fs::create_symlink(b, a);
  fs::create_symlink(a, b);
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + a); }, a, {"symlink loop"});
  ExpectError<BadFrameError>([&] { ReadDepthImage(a, 1000.0); }, a, {"symlink loop"});
}

TEST(NonRegularFiles, EmptyOrFolderGroundTruthIsAWarning) {
  for (const bool folder : {false, true}) {
    TempDir tmp;
    const std::string dir = tmp.Sub("seq");
    strux::testing::WriteSimpleTum(dir, 3);
    if (folder) {
      fs::create_directories(dir + "/groundtruth.txt");
    } else {
      WriteText(dir + "/groundtruth.txt", "");
    }
    DatasetOptions opt;
    std::vector<std::string> warnings;
    opt.warn = [&](const std::string& w) { warnings.push_back(w); };
    const auto ds = OpenDataset("tum:" + dir, opt);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find(dir + "/groundtruth.txt"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find(folder ? "is a folder" : "empty"), std::string::npos);
    EXPECT_FALSE(ds->Read(0).T_world_camera.has_value());
  }
}

// --- Image sizes are checked from the header before any allocation.

TEST(ImageLimitsTest, LyingPngHeaderFailsBeforeDecoding) {
  const std::vector<uint8_t> png = LyingPng(strux::testing::DepthMat(1000, 4, 4), 65536, 65536);
  ASSERT_EQ(ImageHeaderSize(png.data(), png.size()), std::make_pair(65536, 65536));
  ExpectError<BadFrameError>([&] { DecodeDepthImage(png.data(), png.size(), "x.png", 1000.0); },
                             "x.png", {"65536x65536", "more than the limit of 67108864 pixels"});
  ImageLimits limits;
  limits.expected_width = 64;
  limits.expected_height = 48;
  const std::vector<uint8_t> small = Encode(strux::testing::DepthMat(1000, 32, 24));
  ExpectError<BadFrameError>(
      [&] { DecodeDepthImage(small.data(), small.size(), "y.png", 1000.0, limits); }, "y.png",
      {"32x24, expected 64x48"});
  // A header that fits but data that does not: a decode error, not a crash.
  const std::vector<uint8_t> lies = LyingPng(strux::testing::DepthMat(1000, 4, 4), 40, 30);
  ExpectError<BadFrameError>([&] { DecodeDepthImage(lies.data(), lies.size(), "z.png", 1000.0); },
                             "z.png", {"cannot decode PNG"});
}

TEST(ImageLimitsTest, HeaderSizesOfPngJpegAndPnm) {
  const cv::Mat colour = strux::testing::ColorMat(1, 2, 3, 37, 21);
  const auto jpg = Encode(colour, ".jpg");
  EXPECT_EQ(ImageHeaderSize(jpg.data(), jpg.size()), std::make_pair(37, 21));
  const auto ppm = Encode(colour, ".ppm");
  EXPECT_EQ(ImageHeaderSize(ppm.data(), ppm.size()), std::make_pair(37, 21));
  const auto png = Encode(colour);
  EXPECT_EQ(ImageHeaderSize(png.data(), png.size()), std::make_pair(37, 21));
  const std::string junk = "not an image";
  EXPECT_FALSE(ImageHeaderSize(reinterpret_cast<const uint8_t*>(junk.data()), junk.size()));
  // A JPEG whose frame header claims 60000x60000 is refused before OpenCV allocates.
  std::vector<uint8_t> big = jpg;
  for (size_t i = 2; i + 9 < big.size(); ++i) {
    if (big[i] == 0xFF && big[i + 1] == 0xC0) {
      big[i + 5] = big[i + 7] = 0xEA;
      big[i + 6] = big[i + 8] = 0x60;
      break;
    }
  }
  ExpectError<BadFrameError>([&] { DecodeColorImage(big.data(), big.size(), "big.jpg"); },
                             "big.jpg", {"60000x60000", "more than the limit"});
}

// libpng decodes exactly what OpenCV encoded, for every layout the readers meet.
TEST(ImageDecoding, LibpngMatchesOpenCv) {
  const cv::Mat depth = strux::testing::DepthMat(700, 31, 17);
  const auto dpng = Encode(depth);
  const DepthImage d = DecodeDepthImage(dpng.data(), dpng.size(), "d.png", 1000.0);
  ASSERT_EQ(d.width(), 31);
  ASSERT_EQ(d.height(), 17);
  for (int v = 0; v < 17; ++v)
    for (int u = 0; u < 31; ++u) ASSERT_EQ(d.raw.at(u, v), depth.at<uint16_t>(v, u));

  cv::Mat bgra(9, 7, CV_8UC4);
  cv::randu(bgra, 0, 255);
  for (const int code :
       {-1, static_cast<int>(cv::COLOR_BGRA2BGR), static_cast<int>(cv::COLOR_BGRA2GRAY)}) {
    cv::Mat src = bgra;
    if (code >= 0) cv::cvtColor(bgra, src, code);
    const auto png = Encode(src);
    const ColorImage c = DecodeColorImage(png.data(), png.size(), "c.png");
    cv::Mat rgb;
    cv::cvtColor(cv::imdecode(png, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    ASSERT_EQ(c.width, 7);
    ASSERT_EQ(c.height, 9);
    EXPECT_TRUE(std::equal(c.data.begin(), c.data.end(), rgb.data)) << "code " << code;
  }
  cv::Mat labels8(5, 6, CV_8UC1);
  cv::randu(labels8, 0, 255);
  const auto lpng = Encode(labels8);
  const Image<uint16_t> ids = DecodeLabelImage(lpng.data(), lpng.size(), "l.png");
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 6; ++u) ASSERT_EQ(ids.at(u, v), labels8.at<uint8_t>(v, u));
  const auto rgb_png = Encode(bgra);
  ExpectError<BadFrameError>([&] { DecodeLabelImage(rgb_png.data(), rgb_png.size(), "l.png"); },
                             "l.png", {"single-channel", "8-bit 4-channel"});
  ExpectError<BadFrameError>([&] { DecodeDepthImage(lpng.data(), lpng.size(), "l.png", 1000.0); },
                             "l.png", {"16-bit single-channel", "8-bit 1-channel"});
}

// --- The dataset's resolution is the majority of the frames', not frame 0's.

TEST(DatasetResolution, OddFirstFrameIsSkippedNotTheRest) {
  for (const int odd : {0, 1, 2}) {
    TempDir tmp;
    const std::string dir = tmp.Sub("seq");
    strux::testing::WriteSimpleTum(dir, 5);
    const std::string first = dir + "/depth/" + strux::testing::Stamp(1.0) + ".png";
    if (odd == 0) strux::testing::WriteImage(first, strux::testing::DepthMat(5000, 320, 240));
    if (odd == 1) strux::testing::WriteImage(first, strux::testing::DepthMat(5000, 1, 1));
    if (odd == 2) WriteBytes(first, LyingPng(strux::testing::DepthMat(5000, 4, 4), 30000, 30000));
    const auto ds = OpenDataset("tum:" + dir);
    EXPECT_EQ(ds->Camera().width, strux::testing::kW) << odd;
    EXPECT_EQ(ds->Camera().height, strux::testing::kH) << odd;
    ExpectError<BadFrameError>([&] { ds->Read(0); }, first,
                               {odd == 2 ? "30000x30000" : "expected 64x48"});
    for (size_t i = 1; i < ds->size(); ++i) EXPECT_NO_THROW(ds->Read(i)) << i;
  }
}

TEST(DatasetResolution, IntrinsicsFileSizeWins) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 3);
  WriteText(dir + "/intrinsics.txt", "50 50 31.5 23.5 64 48\n");
  // Even when most frames are of another size, the size the file states is the dataset's.
  for (int i = 0; i < 2; ++i) {
    const double t = 1.0 + i / 30.0;
    strux::testing::WriteImage(dir + "/depth/" + strux::testing::Stamp(t) + ".png",
                               strux::testing::DepthMat(5000, 32, 24));
  }
  const auto ds = OpenDataset("tum:" + dir);
  EXPECT_EQ(ds->Camera().width, 64);
  EXPECT_THROW(ds->Read(0), BadFrameError);
  EXPECT_NO_THROW(ds->Read(2));
}

// --- Values no camera has.

TEST(ImpossibleIntrinsics, FocalLengthAndPrincipalPoint) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 2);
  const std::string k = dir + "/intrinsics.txt";
  WriteText(k, "-50 50 31.5 23.5\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, k, {"fx", "got -50"});
  WriteText(k, "50 0.001 31.5 23.5\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, k, {"fy", "got 0.001"});
  WriteText(k, "50 50 640 23.5\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, k,
                               {"principal point (640, 23.5)", "outside the 64x48 image"});
  WriteText(k, "50 50 31.5 23.5 -2147483648 1e10\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, k,
                               {"integers in 1..65535", "-2147483648"});
  fs::remove(k);
  DatasetOptions opt;
  opt.intrinsics = Eigen::Vector4d(50, 50, 100, 23.5);
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir, opt); }, "--intrinsics",
                               {"principal point (100, 23.5)"});
}

// --- Timestamps must increase; a pose must be a pose.

TEST(TimestampOrder, TrajectoryDuplicatesConflictsAndDecreases) {
  auto parse = [](const std::string& text) {
    std::istringstream in(text);
    return ParseTumTrajectory(in, "gt.txt");
  };
  EXPECT_EQ(parse("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n").samples.size(), 2u);
  ExpectError<BadDatasetError>([&] { parse("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"); }, "gt.txt",
                               {"line 2", "duplicate timestamp 1", "line 1"});
  ExpectError<BadDatasetError>([&] { parse("1 0 0 0 0 0 0 1\n1 5 0 0 0 0 0 1\n"); }, "gt.txt",
                               {"line 2", "conflicting poses for timestamp 1"});
  ExpectError<BadDatasetError>([&] { parse("# c\n2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"); }, "gt.txt",
                               {"line 3", "timestamp 1 is before", "2 (line 2)"});
}

TEST(TimestampOrder, IndexFilesMustIncrease) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 3);
  std::ifstream in(dir + "/depth.txt");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  std::string swapped;
  for (const auto& l : lines) swapped = l[0] == '#' ? swapped + l + "\n" : l + "\n" + swapped;
  WriteText(dir + "/depth.txt", swapped);
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/depth.txt",
                               {"timestamps must increase"});
}

TEST(TimestampOrder, ZeroQuaternionNamesFileAndLine) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 3);
  WriteText(dir + "/groundtruth.txt", "0.5 0 0 0 0 0 0 1\n0.9 0 0 0 0 0 0 0\n2.0 0 0 0 0 0 0 1\n");
  const auto ds = OpenDataset("tum:" + dir);
  ExpectError<BadFrameError>([&] { ds->Read(0); }, dir + "/groundtruth.txt",
                             {"line 2: quaternion has zero norm"});
  const std::string poses = dir + "/groundtruth.txt";
  ExpectError<BadDatasetError>([&] { WithTrajectory(OpenDataset("tum:" + dir), poses); }, poses,
                               {"line 2: quaternion has zero norm"});
}

// --- YAML: a key given twice is an error with its line (yaml-cpp would keep the first).

TEST(YamlKeys, DuplicateKeysAreErrors) {
  ExpectError<InputError>([] { ParseYamlText("a: 1\nb: 2\na: 3\n", "c.yaml"); }, "c.yaml",
                          {"line 3", "duplicate key 'a'"});
  ExpectError<InputError>([] { ParseYamlText("s:\n  - {x: 1, x: 2}\n", "c.yaml"); }, "c.yaml",
                          {"line 2", "duplicate key 'x'"});
  EXPECT_NO_THROW(ParseYamlText("a: {x: 1}\nb: {x: 2}\n", "c.yaml"));
  TempDir tmp;
  WriteText(tmp.str() + "/c.yaml", "detector:\n  a: 1\ndetector:\n  a: 2\n");
  ExpectError<InputError>([&] { LoadYamlFile(tmp.str() + "/c.yaml"); }, tmp.str() + "/c.yaml",
                          {"line 3", "duplicate key 'detector'"});
}

// The real samples decode the same through libpng as through OpenCV.
TEST(ImageDecoding, RealDepthPngMatchesOpenCv) {
  const std::string path =
      std::string(STRUX_SHARED_DATA_DIR) + "/redkitchen-150-199/frame-000150.depth.png";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const DepthImage d = ReadDepthImage(path, 1000.0);
  const cv::Mat ref = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ref.type(), CV_16UC1);
  ASSERT_EQ(d.width(), ref.cols);
  for (int v = 0; v < ref.rows; ++v)
    for (int u = 0; u < ref.cols; ++u) ASSERT_EQ(d.raw.at(u, v), ref.at<uint16_t>(v, u));
  const std::string colour =
      std::string(STRUX_SHARED_DATA_DIR) + "/redkitchen-150-199/frame-000150.color.png";
  const ColorImage c = ReadColorImage(colour);
  cv::Mat rgb;
  cv::cvtColor(cv::imread(colour, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
  EXPECT_TRUE(std::equal(c.data.begin(), c.data.end(), rgb.data));
}

// The NYU raw PGM/PPM and SUN JPEG users bring pass the strict header checks and decode, the
// PGM/PPM exactly as OpenCV decodes them.
TEST(ImageDecoding, RealPnmAndJpegSamplesDecode) {
  const std::string dir = std::string(STRUX_SHARED_DATA_DIR) + "/single-frames";
  if (!fs::exists(dir + "/nyu/NYU_depth.pgm")) GTEST_SKIP() << "shared data not found: " << dir;
  const DepthImage d = ReadDepthImage(dir + "/nyu/NYU_depth.pgm", 1000.0);
  EXPECT_EQ(d.width(), 640);
  EXPECT_EQ(d.height(), 480);
  // strux's PGM/PPM decoder (io/pnm_bmp.hpp) reads them exactly as OpenCV does.
  const cv::Mat ref = cv::imread(dir + "/nyu/NYU_depth.pgm", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ref.type(), CV_16UC1);
  EXPECT_TRUE(std::equal(d.raw.data.begin(), d.raw.data.end(), ref.ptr<uint16_t>(0)));
  const ColorImage c = ReadColorImage(dir + "/nyu/NYU_color.ppm");
  EXPECT_EQ(c.width, 640);
  cv::Mat rgb;
  cv::cvtColor(cv::imread(dir + "/nyu/NYU_color.ppm", cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
  EXPECT_TRUE(std::equal(c.data.begin(), c.data.end(), rgb.data));
  const ColorImage j = ReadColorImage(dir + "/sun/SUN_color.jpg");
  EXPECT_EQ(ReadImageHeaderSize(dir + "/sun/SUN_color.jpg"), std::make_pair(j.width, j.height));
}

// libjpeg decodes colour and grey JPEGs as OpenCV does (same library underneath).
TEST(ImageDecoding, LibjpegMatchesOpenCv) {
  cv::Mat bgr(24, 40, CV_8UC3);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u)
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uint8_t>(6 * u), static_cast<uint8_t>(10 * v),
                                          static_cast<uint8_t>(3 * (u + v)));
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  for (const cv::Mat& src : {bgr, grey}) {
    const auto jpg = Encode(src, ".jpg");
    const ColorImage c = DecodeColorImage(jpg.data(), jpg.size(), "c.jpg");
    cv::Mat rgb;
    cv::cvtColor(cv::imdecode(jpg, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    ASSERT_EQ(c.width, 40);
    ASSERT_EQ(c.height, 24);
    int worst = 0;
    for (size_t i = 0; i < c.data.size(); ++i)
      worst = std::max(worst, std::abs(c.data[i] - rgb.data[i]));
    EXPECT_LE(worst, 1) << src.channels() << " channels";
  }
  std::vector<uint8_t> cut = Encode(bgr, ".jpg");
  cut.resize(20);
  ExpectError<BadFrameError>([&] { DecodeColorImage(cut.data(), cut.size(), "cut.jpg"); },
                             "cut.jpg", {"cannot decode JPEG"});
}

}  // namespace
}  // namespace strux::io
